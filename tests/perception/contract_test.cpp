// SPDX-License-Identifier: MIT
// The stage contract's optional members (asee/pipeline/stage_contract.hpp) with stages of a
// user's own: their settings reach visit_perception_settings and validate_perception, the ROI
// pre-crop asks the estimator, and a slot without what an option needs goes without it.
#include <asee/pipeline/perception_settings.hpp>

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

using namespace asee;

namespace contract_test {

/// A voxel grid of the user's own: one setting and one rule between settings.
struct EveryPointVoxel {
  struct Settings {
    float leaf = 0.004f;     ///< [m]
    float max_leaf = 0.01f;  ///< [m]
  } settings;
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"my_grid/leaf", "my-leaf", "m", "my grid: leaf", Range::above(0, 1)}, self.settings.leaf);
    f(SettingInfo{"my_grid/max_leaf", "my-max-leaf", "m", "my grid: largest leaf", Range::above(0, 1)},
      self.settings.max_leaf);
  }
  std::string check_settings() const {
    return settings.leaf <= settings.max_leaf ? std::string() : "my_grid/leaf must not exceed my_grid/max_leaf";
  }
  /// Every finite point is its own voxel.
  StageResult apply(const FusedCloud& in, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    for (const Eigen::Vector3f& p : in.points)
      if (p.allFinite()) out.push_back(p);
    return {out.empty() ? Status::kEmptyInput : Status::kOk, in.size(), out.size()};
  }
};

/// An estimator that reads |x|, |y| <= half in the probe frame and says so (precrop_half_extent).
struct SquareEstimator {
  float half = 0.025f;  ///< [m]
  Eigen::Vector2f precrop_half_extent(float margin) const { return Eigen::Vector2f::Constant(half + margin); }
  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Isometry3f&) {
    NormalEstimate e;
    e.status = Status::kOk;
    e.normal_probe = e.normal_cam1 = Eigen::Vector3f::UnitZ();
    e.points_in_roi = cloud.size();
    return e;
  }
};

/// The same without precrop_half_extent: the pipeline then has no pre-crop.
struct PlainEstimator {
  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Isometry3f& t) {
    return SquareEstimator{}.apply(cloud, t);
  }
};

template <class E>
using UserPipeline =
    PerceptionPipeline<ZCrop, Downsample, Fusion, ProbeExclusion, EveryPointVoxel, StatisticalOutlierRemoval, E>;

template <class P>
std::set<std::string> keys(const P& p) {
  std::set<std::string> k;
  visit_perception_settings(p, [&k](const SettingInfo& info, const auto&) { k.insert(info.key); });
  return k;
}

/// 21 x 21 points 1 cm apart on the plane 1 cm beyond the tip (outside the probe box), in cam1.
std::vector<Eigen::Vector3f> grid_under_tip(const Eigen::Isometry3f& cam1_T_probe) {
  std::vector<Eigen::Vector3f> c;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) c.push_back(cam1_T_probe * Eigen::Vector3f(0.01f * i, 0.01f * j, 0.01f));
  return c;
}

}  // namespace contract_test

using namespace contract_test;

TEST(StageContract, TheDefaultEstimatorsPrecropIsTheRegionItReads) {
  PerceptionPipeline<> p;
  static_assert(PerceptionPipeline<>::kRoiPrecrop);
  p.roi_precrop.margin = 0.03f;
  p.estimator.settings.roi.half_x = 0.04f;
  for (NormalMethod m : {NormalMethod::kTipSurface, NormalMethod::kPaper}) {
    p.estimator.settings.method = m;
    // Written out: the paper's average reads the ROI and its local-normal radius, the tip fit
    // the ROI widened to its fit radius.
    const bool paper = m == NormalMethod::kPaper;
    const float r = p.estimator.paper.settings.local.radius, fit = p.estimator.tip.settings.fit_radius;
    const float hx = paper ? p.estimator.settings.roi.half_x + r : std::max(p.estimator.settings.roi.half_x, fit);
    const float hy = paper ? p.estimator.settings.roi.half_y + r : std::max(p.estimator.settings.roi.half_y, fit);
    EXPECT_EQ(p.roi_precrop_half_extent().x(), hx + p.roi_precrop.margin) << to_string(m);
    EXPECT_EQ(p.roi_precrop_half_extent().y(), hy + p.roi_precrop.margin) << to_string(m);
  }
}

TEST(StageContract, AStageOfYourOwnBringsItsSettingsAndItsRules) {
  UserPipeline<SquareEstimator> p;
  const std::set<std::string> k = keys(p);
  for (const char* key : {"my_grid/leaf", "my_grid/max_leaf", "z_crop/z_min", "outlier_removal/k",
                          "roi_precrop/enabled", "near_dz_quantile"})
    EXPECT_EQ(k.count(key), 1u) << key;
  for (const char* key : {"voxel_grid/leaf", "estimator/method", "tip/fit_radius"})
    EXPECT_EQ(k.count(key), 0u) << key << ": its stage is not in this pipeline";
  EXPECT_EQ(k.size(), 2u + 2 + 2 + 2 + 2 + 1 + 2);  // crop, sampler, box, grid, outliers, near_dz, precrop

  // The visitor writes the user's field; the ranges and the stage's own rule come from it.
  with_setting([&p](auto&& f) { visit_perception_settings(p, f); }, "my_grid/leaf", [](auto&& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, float>) field = 0.02f;
  });
  EXPECT_EQ(p.voxel_grid.settings.leaf, 0.02f);
  EXPECT_EQ(validate_perception(p), "my_grid/leaf must not exceed my_grid/max_leaf");
  p.voxel_grid.settings.leaf = 0.0f;
  EXPECT_EQ(validate_perception(p), "my_grid/leaf = 0 is outside (0, 1] [m]");
  p.voxel_grid.settings.leaf = 0.004f;
  EXPECT_EQ(validate_perception(p), "");
  // The rules of the library's stages still hold beside it.
  p.crop.settings.z_min = 0.3f;
  EXPECT_EQ(validate_perception(p), "z_crop/z_min must be below z_crop/z_max");
}

TEST(StageContract, ThePrecropAsksTheEstimatorAndIsAbsentWithoutIt) {
  UserPipeline<SquareEstimator> with;
  const std::vector<Eigen::Vector3f> cam1 = grid_under_tip(with.rig().cam1_T_probe), none;
  EXPECT_EQ(with.process(cam1, none).counts.after_probe_exclusion, cam1.size());
  with.roi_precrop.enabled = true;
  with.roi_precrop.margin = 0.0f;
  EXPECT_EQ(with.process(cam1, none).counts.after_probe_exclusion, 5u * 5u);  // |x|, |y| <= 2.5 cm
  with.estimator.half = 0.035f;
  EXPECT_EQ(with.process(cam1, none).counts.after_probe_exclusion, 7u * 7u);

  UserPipeline<PlainEstimator> without;
  static_assert(!UserPipeline<PlainEstimator>::kRoiPrecrop);
  EXPECT_EQ(keys(without).count("roi_precrop/enabled"), 0u) << "an option the pipeline cannot take is not offered";
  EXPECT_EQ(validate_perception(without), "");
  without.roi_precrop.enabled = true;  // set in code: refused, and process() does not crop
  EXPECT_TRUE(validate_perception(without).rfind("roi_precrop/enabled", 0) == 0) << validate_perception(without);
  EXPECT_EQ(without.process(cam1, none).counts.after_probe_exclusion, cam1.size());
}
