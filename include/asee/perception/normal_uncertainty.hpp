// SPDX-License-Identifier: MIT
// Beyond the paper: how sure the tip normal is. A leave-one-sector-out jackknife (Efron, The
// Jackknife, the Bootstrap and Other Resampling Plans, 1982): the fit is redone K times, each
// time without the points of one sector around the probe axis, and the spread of those normals
// about their mean, scaled by (K - 1) / K, estimates the normal's variance. Whatever makes the
// answer hang on one side of the probe (a dimple dragged to one side, gel dropouts, a surface
// the model does not follow, the two cameras' frames apart) shows in it, which the fit's own
// residuals cannot tell from noise. The result is the RMS of the angle [rad]: with an error
// Gaussian in the tangent plane, |error| <= 3 sigma in 99.99 % of frames.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace asee {

/// The jackknife's sectors: K equal angles about the probe axis (probe frame x, y) [1].
inline constexpr int kJackknifeSectors = 8;

/// The sector (octant about the probe axis) of a point at (x, y) in the probe frame, 0 .. 7:
/// by the signs of x and y and whether |x| > |y|, without a trigonometric call.
inline int jackknife_sector(double x, double y) {
  static_assert(kJackknifeSectors == 8, "octants");
  return (x < 0.0 ? 4 : 0) + (y < 0.0 ? 2 : 0) + (std::fabs(x) > std::fabs(y) ? 1 : 0);
}

/// The jackknife's RMS angle [rad] from the full fit's normal n and the normals without each
/// sector (unit, z >= 0); +inf when one of them is not finite (a sector's fit failed: the
/// answer then rests on that sector alone).
inline double jackknife_angle_rms(const Eigen::Vector3d& n, const Eigen::Vector3d (&without)[kJackknifeSectors]) {
  constexpr int K = kJackknifeSectors;
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  Eigen::Vector2d d[K];
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = 0; k < K; ++k) {
    if (!without[k].allFinite()) return std::numeric_limits<double>::infinity();
    d[k] = Eigen::Vector2d(without[k].dot(t1), without[k].dot(t2));
    mean += d[k];
  }
  mean /= K;
  double var = 0.0;
  for (int k = 0; k < K; ++k) var += (d[k] - mean).squaredNorm();
  return std::sqrt(var * (K - 1) / K);
}

}  // namespace asee
