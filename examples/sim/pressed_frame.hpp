// SPDX-License-Identifier: MIT
// One frame pair of the probe held pressed into the skin, in cam1 coordinates: the skin is built
// `depth` above the tip (its undeformed surface crosses the probe axis there) and dimples down to
// the tip (sim/skin.hpp); both D405s see it; the pipeline is told the rig with a calibration error
// seeded by the frame. The truth is the undeformed skin's normal where the probe axis meets it,
// in the TRUE probe frame. Example-side code, not part of the library.
#pragma once

#include "sim/calibration_error.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <asee/core/asee2_rig.hpp>

namespace asee::sim {

/// The pressed scenes' targets: the forearm with the probe 0-1.5 cm off the ridge; 12 torso
/// targets (rows at 4 elevations, each anterior, anterior-lateral, lateral), the probe tilted
/// 0.15 rad off the normal (sim::add_forearm, sim::add_torso) [m, rad].
inline constexpr double kForearmOffsets[] = {0.0, 0.005, 0.010, 0.015};
inline constexpr double kTorsoElevations[] = {0.45, 0.15, -0.15, -0.45};
inline constexpr double kTorsoAzimuths[] = {0.0, 0.7, 1.25};
inline constexpr double kTorsoProbeTilt = 0.15;

/// How the probe presses the skin.
struct Press {
  double depth = 0.0;     ///< tip below the undeformed skin, along the probe axis [m]
  double radius = 0.015;  ///< where the dimple has faded to 0 [m]
  bool dimple = true;     ///< false: the skin stays undeformed (the tip inside it)
};

/// The cameras and the rig that see the press: the truth, and the size of the calibration error.
struct PressRig {
  DepthCamera camera;  ///< both D405s (intrinsics, noise)
  Eigen::Isometry3d cam1_T_cam2 = asee2::cam1_T_cam2<double>();
  Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  Eigen::Isometry3d flange_T_probe = asee2::flange_T_probe<double>();
  CalibrationErrorSettings calibration{};  ///< its seed is replaced by the frame's
};

struct PressedFrame {
  OrganizedCloud cam1, cam2;  ///< each in its own camera's frame [m]
  Eigen::Vector3d truth_probe = Eigen::Vector3d::UnitZ();  ///< undeformed skin's normal, true probe frame (eq. 1)
  CalibratedRig calibrated;   ///< the rig as the pipeline knows it: give the pipeline this
};

/// Renders one pressed frame: build(scene, world_T_probe) adds the skin touching the tip of
/// world_T_probe and returns its normal there in the probe frame (sim/scenes.hpp); it is given
/// the true probe pose moved back by press.depth along its axis. `seed` draws the depth noise and
/// the calibration error's direction.
template <class Build>
void render_pressed(Build build, const Press& press, const PressRig& rig, std::uint64_t seed, PressedFrame& out) {
  Scene scene;
  out.truth_probe = build(scene, rig.cam1_T_probe * Eigen::Translation3d(0.0, 0.0, -press.depth));
  scene.dimple.probe_surface = static_cast<int>(scene.size());
  add_probe_body(scene, rig.cam1_T_probe);
  scene.dimple.world_T_probe = rig.cam1_T_probe;
  scene.dimple.depth = press.dimple ? press.depth : 0.0;
  scene.dimple.radius = press.radius;
  std::mt19937_64 rng(seed);
  rig.camera.render_cloud(scene, Eigen::Isometry3d::Identity(), out.cam1, rng);
  rig.camera.render_cloud(scene, rig.cam1_T_cam2, out.cam2, rng);
  CalibrationErrorSettings ce = rig.calibration;
  ce.seed = seed;
  out.calibrated = calibrated_rig(rig.cam1_T_cam2, rig.cam1_T_probe, rig.flange_T_probe, ce);
}

}  // namespace asee::sim
