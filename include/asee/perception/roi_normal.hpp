// SPDX-License-Identifier: MIT
// Stage h, part 2: the probe normal as in the paper (Sec. II-C, eq. 1): the average of the local
// normals over a 10 x 10 cm rectangle of the probe frame's x-y plane centred under the tip, each
// local normal first flipped so that z >= 0 in the probe frame (eq. 1), the mean renormalized.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/perception/local_normals.hpp"
#include "asee/perception/normal_estimate.hpp"

namespace asee {

/// ROI: |x| <= half_x and |y| <= half_y in the probe frame (a prism along the probe axis).
struct RoiSettings {
  float half_x = 0.05f;           ///< half width along probe x [m] (10 cm ROI, Sec. II-C)
  float half_y = 0.05f;           ///< half width along probe y [m]
  std::size_t min_points = 300;   ///< fewer local normals give kTooFewPoints [points]
  bool valid() const { return half_x > 0.0f && half_y > 0.0f && std::isfinite(half_x) && std::isfinite(half_y); }
  bool contains(const Eigen::Vector3f& p_probe) const {
    return std::fabs(p_probe.x()) <= half_x && std::fabs(p_probe.y()) <= half_y;
  }
};

class RoiNormal {
 public:
  struct Settings {
    LocalNormals::Settings local;
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field). The
  /// ROI is the caller's (NormalEstimator describes it).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"local/radius", "normal-radius", "m",
                  "paper estimator: local-normal neighbourhood radius (this library's choice, 3 voxels)",
                  Range::above(0, 1)},
      self.settings.local.radius);
    f(SettingInfo{"local/min_neighbours", "min-neighbours", "points",
                  "paper estimator: fewer neighbours give no local normal (a plane needs 3)",
                  Range::closed(3, kMaxSettingCount)},
      self.settings.local.min_neighbours);
  }

  /// cloud_cam1: the filtered, fused cloud in cam1 [m]; cam1_T_probe maps points from the probe
  /// (tip) frame into cam1 [m] (the rig's); roi: where, around the probe axis, to average.
  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe,
                       const RoiSettings& roi = RoiSettings{}) {
    NormalEstimate est;
    if (!roi.valid() || !cam1_T_probe.matrix().allFinite()) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    if (cloud_cam1.empty()) {
      est.status = Status::kEmptyInput;
      return est;
    }
    for (const auto& p : cloud_cam1) {
      if (!p.allFinite()) {
        est.status = Status::kNonFiniteInput;
        return est;
      }
    }
    local_.settings = settings.local;
    const Status s = local_.index(cloud_cam1);
    if (s != Status::kOk) {
      est.status = s;
      return est;
    }
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    const Eigen::Matrix3d probe_R_cam1 = probe_T_cam1.linear().cast<double>();
    avg_.reset();
    for (const auto& p : cloud_cam1) {
      if (!roi.contains(probe_T_cam1 * p)) continue;
      ++est.points_in_roi;
      Eigen::Vector3d n_cam1;
      if (local_.normal_at(cloud_cam1, p, n_cam1)) avg_.add(probe_R_cam1 * n_cam1);
    }
    avg_.finish(roi.min_points, cam1_T_probe.linear(), est);
    return est;
  }

 private:
  LocalNormals local_;
  NormalAverager avg_;
};

}  // namespace asee
