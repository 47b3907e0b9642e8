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

#include "asee/perception/surface_fits.hpp"

#include <cmath>
#include <limits>

namespace asee {

/// fit: the points with the weights the model was fitted with; model: Model::refit(points) ->
/// bool; normal(model): its normal on the axis (unit, z >= 0). scratch is reused. +inf when a
/// sector's refit fails (the answer then rests on that sector alone).
template <class Model, class Normal>
double jackknife_angle_rms(const surface_fit::WeightedPoints& fit, const Model& model, Normal normal,
                           surface_fit::WeightedPoints& scratch, int sectors = 4) {
  const Eigen::Vector3d n = normal(model);
  const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  Eigen::Vector2d d[16];
  sectors = std::max(2, std::min(sectors, 16));
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = 0; k < sectors; ++k) {
    scratch = fit;
    for (Eigen::Vector4d& p : scratch) {
      const double a = std::atan2(p.y(), p.x()) + 3.141592653589793;  // [0, 2 pi]
      const int s = std::min(sectors - 1, static_cast<int>(a * sectors / 6.283185307179586));
      if (s == k) p.w() = 0.0;
    }
    Model m = model;
    if (!m.refit(scratch)) return std::numeric_limits<double>::infinity();
    const Eigen::Vector3d nk = normal(m);
    if (!nk.allFinite()) return std::numeric_limits<double>::infinity();
    d[k] = Eigen::Vector2d(nk.dot(t1), nk.dot(t2));
    mean += d[k];
  }
  mean /= sectors;
  double var = 0.0;
  for (int k = 0; k < sectors; ++k) var += (d[k] - mean).squaredNorm();
  return std::sqrt(var * (sectors - 1) / sectors);
}

}  // namespace asee
