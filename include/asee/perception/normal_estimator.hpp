// SPDX-License-Identifier: MIT
// NormalEstimator: a run-time choice between the paper's ROI average (Sec. II-C, eq. 1) and the
// tip surface fit (tip_surface_normal.hpp). The tip fit is the default: it is the more accurate
// on narrow and curved anatomy and as accurate on planes (see the reference app's tables).
#pragma once

#include "asee/perception/roi_normal.hpp"
#include "asee/perception/tip_surface_normal.hpp"

#include <cstring>

namespace asee {

enum class NormalMethod : std::uint8_t {
  kTipSurface = 0,  ///< "tip": region grown from the tip, quadric fit evaluated at the tip
  kPaper = 1,       ///< "paper": mean of local PCA normals over the 10 x 10 cm ROI
};

constexpr const char* to_string(NormalMethod m) { return m == NormalMethod::kPaper ? "paper" : "tip"; }

/// Parses "paper" or "tip"; false for anything else.
inline bool parse_normal_method(const char* name, NormalMethod& out) {
  if (name == nullptr) return false;
  if (std::strcmp(name, "paper") == 0) {
    out = NormalMethod::kPaper;
    return true;
  }
  if (std::strcmp(name, "tip") == 0) {
    out = NormalMethod::kTipSurface;
    return true;
  }
  return false;
}

class NormalEstimator {
 public:
  struct Settings {
    NormalMethod method = NormalMethod::kTipSurface;
    RoiSettings roi;  ///< where both methods look, around the probe axis (Sec. II-C: 10 x 10 cm)
  } settings;
  RoiNormal paper;       ///< the paper's estimator; its own settings (local radius) apply
  TipSurfaceNormal tip;  ///< the tip surface fit; its own settings apply

  /// cloud_cam1 [m]; cam1_T_probe maps points from the probe (tip) frame into cam1 [m];
  /// cameras, when given, each point's voxel cameras (the tip fit takes out the offset between
  /// the cameras; the paper's average does not use them).
  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe,
                       const std::vector<VoxelCameras>* cameras = nullptr) {
    return settings.method == NormalMethod::kPaper ? paper.apply(cloud_cam1, cam1_T_probe, settings.roi)
                                                   : tip.apply(cloud_cam1, cam1_T_probe, settings.roi, cameras);
  }
};

}  // namespace asee
