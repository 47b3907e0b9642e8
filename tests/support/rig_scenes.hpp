// SPDX-License-Identifier: MIT
// Test scenes at the A-SEE 2.0 geometry: the world frame is cam1, both simulated D405s render
// organized clouds of analytic surfaces, and the ground-truth probe normal is known exactly.
#pragma once

#include <asee/core/asee2_rig.hpp>
#include <asee/core/constants.hpp>

#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <random>

namespace asee::test {

struct RigFrames {
  Eigen::Isometry3f cam1_T_cam2 = asee2::cam1_T_cam2<float>();
  Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();
};

/// Renders scene (in cam1 coordinates) from both cameras.
inline void render_pair(sim::Scene& scene, OrganizedCloud& cam1, OrganizedCloud& cam2, std::uint64_t seed,
                        int width = 848, int height = 480, bool noisy = true) {
  sim::DepthCamera cam;
  cam.intrinsics = sim::d405_intrinsics(width, height);
  cam.noise.enabled = noisy;
  std::mt19937_64 rng(seed);
  const RigFrames rig;
  sim::add_probe_body(scene, rig.cam1_T_probe.cast<double>());  // occludes and is seen
  cam.render_cloud(scene, Eigen::Isometry3d::Identity(), cam1, rng);
  cam.render_cloud(scene, rig.cam1_T_cam2.cast<double>(), cam2, rng);
}

/// Unit normal in the probe frame (z >= 0, eq. 1) of a tilt `deg` about the probe-frame `axis`.
inline Eigen::Vector3d tilted_normal_probe(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kRadPerDeg<double>, axis.normalized()) * Eigen::Vector3d::UnitZ();
}

/// A plane through the probe tip whose normal in the probe frame is n_probe; the plane's outward
/// normal (towards the cameras) is -n_probe. Returned in cam1 coordinates.
inline void add_plane_under_tip(sim::Scene& scene, const Eigen::Vector3d& n_probe, double offset_m = 0.0) {
  const RigFrames rig;
  const Eigen::Isometry3d T = rig.cam1_T_probe.cast<double>();
  const Eigen::Vector3d n_cam1 = T.linear() * n_probe;
  scene.add<sim::Plane>(T.translation() + offset_m * n_cam1, -n_cam1);
}

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad<double>;
}

}  // namespace asee::test
