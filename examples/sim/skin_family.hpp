// SPDX-License-Identifier: MIT
// A family of skins that give and of D405 frames as they come, for testing the tip estimator on
// worlds it was not tuned on. Each frame draws, from its seed:
//   - the dimple (sim/skin.hpp): its profile ((1 - s^2)^2, raised cosine, or the flat punch on an
//     elastic half-space outside the probe face's rectangle), 1-6 mm deep, 10-40 mm in extent,
//     the skin moving along an axis between the probe axis and the skin normal;
//   - the motion: resting, or turning at up to 0.5 rad/s about the tip and sliding at up to
//     20 mm/s, the dimple then dragged behind the slide by friction (its centre up to a quarter of
//     its extent off the tip);
//   - the two D405s' timing: no sync pins, so camera 2's frame comes 0-33 ms after camera 1's,
//     the probe (and both cameras on it) moved on by then;
//   - a torso under a resting probe breathing, 5 mm peak to peak at 0.25 Hz: the dimple's depth
//     follows, and camera 2 sees the skin where it has risen to by its own time;
//   - ultrasound gel: specular dropouts over 0-60 % of the pixels within 20 mm of the tip, in
//     blobs, with flying pixels at the blobs' edges;
//   - the rig's calibration error (sim/calibration_error.hpp).
// The truth is the undeformed skin's normal where the probe axis meets it at camera 1's time, in
// the true probe frame (camera 1's frame is the fused cloud's). Example-side code.
#pragma once

#include "sim/pressed_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace asee::sim {

/// The direction the skin moves: the probe axis, the skin normal, or anywhere between.
enum class DimpleAxis { kProbe, kBetween, kNormal };

inline const char* to_string(DimpleAxis a) {
  switch (a) {
    case DimpleAxis::kProbe: return "probe axis";
    case DimpleAxis::kBetween: return "between";
    case DimpleAxis::kNormal: return "skin normal";
  }
  return "?";
}

/// The family's ranges (each frame draws uniformly within them).
struct SkinFamilySettings {
  double depth_min = 0.001, depth_max = 0.006;     ///< dimple depth [m]
  double extent_min = 0.010, extent_max = 0.040;   ///< dimple extent [m]
  double moving_share = 0.5;                       ///< frames taken while turning and sliding [1]
  double max_turn_rate = 0.5;                      ///< [rad/s]
  double max_slide_speed = 0.020;                  ///< [m/s]
  double max_drag = 0.25;                          ///< the dimple's centre off the tip, share of its extent [1]
  double max_camera_offset = 0.033;                ///< camera 2 after camera 1 [s] (one frame at 30 Hz)
  double breathing_amplitude = 0.0025;             ///< half of peak to peak [m]
  double breathing_hz = 0.25;                      ///< [Hz]
  double gel_radius = 0.020;                       ///< gel dropouts within this distance of the tip [m]
  double max_gel_share = 0.6;                      ///< of the pixels within gel_radius [1]
  double gel_blob_px = 6.0;                        ///< blob size: the correlation of the dropout field [px]
  double flying_share = 0.5;                       ///< of a blob's edge pixels that fly [1]
  double flying_range = 0.008;                     ///< a flying pixel moves up to this along its ray [m]
};

/// One frame's draw.
struct SkinDraw {
  DimpleProfile profile = DimpleProfile::kQuartic;
  DimpleAxis axis = DimpleAxis::kProbe;
  double axis_share = 0.0;  ///< 0: the probe axis, 1: the skin normal [1]
  double depth = 0.0;       ///< at camera 1's time [m]
  double extent = 0.0;      ///< [m]
  bool moving = false;
  Eigen::Vector3d turn_rate_probe = Eigen::Vector3d::Zero();  ///< [rad/s], probe frame
  Eigen::Vector3d slide_probe = Eigen::Vector3d::Zero();      ///< [m/s], probe frame (x-y)
  double drag = 0.0;              ///< [1] of the extent
  double camera_offset = 0.0;     ///< camera 2's delay [s]
  bool breathing = false;
  double breathing_phase = 0.0;   ///< at camera 1's time [rad]
  double gel_share = 0.0;         ///< [1]
};

/// The dimple's depth under a resting probe at a breath's phase [rad]: from depth_min to
/// depth_min + twice the amplitude [m].
inline double breath_depth(const SkinFamilySettings& s, double phase) {
  return s.depth_min + s.breathing_amplitude * (1.0 - std::cos(phase));
}

/// Draws a frame of the member (profile, axis); breathing only where the body breathes (torso).
inline SkinDraw draw_skin(DimpleProfile profile, DimpleAxis axis, bool breathes, const SkinFamilySettings& s,
                          std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  SkinDraw d;
  d.profile = profile;
  d.axis = axis;
  d.axis_share = axis == DimpleAxis::kProbe ? 0.0 : axis == DimpleAxis::kNormal ? 1.0 : u(rng);
  d.extent = in(s.extent_min, s.extent_max);
  d.moving = u(rng) < s.moving_share;
  d.camera_offset = in(0.0, s.max_camera_offset);
  d.gel_share = in(0.0, s.max_gel_share);
  if (d.moving) {
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::Vector3d w(g(rng), g(rng), g(rng));
    d.turn_rate_probe = w.normalized() * in(0.0, s.max_turn_rate);
    const double a = in(0.0, 6.283185307179586);
    d.slide_probe = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0) * in(0.0, s.max_slide_speed);
    d.drag = in(0.0, s.max_drag);
  }
  d.breathing = breathes && !d.moving;
  if (d.breathing) {  // the depth rides on the breath
    d.breathing_phase = in(0.0, 6.283185307179586);
    d.depth = breath_depth(s, d.breathing_phase);
  } else {
    d.depth = in(s.depth_min, s.depth_max);
  }
  return d;
}

