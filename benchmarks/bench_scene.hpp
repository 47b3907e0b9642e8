// SPDX-License-Identifier: MIT
// The benchmark scene, shared by asee_bench and the tests that check the reference chains on it:
// a frame in contact, with skin filling both views. A broad abdomen (an ellipsoid 60 cm wide,
// 80 cm long, 30 cm deep, the probe on its front below the middle) is pressed by the probe at the
// reference force, 3.5 N on 1 N/mm skin, so the skin, undeformed 3.5 mm above the tip, dimples
// down to it over 15 mm (sim/skin.hpp); the probe body is in view; both D405s render at 848x480
// with their stereo depth noise (sim/d405_noise.hpp) at the A-SEE 2.0 rig geometry; fixed seed.
// Skin covers about nine tenths of each image within the z-crop's 25 cm.
#pragma once

#include <asee/core/asee2_rig.hpp>
#include <asee/points/organized_cloud.hpp>

#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <random>

namespace asee::bench {

/// Renders a body pressed by the probe as the benchmark scene is: add_body(scene, world_T_surface)
/// adds the undeformed body through the tip lifted by the press and returns its true normal
/// (probe frame); the probe body in view, the dimple, both cameras with D405 noise (seed).
template <class AddBody>
Eigen::Vector3d render_pressed_scene(AddBody&& add_body, OrganizedCloud& cam1, OrganizedCloud& cam2,
                                     std::uint64_t seed = 42, int width = 848, int height = 480) {
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  const double press = 0.0035;  // F / k [m]
  sim::Scene scene;
  const Eigen::Isometry3d surface = cam1_T_probe * Eigen::Translation3d(0.0, 0.0, -press);
  const Eigen::Vector3d truth = add_body(scene, surface);
  scene.dimple.probe_surface = static_cast<int>(scene.size());
  sim::add_probe_body(scene, cam1_T_probe);
  scene.dimple.world_T_probe = cam1_T_probe;
  scene.dimple.depth = press;
  scene.dimple.radius = 0.015;
  sim::DepthCamera cam;
  cam.intrinsics = sim::d405_intrinsics(width, height);
  std::mt19937_64 rng(seed);
  cam.render_cloud(scene, Eigen::Isometry3d::Identity(), cam1, rng);
  cam.render_cloud(scene, asee2::cam1_T_cam2<double>(), cam2, rng);
  return truth;
}

/// The benchmark's body: semi-axes [m] and where the probe sits on it (sim::add_torso).
struct BenchBody {
  sim::TorsoGeometry geometry{Eigen::Vector3d(0.30, 0.40, 0.15)};
  double azimuth = 0.0, elevation = -0.2, probe_tilt = 0.1;  ///< [rad]
  Eigen::Vector3d add(sim::Scene& sc, const Eigen::Isometry3d& T) const {
    return sim::add_torso(sc, T, azimuth, elevation, probe_tilt, geometry);
  }
};

/// Renders the scene from both cameras (cam1 and cam2 in their own frames); returns the
/// undeformed skin's normal where the probe axis meets it, in the probe frame.
inline Eigen::Vector3d render_bench_scene(OrganizedCloud& cam1, OrganizedCloud& cam2, int width = 848, int height = 480,
                                          std::uint64_t seed = 42) {
  const auto body = [](sim::Scene& sc, const Eigen::Isometry3d& T) { return BenchBody{}.add(sc, T); };
  return render_pressed_scene(body, cam1, cam2, seed, width, height);
}

}  // namespace asee::bench
