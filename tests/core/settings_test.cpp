// SPDX-License-Identifier: MIT
// The settings' one description (core/setting.hpp and its three tables): every key and flag
// once, every default inside its own range, each range and each rule between settings refused
// with a message naming the setting; and the rig held once by the pipeline.
#include <asee/control/controller_settings.hpp>
#include <asee/pipeline/perception_settings.hpp>
#include <asee/pipeline/workflow_settings.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

using namespace asee;

namespace {

/// Every (key, flag) of the three tables.
struct Names {
  std::multiset<std::string> keys, flags;
  int count = 0;
  template <class T>
  void operator()(const SettingInfo& info, const T&) {
    ++count;
    keys.insert(info.key);
    if (info.flag) flags.insert(info.flag);
    EXPECT_NE(std::string(info.what), "") << info.key;
  }
};

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(Settings, EveryKeyAndFlagIsDescribedOnce) {
  const PerceptionPipeline<> p;
  const ProbeControllerSettings<double> c;
  const WorkflowSettings w;
  Names n;
  visit_perception_settings(p, n);
  const int perception = n.count;
  visit_controller_settings(c, n);
  visit_workflow_settings(w, n);
  EXPECT_EQ(perception, 29);
  EXPECT_EQ(n.count, 29 + 33 + 5);  // a row removed would leave its setting without a front end
  for (const std::string& k : n.keys) EXPECT_EQ(n.keys.count(k), 1u) << k;
  // asee_franka offers the controller's and the workflow's flags in one command line.
  for (const std::string& f : n.flags) EXPECT_EQ(n.flags.count(f), 1u) << f;
}

TEST(Settings, TheDefaultsLieInTheirOwnRanges) {
  EXPECT_EQ(validate_perception(PerceptionPipeline<>()), "");
  EXPECT_EQ(validate(ProbeControllerSettings<double>()), "");
  EXPECT_EQ(validate_workflow(WorkflowSettings()), "");
}

TEST(Settings, ARangeIsCheckedWithItsOpenAndClosedEnds) {
  EXPECT_TRUE(Range::above(0, 1).contains(1.0));
  EXPECT_FALSE(Range::above(0, 1).contains(0.0));
  EXPECT_FALSE(Range::open(0, 1).contains(1.0));
  EXPECT_TRUE(Range::closed(0, 1).contains(0.0));
  EXPECT_FALSE(Range::closed(0, 1).contains(std::nan("")));
  EXPECT_FALSE(Range::at_least(0).contains(INFINITY));
  EXPECT_EQ(to_string(Range::above(0, 1)), "(0, 1]");
  EXPECT_EQ(to_string(Range::at_least(3)), "[3, inf)");
}

TEST(Settings, PerceptionRangesAndRulesNameTheSetting) {
  PerceptionPipeline<> p;
  p.voxel_grid.settings.leaf = 0.0f;
  EXPECT_EQ(validate_perception(p), "voxel_grid/leaf = 0 is outside (0, 1] [m]");
  p = PerceptionPipeline<>();
  p.probe_exclusion.settings.box_min_probe.y() = std::nanf("");
  EXPECT_TRUE(has(validate_perception(p), "probe_exclusion/box_min_probe = nan")) << validate_perception(p);
  p = PerceptionPipeline<>();
  p.crop.settings.z_min = 0.3f;
  EXPECT_EQ(validate_perception(p), "z_crop/z_min must be below z_crop/z_max");
  p = PerceptionPipeline<>();
  p.probe_exclusion.settings.box_min_probe.x() = 0.05f;
  EXPECT_TRUE(has(validate_perception(p), "box_min_probe must not exceed box_max_probe"));
  // The soak's 8 mm voxels with the default 9 mm reach: the region would break into islands.
  p = PerceptionPipeline<>();
  p.voxel_grid.settings.leaf = 0.008f;
  EXPECT_EQ(validate_perception(p), "tip/connect_radius must be at least 2 voxel_grid/leaf");
  p.estimator.tip.settings.connect_radius = 0.018f;
  EXPECT_EQ(validate_perception(p), "");
  p.estimator.tip.settings.seed_fallback_radius = 0.01f;  // below the 2 cm seed radius
  EXPECT_EQ(validate_perception(p), "tip/seed_fallback_radius must be 0 or at least tip/seed_radius");
}

TEST(Settings, ControllerAndWorkflowRangesAndRulesNameTheSetting) {
  ProbeControllerSettings<double> c;
  c.force.smoothing = 1.0;
  EXPECT_EQ(validate(c), "force/smoothing = 1 is outside [0.1, 1) [1]");
  c = {};
  c.force_tare.min_samples = 129;
  EXPECT_TRUE(has(validate(c), "force_tare/min_samples = 129"));
  c = {};
  c.safety.retract_speed = 0.06;
  EXPECT_EQ(validate(c), "safety/retract_speed must not exceed safety/max_linear_speed");
  c = {};
  c.force.d_threshold = 0.0;  // the rig's, not in the table: still checked
  EXPECT_TRUE(has(validate(c), "d_threshold"));
  WorkflowSettings w;
  w.q_home(3) = 10.0;
  EXPECT_TRUE(has(validate_workflow(w), "q_home = 10 is outside")) << validate_workflow(w);
  w = {};
  w.return_max_qdot = 0.0;
  EXPECT_EQ(validate_workflow(w), "workflow/return_max_qdot = 0 is outside (0, 2] [rad/s]");
  // The Franka "ready" pose lies inside both arms' soft limits; joint 6 at 0.3 rad lies inside
  // the Panda's (q6 >= -0.0175 + 0.05) but below the FR3's (q6 >= 0.54092 + 0.05).
  w = {};
  EXPECT_EQ(validate_workflow(w, panda_model(), 0.05), "");
  EXPECT_EQ(validate_workflow(w, fr3_model(), 0.05), "");
  w.q_home(5) = 0.3;
  EXPECT_EQ(validate_workflow(w, panda_model(), 0.05), "");
  EXPECT_TRUE(has(validate_workflow(w, fr3_model(), 0.05), "q_home: joint 6 lies outside"));
}

TEST(Settings, TheVisitorWritesTheFieldsItDescribes) {
  PerceptionPipeline<> p;
  visit_perception_settings(p, [](const SettingInfo& info, auto&& field) {
    using T = std::remove_reference_t<decltype(field)>;
    if constexpr (std::is_same_v<T, float>) {
      if (std::string(info.key) == "tip/fit_radius") field = 0.03f;
    } else if constexpr (!std::is_arithmetic_v<T> && !std::is_base_of_v<Eigen::DenseBase<T>, T>) {
      field.parse("paper", field.value);  // the Choice of estimator/method
    }
  });
  EXPECT_EQ(p.estimator.tip.settings.fit_radius, 0.03f);
  EXPECT_EQ(p.estimator.settings.method, NormalMethod::kPaper);
}

TEST(Rig, ThePipelineHoldsItOnceAndRefusesWhatIsNotARigidMotion) {
  PerceptionPipeline<> p;
  const Eigen::Isometry3f probe0 = p.rig().cam1_T_probe;
  EXPECT_TRUE(p.rig().cam1_T_probe.isApprox(asee2::cam1_T_probe<float>()));
  Eigen::Isometry3f scaled = Eigen::Isometry3f::Identity();
  scaled.linear() *= 1.01f;  // not orthonormal
  EXPECT_EQ(p.set_rig(Eigen::Isometry3f::Identity(), scaled), Status::kInvalidArgument);
  Eigen::Isometry3f nan = Eigen::Isometry3f::Identity();
  nan.translation().x() = std::nanf("");
  EXPECT_EQ(p.set_rig(nan, probe0), Status::kInvalidArgument);
  Eigen::Isometry3f mirror = Eigen::Isometry3f::Identity();
  mirror.linear()(2, 2) = -1.0f;  // orthonormal, but a reflection
  EXPECT_EQ(p.set_rig(Eigen::Isometry3f::Identity(), mirror), Status::kInvalidArgument);
  EXPECT_TRUE(p.rig().cam1_T_probe.isApprox(probe0)) << "a refused rig leaves the last one";
  Eigen::Isometry3f moved = probe0;
  moved.translation().z() += 0.01f;
  EXPECT_EQ(p.set_rig(Eigen::Isometry3f::Identity(), moved), Status::kOk);
  EXPECT_TRUE(p.rig().cam1_T_probe.isApprox(moved));
  EXPECT_TRUE(p.rig().cam1_T_cam2.isApprox(Eigen::Isometry3f::Identity()));
}
