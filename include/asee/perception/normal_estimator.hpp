// SPDX-License-Identifier: MIT
// NormalEstimator: a run-time choice between the paper's ROI average (Sec. II-C, eq. 1) and the
// tip surface fit (tip_surface_normal.hpp). The tip fit is the default: it is the more accurate
// on narrow and curved anatomy and as accurate on planes (see the reference app's tables).
#pragma once

#include "asee/core/setting.hpp"
#include "asee/perception/roi_normal.hpp"
#include "asee/perception/tip_surface_normal.hpp"

#include <cstring>
#include <string>
#include <type_traits>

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

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field); the
  /// method comes as a Choice<NormalMethod>, then the ROI, the tip fit's and the paper's own.
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    using Method = std::conditional_t<std::is_const_v<Self>, const NormalMethod, NormalMethod>;
    f(SettingInfo{"estimator/method", "estimator", "",
                  "normal estimator: 'tip' (surface fit at the tip) or 'paper' (ROI average, eq. 1)"},
      Choice<Method>{self.settings.method, &to_string, &parse_normal_method, "'tip' or 'paper'"});
    auto& roi = self.settings.roi;
    f(SettingInfo{"roi/half_x", "roi-half-x", "m", "ROI half width along probe x, both estimators (Sec. II-C: 10 cm ROI)",
                  Range::above(0, 1)},
      roi.half_x);
    f(SettingInfo{"roi/half_y", "roi-half-y", "m", "ROI half width along probe y", Range::above(0, 1)}, roi.half_y);
    f(SettingInfo{"roi/min_points", "min-points", "points", "paper estimator: fewest local normals for an estimate",
                  Range::closed(1, kMaxSettingCount)},
      roi.min_points);
    TipSurfaceNormal::visit_settings(self.tip, f);
    RoiNormal::visit_settings(self.paper, f);
  }
  /// The rules between its settings: "" when they hold.
  std::string check_settings() const { return tip.check_settings(); }

  /// The ROI pre-crop's half extents in the probe frame's x and y [m] (pipeline roi_precrop):
  /// the ROI, dilated by `margin` [m] plus how far beyond the ROI the method reads (the paper's
  /// average: its local-normal radius; the tip fit reads only ROI points).
  Eigen::Vector2f precrop_half_extent(float margin) const {
    if (settings.method == NormalMethod::kPaper) {
      const float reach = margin + paper.settings.local.radius;
      return Eigen::Vector2f(settings.roi.half_x + reach, settings.roi.half_y + reach);
    }
    const RoiSettings r = tip.reach(settings.roi);  // the tip fit reads out to its fit radius
    return Eigen::Vector2f(r.half_x + margin, r.half_y + margin);
  }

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
