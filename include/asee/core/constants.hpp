// SPDX-License-Identifier: MIT
// Numeric constants used across asee (no M_PI in public headers).
#pragma once

namespace asee {

/// pi in the requested scalar type.
template <class Scalar>
inline constexpr Scalar kPi = Scalar(3.141592653589793238462643383279502884L);

/// Degrees per radian.
template <class Scalar>
inline constexpr Scalar kDegPerRad = Scalar(180) / kPi<Scalar>;

/// Radians per degree.
template <class Scalar>
inline constexpr Scalar kRadPerDeg = kPi<Scalar> / Scalar(180);

}  // namespace asee
