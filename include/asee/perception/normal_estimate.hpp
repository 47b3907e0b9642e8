// SPDX-License-Identifier: MIT
// NormalEstimate: the probe normal with its status and diagnostics (stage h/i), and the averager
// that applies the sign rule of eq. (1) to local normals and renormalizes their mean.
#pragma once

#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace asee {

struct NormalEstimate {
  Status status = Status::kNotInitialized;  ///< kOk only when the normal may be used
  Eigen::Vector3f normal_probe = Eigen::Vector3f::Zero();  ///< unit, z >= 0 (eq. 1); zero if invalid
  Eigen::Vector3f normal_cam1 = Eigen::Vector3f::Zero();   ///< the same normal in cam1; zero if invalid
  std::size_t points_in_roi = 0;  ///< filtered points inside the ROI [points]
  std::size_t points_used = 0;    ///< local normals that entered the average [points]
  float spread_deg = 0.0f;        ///< acos of the mean resultant length of the local normals [deg]
  /// How sure the normal is: the RMS of its angular error, 1 sigma [deg] (the tip estimator's;
  /// 0 where the estimator states none, as the paper's average).
  float sigma_deg = 0.0f;
  bool valid() const { return status == Status::kOk; }
};

/// Accumulates local normals given in the probe frame.
class NormalAverager {
 public:
  void reset() {
    sum_.setZero();
    count_ = 0;
  }
  /// Sign rule of eq. (1): flip so that z >= 0 in the probe frame, then accumulate.
  void add(const Eigen::Vector3d& n_probe) {
    sum_ += n_probe.z() < 0.0 ? Eigen::Vector3d(-n_probe) : n_probe;
    ++count_;
  }
  /// Weighted variant (weights >= 0) for estimators that weight their local normals.
  void add(const Eigen::Vector3d& n_probe, double w) {
    sum_ += w * (n_probe.z() < 0.0 ? Eigen::Vector3d(-n_probe) : n_probe);
    wsum_ += w;
    ++count_;
  }
  std::size_t count() const { return count_; }

  /// Writes normal_probe, normal_cam1, points_used, spread_deg and the status. min_points:
  /// fewer local normals give kTooFewPoints; a resultant too short to normalize gives kDegenerate.
  void finish(std::size_t min_points, const Eigen::Matrix3f& cam1_R_probe, NormalEstimate& out) const {
    out.points_used = count_;
    out.normal_probe.setZero();
    out.normal_cam1.setZero();
    out.spread_deg = 0.0f;
    if (count_ == 0) {
      out.status = out.points_in_roi == 0 ? Status::kEmptyRoi : Status::kTooFewPoints;
      return;
    }
    const double norm = sum_.norm();
    const double total = wsum_ > 0.0 ? wsum_ : static_cast<double>(count_);
    const double resultant = norm / total;  // 1 when all local normals agree
    out.spread_deg = static_cast<float>(std::acos(std::clamp(resultant, 0.0, 1.0)) * kDegPerRad<double>);
    if (count_ < min_points) {
      out.status = Status::kTooFewPoints;
      return;
    }
    if (!(norm > 1e-9 * total) || !std::isfinite(norm)) {
      out.status = Status::kDegenerate;
      return;
    }
    const Eigen::Vector3d n = sum_ / norm;  // renormalize the mean (Sec. II-C)
    out.normal_probe = n.cast<float>();
    out.normal_cam1 = cam1_R_probe * out.normal_probe;
    out.status = Status::kOk;
  }

 private:
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  double wsum_ = 0.0;
  std::size_t count_ = 0;
};

}  // namespace asee
