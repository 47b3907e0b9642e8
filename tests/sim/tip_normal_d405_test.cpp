// SPDX-License-Identifier: MIT
// The pipeline's default tip normal estimator on D405-faithful frames: Intel's stereo noise at
// 848x480, the skin indented 2-5 mm over a 15-35 mm radius, the pipeline given a rig with the
// default calibration error. The truth is the undeformed skin's normal where the probe axis meets
// it, in the true probe frame. Goals: forearm (0-1.5 cm off the ridge) <= 1.5 deg mean and
// <= 3 deg max; torso <= 1.2 deg mean and <= 2.5 deg max. ASEE_SIM_RIGID_SKIN=1 and
// ASEE_SIM_EXACT_CALIBRATION=1 in the environment turn the dimple and the calibration error off.
//
// Measured (this estimator, these frames): forearm 0.74 deg mean, 2.16 deg max; torso 0.93 / 2.07.
// Apart, each on top of the noise alone (not one after the other): noise only 0.25 / 0.71
// (forearm), 0.86 / 1.73 (torso); noise and dimple 0.65 / 2.26, 0.89 / 1.73; noise and
// calibration error 0.77 / 1.77, 0.92 / 2.07. The estimator measures camera 2's displacement
// against camera 1 where voxels hold both cameras' points and takes it out (tip_surface_normal.hpp).
// Before it did, cam1_T_cam2's error mapped camera 2's points about 1 mm off camera 1's near the
// tip and the fit tilted across the seam: forearm 1.15 / 3.06 and torso 1.08 / 2.48 with all
// three. What is left of the calibration error is cam1_T_probe's, which nothing the cameras see
// reveals: on the forearm its 0.5 mm tip offset moves the point the normal is taken at across a
// ~36 mm radius of curvature (0.8 deg), plus 0.3 deg of frame rotation. The taking-out costs
// a little where there is no error (noise only, forearm max 0.32 -> 0.71 deg): the measured
// displacement is then noise. All four goals are asserted as set.
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/pressed_frame.hpp"

#include <cstdio>
#include <cstdlib>

using namespace asee;

namespace {

struct Indent {
  double depth, radius;  ///< [m]
};
const Indent kIndents[] = {{0.002, 0.015}, {0.005, 0.015}, {0.0035, 0.025}, {0.002, 0.035}, {0.005, 0.035}};

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad<double>;
}

// One pressed frame (sim/pressed_frame.hpp: the skin `build` adds, dimpled down to the tip, the
// calibration error seeded by the frame) scored by the pipeline's default estimator; 180 deg when
// it gives no normal.
template <class Build>
double error_deg(Build build, const Indent& in, std::uint64_t seed, NormalEstimate* out = nullptr) {
  sim::PressRig rig;  // D405 at 848x480, stereo noise
  rig.calibration.enabled = !std::getenv("ASEE_SIM_EXACT_CALIBRATION");
  sim::Press press;
  press.depth = in.depth;
  press.radius = in.radius;
  press.dimple = !std::getenv("ASEE_SIM_RIGID_SKIN");  // to take the parts apart
  sim::PressedFrame f;
  sim::render_pressed(build, press, rig, seed, f);
  PerceptionPipeline<> p;
  EXPECT_EQ(p.set_rig(f.calibrated.cam1_T_cam2.cast<float>(), f.calibrated.cam1_T_probe.cast<float>()), Status::kOk);
  const NormalEstimate e = p.process(f.cam1, f.cam2).estimate;
  if (out) *out = e;
  if (!e.valid()) return 180.0;
  return angle_deg(e.normal_probe.cast<double>(), f.truth_probe);
}

struct Stats {
  double mean = 0.0, max = 0.0;
  int n = 0;
  void add(double e) {
    mean = (mean * n + e) / (n + 1);
    max = std::max(max, e);
    ++n;
  }
};

}  // namespace

TEST(TipNormalOnD405Frames, ForearmOffTheRidge) {
  Stats s;
  std::uint64_t seed = 200;
  for (double off : sim::kForearmOffsets) {
    const double off_cm = off * 100.0;
    for (const Indent& in : kIndents) {
      auto build = [&](sim::Scene& sc, const Eigen::Isometry3d& T) { return sim::add_forearm(sc, T, off); };
      NormalEstimate e;
      const double err = error_deg(build, in, ++seed, &e);
      EXPECT_TRUE(e.valid()) << to_string(e.status);
      std::printf("[ forearm ] %.1f cm off, dimple %.1f mm / %.0f mm: %.2f deg (%zu points)\n", off_cm,
                  in.depth * 1e3, in.radius * 1e3, err, e.points_used);
      s.add(err);
    }
  }
  std::printf("[ forearm ] mean %.2f deg, max %.2f deg over %d frames\n", s.mean, s.max, s.n);
  EXPECT_LE(s.mean, 1.5);
  EXPECT_LE(s.max, 3.0);
}

TEST(TipNormalOnD405Frames, TorsoTargets) {
  Stats s;
  std::uint64_t seed = 300;
  int k = 0;
  for (double elevation : sim::kTorsoElevations) {
    for (double azimuth : sim::kTorsoAzimuths) {
      for (int rep = 0; rep < 2; ++rep) {
        const Indent& in = kIndents[(k++) % 5];
        auto build = [&](sim::Scene& sc, const Eigen::Isometry3d& T) {
          return sim::add_torso(sc, T, azimuth, elevation, sim::kTorsoProbeTilt);
        };
        NormalEstimate e;
        const double err = error_deg(build, in, ++seed, &e);
        EXPECT_TRUE(e.valid()) << to_string(e.status);
        std::printf("[ torso ] az %.2f el %.2f, dimple %.1f mm / %.0f mm: %.2f deg (%zu points)\n", azimuth, elevation,
                    in.depth * 1e3, in.radius * 1e3, err, e.points_used);
        s.add(err);
      }
    }
  }
  std::printf("[ torso ] mean %.2f deg, max %.2f deg over %d frames\n", s.mean, s.max, s.n);
  EXPECT_LE(s.mean, 1.2);
  EXPECT_LE(s.max, 2.5);
}
