// SPDX-License-Identifier: MIT
// Beyond the paper: the undeformed skin under a probe that presses it in. A pressing probe moves
// the skin around it into the body, whatever the dimple's shape or the direction the skin moves
// (along the probe axis, the skin normal or between): every pressed point lies at or behind the
// undeformed surface, seen from the probe. The undeformed surface is therefore the near envelope
// of the points. This fit finds it by iteratively reweighted least squares with an asymmetric
// biweight on the geometric residual e (> 0: deeper than the surface):
//   w = w_spatial (1 - (e / c)^2)^2 for |e| < c, else 0, with c = deep_cut sigma for e > 0 and
//   near_cut sigma for e < 0,
// sigma the noise scale, estimated from the near side only (the pressed points are all on the far
// side): 1.4826 x the median of |e| over e < 0. The near cut stays wide, for noise and flying
// pixels; the deep cut is tight, so the dimple's points drop out while the surface moves out to
// the points that lie on it.
#pragma once

#include "asee/perception/surface_fits.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace asee {

/// The height field z = h(x, y) as an envelope model: distance = the geometric residual.
struct HeightFieldModel {
  surface_fit::HeightField c = surface_fit::HeightField::Zero();
  /// From the points (WeightedPoints) or their moments (QuadricMoments).
  template <class Data>
  bool refit(const Data& d) {
    surface_fit::HeightField next;
    if (!surface_fit::fit_height_field(d, next)) return false;
    c = next;
    return true;
  }
  Eigen::Vector3d normal() const { return surface_fit::height_field_normal(c); }
  double distance(const Eigen::Vector3d& q) const { return surface_fit::height_field_distance(c, q); }
};

/// The implicit quadric (Taubin) as an envelope model: distance = F / |grad F|, signed so that
/// it grows into the body (grad F on the axis turned to +z); z_guess: where the axis meets the
/// skin [m].
struct QuadricModel {
  surface_fit::ImplicitQuadric q;
  double r2max = 0.0, z_guess = 0.0, sign = 1.0, z_axis = 0.0;  // z_axis: where the axis meets it [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< on the axis, z >= 0 (eq. 1)
  bool refit(const surface_fit::WeightedPoints& fit) {
    surface_fit::QuadricMoments m(std::sqrt(r2max));
    m.add(fit);
    return refit(m);
  }
  /// From the points' moments (units of sqrt(r2max)).
  bool refit(const surface_fit::QuadricMoments& m) {
    surface_fit::ImplicitQuadric next;
    Eigen::Vector3d g;
    if (!surface_fit::fit_implicit_quadric(m, next) || !surface_fit::implicit_axis_normal(next, z_guess, g, &z_axis))
      return false;
    q = next;
    sign = g.z() >= 0.0 ? 1.0 : -1.0;
    normal = sign * g;
    return true;
  }
  double distance(const Eigen::Vector3d& p) const { return sign * surface_fit::implicit_distance(q, p); }
};

class SkinEnvelope {
 public:
  struct Settings {
    int iterations = 5;      ///< reweighting passes (0: the plain fit) [1]
    double deep_cut = 2.5;   ///< biweight cut on the far side [sigma]
    double near_cut = 4.7;   ///< biweight cut on the near side [sigma] (Tukey's 95 % efficiency)
    double min_sigma = 1e-4; ///< floor under the noise scale [m]
  } settings;

  /// fit: the points with their spatial weights; model: fitted to them already. On return the
  /// points carry the envelope's weights and the model is its fit. A pass that fails (an
  /// ill-conditioned fit) ends it with the last good pass's weights and model; false when the
  /// first does, or a distance is not finite.
  /// sigma(): the last noise scale [m] (0 before a pass); kept(): the share of the spatial
  /// weight the envelope keeps [1].
  template <class Model>
  bool apply(surface_fit::WeightedPoints& fit, Model& model) {
    base_.resize(fit.size());
    last_.resize(fit.size());
    for (std::size_t i = 0; i < fit.size(); ++i) last_[i] = base_[i] = fit[i].w();
    e_.resize(fit.size());
    kept_ = 1.0;
    sigma_ = 0.0;
    for (int it = 0; it < settings.iterations; ++it) {
      near_.clear();
      for (std::size_t i = 0; i < fit.size(); ++i) {
        e_[i] = model.distance(fit[i].head<3>());
        if (!std::isfinite(e_[i])) return false;
        if (e_[i] < 0.0) near_.push_back(-e_[i]);
      }
      if (near_.size() < 8) break;
      const std::size_t mid = near_.size() / 2;
      std::nth_element(near_.begin(), near_.begin() + static_cast<std::ptrdiff_t>(mid), near_.end());
      sigma_ = std::max(settings.min_sigma, 1.4826 * near_[mid]);
      double wsum = 0.0, bsum = 0.0;
      for (std::size_t i = 0; i < fit.size(); ++i) {
        const double c = (e_[i] > 0.0 ? settings.deep_cut : settings.near_cut) * sigma_;
        const double u = e_[i] / c;
        fit[i].w() = std::fabs(u) < 1.0 ? base_[i] * (1.0 - u * u) * (1.0 - u * u) : 0.0;
        wsum += fit[i].w();
        bsum += base_[i];
      }
      if (!(wsum > 0.0) || !model.refit(fit)) {  // keep the last good pass
        for (std::size_t i = 0; i < fit.size(); ++i) fit[i].w() = last_[i];
        return it > 0;
      }
      for (std::size_t i = 0; i < fit.size(); ++i) last_[i] = fit[i].w();
      kept_ = bsum > 0.0 ? wsum / bsum : 0.0;
    }
    return true;
  }

  double sigma() const { return sigma_; }
  double kept() const { return kept_; }

 private:
  std::vector<double> base_, last_, e_, near_;  // reused across frames
  double sigma_ = 0.0, kept_ = 1.0;
};

}  // namespace asee
