// SPDX-License-Identifier: MIT
// Angle between two 3-vectors [deg]: the paper's angle error between the estimated and the true
// surface normal (Sec. III, expts. A1 and A2: "mean normal positioning error ... degrees").
// Computed as atan2(|a x b|, a . b), accurate near 0 and 180 deg (acos is not).
#pragma once

#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace asee {

/// An angle [deg] with a status. Use angle_deg only when status == kOk.
struct AngleResult {
  Status status = Status::kNotInitialized;
  double angle_deg = 0.0;  ///< [deg], in [0, 180] (or [0, 90] for angle_between_axes)
};

/// Angle between the directions of a and b [deg], in [0, 180]. Any Eigen 3-vector type (float or
/// double). Statuses: kNonFiniteInput (NaN / Inf component), kDegenerate (a or b of zero length).
template <class DerivedA, class DerivedB>
AngleResult angle_between(const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DerivedA, 3);
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DerivedB, 3);
  AngleResult r;
  const Eigen::Vector3d ad = a.template cast<double>();
  const Eigen::Vector3d bd = b.template cast<double>();
  if (!ad.allFinite() || !bd.allFinite()) {
    r.status = Status::kNonFiniteInput;
    return r;
  }
  if (ad.squaredNorm() == 0.0 || bd.squaredNorm() == 0.0) {
    r.status = Status::kDegenerate;
    return r;
  }
  // Normalize first so that tiny or huge vectors do not under/overflow the cross product.
  const Eigen::Vector3d an = ad.normalized(), bn = bd.normalized();
  r.angle_deg = std::atan2(an.cross(bn).norm(), an.dot(bn)) * kDegPerRad<double>;
  r.status = Status::kOk;
  return r;
}

/// Angle between two undirected axes (a normal and its flip are the same axis) [deg], in [0, 90]:
/// min(angle, 180 - angle). Same statuses as angle_between().
template <class DerivedA, class DerivedB>
AngleResult angle_between_axes(const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b) {
  AngleResult r = angle_between(a, b);
  if (ok(r.status)) r.angle_deg = std::min(r.angle_deg, 180.0 - r.angle_deg);
  return r;
}

}  // namespace asee
