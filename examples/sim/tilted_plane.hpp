// SPDX-License-Identifier: MIT
// One synthetic frame pair of the A-SEE 2.0 rig: both simulated D405s see a plane through the
// probe tip whose normal is tilted about probe x (asee_demo, asee_custom_stage). The world frame
// is cam1. Example-side code, not part of the library.
#pragma once

#include "sim/depth_camera.hpp"

#include <asee/core/asee2_rig.hpp>
#include <asee/core/constants.hpp>

#include <random>

namespace asee::sim {

/// Renders the plane into cam1 and cam2 (each in its own camera's frame) and returns its true
/// normal in the probe frame (z >= 0, eq. 1). tilt_deg [deg]; the rig's transforms [m].
inline Eigen::Vector3d render_tilted_plane(double tilt_deg, OrganizedCloud& cam1, OrganizedCloud& cam2,
                                           const Eigen::Isometry3d& cam1_T_cam2 = asee2::cam1_T_cam2<double>(),
                                           const Eigen::Isometry3d& cam1_T_probe = asee2::cam1_T_probe<double>()) {
  const Eigen::Vector3d truth_probe =
      Eigen::AngleAxisd(tilt_deg * kRadPerDeg<double>, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  Scene scene;
  scene.add<Plane>(cam1_T_probe.translation(), -(cam1_T_probe.linear() * truth_probe));
  DepthCamera camera;
  std::mt19937_64 rng(7);
  camera.render_cloud(scene, Eigen::Isometry3d::Identity(), cam1, rng);
  camera.render_cloud(scene, cam1_T_cam2, cam2, rng);
  return truth_probe;
}

}  // namespace asee::sim