/// Ultrasound gel on one camera's cloud: blobs of dropouts covering `share` of the points within
/// `radius` of the tip (tip_cam: the tip in that camera's frame), and flying pixels at the blobs'
/// edges, moved along their rays. `field` is a blob-sized correlated noise field.
inline void add_gel(OrganizedCloud& cloud, const Eigen::Vector3d& tip_cam, double share, const SkinFamilySettings& s,
                    CorrelatedNoiseField& field, std::mt19937_64& rng) {
  if (!(share > 0.0) || cloud.points.empty()) return;
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  field.set_kernel(s.gel_blob_px);
  field.generate(w, h, rng());
  const float* f = field.data();
  std::vector<std::size_t> near;
  std::vector<float> values;
  const float r2 = static_cast<float>(s.gel_radius * s.gel_radius);
  const Eigen::Vector3f tip = tip_cam.cast<float>();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (p.allFinite() && (p - tip).squaredNorm() <= r2) {
      near.push_back(i);
      values.push_back(f[i]);
    }
  }
  if (near.empty()) return;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(share * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  const float cut = values[k];  // the lowest `share` of the field drops
  std::vector<char> dropped(cloud.points.size(), 0);
  for (std::size_t i : near)
    if (f[i] < cut) dropped[i] = 1;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i : near) {
    if (dropped[i]) continue;
    const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
    const bool edge = (x > 0 && dropped[i - 1]) || (x + 1 < w && dropped[i + 1]) ||
                      (y > 0 && dropped[i - w]) || (y + 1 < h && dropped[i + w]);
    if (!edge || u(rng) >= s.flying_share) continue;
    Eigen::Vector3f& p = cloud.points[i];
    const float along = static_cast<float>((2.0 * u(rng) - 1.0) * s.flying_range);
    p *= 1.0f + along / p.norm();
  }
  for (std::size_t i : near)
    if (dropped[i]) cloud.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
}

/// The probe's pose change over dt under the draw's motion, in the probe frame: turning about
/// the tip, sliding across the axis.
inline Eigen::Isometry3d probe_motion(const SkinDraw& d, double dt) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d rot = d.turn_rate_probe * dt;
  if (rot.norm() > 0.0) m.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix();
  m.translation() = d.slide_probe * dt;
  return m;
}

/// Renders one frame pair of the member's draw: build(scene, world_T_probe) as for
/// render_pressed (sim/pressed_frame.hpp) adds the undeformed skin through the tip of
/// world_T_probe and returns its normal there (probe frame). World = camera 1's frame at its time.
template <class Build>
void render_family_frame(Build build, const SkinDraw& d, const PressRig& rig, const SkinFamilySettings& s,
                         std::uint64_t seed, PressedFrame& out) {
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d& cam1_T_probe = rig.cam1_T_probe;
  // Camera 2's time: the probe moved on (and both cameras with it), or the breathing skin risen.
  const double dt = d.camera_offset;
  const Eigen::Isometry3d probe2 = cam1_T_probe * probe_motion(d, dt);
  double depth2 = d.depth;
  if (d.breathing) depth2 = breath_depth(s, d.breathing_phase + 6.283185307179586 * s.breathing_hz * dt);
  auto scene_at = [&](Scene& scene, const Eigen::Isometry3d& world_T_probe, double depth, Eigen::Vector3d& truth) {
    truth = build(scene, cam1_T_probe * Eigen::Translation3d(0.0, 0.0, -depth));  // the skin, fixed in the world
    scene.dimple.probe_surface = static_cast<int>(scene.size());
    add_probe_body(scene, world_T_probe);
    Dimple& dm = scene.dimple;
    dm.world_T_probe = world_T_probe;
    dm.depth = depth;
    dm.radius = d.extent;
    dm.profile = d.profile;
    dm.axis_probe = ((1.0 - d.axis_share) * Eigen::Vector3d::UnitZ() + d.axis_share * truth).normalized();
    const Eigen::Vector3d drag_probe = -d.drag * d.extent * d.slide_probe.normalized();
    dm.centre = d.moving && d.slide_probe.norm() > 0.0 ? (dm.probe_R_axis().transpose() * drag_probe).head<2>().eval()
                                                        : Eigen::Vector2d::Zero().eval();
  };
  Scene scene1, scene2;
  Eigen::Vector3d truth2;
  scene_at(scene1, cam1_T_probe, d.depth, out.truth_probe);
  scene_at(scene2, probe2, depth2, truth2);
  const Eigen::Isometry3d world_T_cam2 = probe2 * cam1_T_probe.inverse() * rig.cam1_T_cam2;
  rig.camera.render_cloud(scene1, Eigen::Isometry3d::Identity(), out.cam1, rng);
  rig.camera.render_cloud(scene2, world_T_cam2, out.cam2, rng);
  CorrelatedNoiseField blobs;
  add_gel(out.cam1, cam1_T_probe.translation(), d.gel_share, s, blobs, rng);
  add_gel(out.cam2, world_T_cam2.inverse() * probe2.translation(), d.gel_share, s, blobs, rng);
  CalibrationErrorSettings ce = rig.calibration;
  ce.seed = seed;
  out.calibrated = calibrated_rig(rig.cam1_T_cam2, rig.cam1_T_probe, rig.flange_T_probe, ce);
}

}  // namespace asee::sim
