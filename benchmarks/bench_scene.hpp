// SPDX-License-Identifier: MIT
// The benchmark scene, shared by asee_bench and the tests that check the reference chains on it:
// a frame in contact. A torso-like ellipsoid (curved) is pressed by the probe at the reference
// force, 3.5 N on 1 N/mm skin, so the skin, undeformed 3.5 mm above the tip, dimples down to it
// over 15 mm (sim/skin.hpp); the probe body is in view; both D405s render with their stereo depth
// noise (sim/d405_noise.hpp) at the A-SEE 2.0 rig geometry; fixed seed.
#pragma once

#include <asee/core/asee2_rig.hpp>
#include <asee/points/organized_cloud.hpp>

#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <random>

namespace asee::bench {

/// Renders the scene from both cameras (cam1 and cam2 in their own frames); returns the
/// undeformed skin's normal where the probe axis meets it, in the probe frame.
inline Eigen::Vector3d render_bench_scene(OrganizedCloud& cam1, OrganizedCloud& cam2, int width = 848, int height = 480) {
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  const double press = 0.0035;  // F / k [m]
  sim::Scene scene;
  const Eigen::Vector3d truth =
      sim::add_torso(scene, cam1_T_probe * Eigen::Translation3d(0.0, 0.0, -press), 0.5, 0.2, 0.1);
  scene.dimple.probe_surface = static_cast<int>(scene.size());
  sim::add_probe_body(scene, cam1_T_probe);
  scene.dimple.world_T_probe = cam1_T_probe;
  scene.dimple.depth = press;
  scene.dimple.radius = 0.015;
  sim::DepthCamera cam;
  cam.intrinsics = sim::d405_intrinsics(width, height);
  std::mt19937_64 rng(42);
  cam.render_cloud(scene, Eigen::Isometry3d::Identity(), cam1, rng);
  cam.render_cloud(scene, asee2::cam1_T_cam2<double>(), cam2, rng);
  return truth;
}

}  // namespace asee::bench
