// SPDX-License-Identifier: MIT
// The contact rim (contact_rim.hpp) on the simulated rig: both D405s at 848x480 with Intel's
// stereo noise, the pipeline told the rig with the default calibration error, a rigid skin plane.
// The probe rolls onto the +x edge of its face while the arm withdraws it (a peel): the -x end
// lifts first, the force goes to zero only when the +x edge leaves the skin. The contact signal
// must report the -x side lifted while the force is still up; an air gap gives share 0; flush
// contact gives share 1. Plus the stage's degenerate inputs and its laws on synthetic rings.
#include <asee/core/constants.hpp>
#include <asee/perception/contact_rim.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/calibration_error.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace asee;

namespace contact_rim_test {

constexpr double kHalfX = 0.030, kHalfY = 0.010;  // the face (sim::ProbeBody) [m]
constexpr double kStiffness = 1000.0;             // skin [N/m]: 1 N/mm, the sim rig's
constexpr double kPress = 0.002;                  // the flush face's depth into the skin [m]: 2 N
constexpr double kWithdrawPerDeg = 0.00025;       // the peel's withdrawal [m/deg]: force 0 at 8 deg

// The skin frame S (surface z_S = 0, body z_S > 0) against the probe: the face `depth` [m] into
// the skin, then rolled by `tilt_deg` about its +x edge (the line x = +half_x, z = 0) so that the
// -x end rises towards the cameras.
Eigen::Isometry3d skin_T_probe(double tilt_deg, double depth) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(kHalfX, 0.0, depth));
  T.rotate(Eigen::AngleAxisd(-tilt_deg * kRadPerDeg<double>, Eigen::Vector3d::UnitY()));
  T.translate(Eigen::Vector3d(-kHalfX, 0.0, 0.0));
  return T;
}

// The simple skin model's force: the penetration of the face's lowest point times the stiffness
// [N] (a probe on one edge still presses with that edge).
double edge_force(const Eigen::Isometry3d& S_T_probe) {
  double deepest = -std::numeric_limits<double>::infinity();
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) deepest = std::max(deepest, (S_T_probe * Eigen::Vector3d(sx * kHalfX, sy * kHalfY, 0.0)).z());
  return kStiffness * std::max(0.0, deepest);
}

struct Frame {
  ContactRimResult contact;
  double force = 0.0;       ///< edge_force [N]
  double axis_force = 0.0;  ///< the sim rig's own model: the tip centre's penetration times k [N]
  Status pipeline = Status::kNotInitialized;
};

// Renders the skin at S_T_probe from both cameras (the probe body occludes and is seen; `seed`
// draws the depth noise), runs the default pipeline on the rig as calibrated with the error
// `rig_seed` draws, then the contact rim on its filtered cloud.
Frame run(const Eigen::Isometry3d& S_T_probe, std::uint64_t seed, std::uint64_t rig_seed) {
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>(), cam1_T_cam2 = asee2::cam1_T_cam2<double>();
  const Eigen::Isometry3d cam1_T_skin = cam1_T_probe * S_T_probe.inverse();
  sim::Scene scene;
  scene.add<sim::Plane>(cam1_T_skin.translation(), -cam1_T_skin.linear().col(2));  // faces the cameras
  sim::add_probe_body(scene, cam1_T_probe);
  sim::DepthCamera cam;  // D405 at 848x480, stereo noise
  std::mt19937_64 rng(seed);
  OrganizedCloud c1, c2;
  cam.render_cloud(scene, Eigen::Isometry3d::Identity(), c1, rng);
  cam.render_cloud(scene, cam1_T_cam2, c2, rng);
  sim::CalibrationErrorSettings ce;
  ce.seed = rig_seed;
  const sim::CalibratedRig known = sim::calibrated_rig(cam1_T_cam2, cam1_T_probe, asee2::flange_T_probe<double>(), ce);
  PerceptionPipeline<> p;
  EXPECT_EQ(p.set_rig(known.cam1_T_cam2.cast<float>(), known.cam1_T_probe.cast<float>()), Status::kOk);
  Frame f;
  f.pipeline = p.process(c1, c2).estimate.status;
  ContactRim rim;
  f.contact = rim.apply(p.filtered_cloud(), p.rig().cam1_T_probe);
  f.force = edge_force(S_T_probe);
  f.axis_force = kStiffness * std::max(0.0, S_T_probe.translation().z());
  return f;
}

void expect_finite(const ContactRimResult& r) {
  EXPECT_TRUE(std::isfinite(r.share) && std::isfinite(r.max_gap) && std::isfinite(r.max_gap_angle));
  for (float g : r.gap) EXPECT_TRUE(std::isfinite(g));
}

}  // namespace contact_rim_test

using namespace contact_rim_test;

// Tolerances from the physics. The -x sector's points lie ~10.5 mm beyond the -x edge (the band's
// middle), 70.5 mm from the +x edge it rolls on, so its gap is 70.5 mm sin(tilt) - depth(tilt)
// with depth = 2 mm - 0.25 mm/deg tilt: it passes the 1.5 mm threshold at 2.4 deg. The D405's
// 0.34 mm depth RMS at 18 cm is averaged away by the sector's median (tens of voxels), but each
// rig's calibration error (0.5 mm probe length, 0.5 mm and 0.3 deg on cam1_T_probe) moves the
// face plane the pipeline believes in by up to ~1.2 mm at the rim: against the gap's slope of
// 1.5 mm/deg, 0.8 deg. Hence lift-off within 1 deg of 2.4, on three rigs (three calibration
// errors), while the force (zero from 8 deg) is still up.
// Measured: lift-off at 3.0 deg on all three (the -x gap 0.2-0.7 mm below the plane's: the
// calibration), the force then 1.25 N of the flush 2 N. The sim rig's own contact model reads the
// penetration on the probe axis only and would call the force 0 from 2.6 deg: wrong for a probe on
// its edge, so it is printed, not asserted on.
TEST(ContactRim, LiftOffAlongOneEdgeShowsBeforeTheForce) {
  for (std::uint64_t rig_seed : {11u, 12u, 13u}) {
    double signal_deg = -1.0, signal_force = -1.0, force_zero_deg = -1.0;
    for (int k = 0; k <= 20; ++k) {
      const double tilt = 0.5 * k, depth = kPress - kWithdrawPerDeg * tilt;
      const Frame f = run(skin_T_probe(tilt, depth), 900 + k, rig_seed);
      const ContactRimResult& c = f.contact;
      ASSERT_EQ(f.pipeline, Status::kOk) << "tilt " << tilt;
      ASSERT_EQ(c.status, Status::kOk) << "tilt " << tilt;
      expect_finite(c);
      const double minus_x = (0.0705 * std::sin(tilt * kRadPerDeg<double>) - depth) / std::cos(tilt * kRadPerDeg<double>);
      std::printf("tilt %4.1f deg: share %.3f (%d/%d), max gap %5.2f mm at %4.0f deg, -x gap %5.2f mm (plane %5.2f), "
                  "force %.2f N (axis %.2f N)\n",
                  tilt, c.share, c.in_contact, c.judged, 1e3 * c.max_gap, c.max_gap_angle * kDegPerRad<float>,
                  1e3 * c.gap[c.sectors / 2], 1e3 * minus_x, f.force, f.axis_force);
      if (force_zero_deg < 0.0 && f.force <= 0.0) force_zero_deg = tilt;
      if (signal_deg < 0.0 && c.share < 1.0f) {
        signal_deg = tilt;
        signal_force = f.force;
        // The first sectors to leave are on the -x side: the largest gap there, and every sector
        // out of contact in the -x half.
        EXPECT_LT(std::cos(c.max_gap_angle), 0.0f) << "lift-off reported on the wrong side at " << tilt << " deg";
        for (int s = 0; s < c.sectors; ++s)
          if (!c.contact[s] && c.count[s] >= 3) {
            EXPECT_LT(std::cos(ContactRim{}.sector_angle(s)), 0.0f) << "sector " << s;
          }
      }
      if (signal_deg >= 0.0 && f.force > 0.0) {  // from lift-off until the force is gone: still the -x side
        EXPECT_LT(c.share, 1.0f) << tilt;
        EXPECT_LT(std::cos(c.max_gap_angle), 0.0f) << tilt;
      }
    }
    std::printf("rig %u: lift-off signalled at %.1f deg (force then %.2f N); the force is zero from %.1f deg\n",
                static_cast<unsigned>(rig_seed), signal_deg, signal_force, force_zero_deg);
    ASSERT_GE(signal_deg, 0.0) << "the contact signal never showed lift-off";
    EXPECT_NEAR(signal_deg, 2.4, 1.0);
    EXPECT_GT(signal_force, 0.0);
    EXPECT_LT(signal_deg, force_zero_deg);
  }
}

// An air gap: the probe 3 mm off the skin, flush. The gap (3 mm) exceeds the 1.5 mm threshold by
// 1.5 mm, more than the calibration error's ~1.2 mm at the rim plus the median's noise, so no
// sector is in contact; the force is 0.
// Flush contact, 0.5 and 2 mm deep: every sector in contact (margin 2-4 mm against ~0.7 mm).
TEST(ContactRim, AirGapGivesShareZeroAndFlushContactShareOne) {
  for (std::uint64_t seed = 31; seed < 41; ++seed) {
    const Frame air = run(skin_T_probe(0.0, -0.003), seed, seed);
    ASSERT_EQ(air.contact.status, Status::kOk);
    expect_finite(air.contact);
    EXPECT_EQ(air.force, 0.0);
    EXPECT_EQ(air.contact.share, 0.0f) << "seed " << seed;
    EXPECT_GE(air.contact.judged, 6) << "seed " << seed;
    EXPECT_NEAR(air.contact.max_gap, 0.003f, 0.001f);
    for (double depth : {0.0005, kPress}) {
      const Frame flush = run(skin_T_probe(0.0, depth), seed + 100, seed);
      ASSERT_EQ(flush.contact.status, Status::kOk);
      expect_finite(flush.contact);
      EXPECT_GT(flush.force, 0.0);
      EXPECT_EQ(flush.contact.share, 1.0f) << "seed " << seed << " depth " << depth;
      EXPECT_EQ(flush.contact.judged, flush.contact.sectors);
      std::printf("seed %u: air gap share %.2f (max gap %.2f mm), flush %.1f mm share %.2f (max gap %.2f mm)\n",
                  static_cast<unsigned>(seed), air.contact.share, 1e3 * air.contact.max_gap, 1e3 * depth,
                  flush.contact.share, 1e3 * flush.contact.max_gap);
    }
  }
}

// Laws on a synthetic ring in the probe frame (cam1 = probe): a point at angle a lands in the
// sector centred nearest a; z within the threshold is contact, beyond it is not; the share is
// contact over judged sectors; an unseen sector is not judged.
TEST(ContactRim, SectorsAndGapsOnASyntheticRing) {
  ContactRim rim;
  const auto& s = rim.settings;
  std::vector<Eigen::Vector3f> cloud;
  const float mid = 0.5f * (s.band_inner + s.band_outer);
  for (int i = 0; i < 720; ++i) {
    const float a = 2.0f * kPi<float> * (static_cast<float>(i) + 0.5f) / 720.0f;
    const Eigen::Vector2f d(std::cos(a), std::sin(a));
    // The ray from the centre at angle a meets the band's mid rectangle at t.
    const float t = std::min((s.face_half_extent.x() + mid) / std::max(std::fabs(d.x()), 1e-6f),
                             (s.face_half_extent.y() + mid) / std::max(std::fabs(d.y()), 1e-6f));
    const float z = d.x() < -0.9f ? 0.005f : 0.0005f;  // lifted beyond -x
    cloud.emplace_back(t * d.x(), t * d.y(), z);
  }
  cloud.emplace_back(0.0f, 0.0f, 0.0f);  // under the face: not in the band
  cloud.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
  const ContactRimResult& r = rim.apply(cloud, Eigen::Isometry3f::Identity());
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.points_in_band, 720u);
  EXPECT_EQ(r.judged, 8);
  EXPECT_EQ(r.in_contact, 7);
  EXPECT_FLOAT_EQ(r.share, 7.0f / 8.0f);
  EXPECT_EQ(r.max_gap_sector, 4);
  EXPECT_NEAR(r.max_gap_angle, kPi<float>, 1e-6f);
  EXPECT_FLOAT_EQ(r.max_gap, 0.005f);
  EXPECT_FALSE(r.contact[4]);
  EXPECT_FLOAT_EQ(r.gap[0], 0.0005f);

  // Move the cloud by a rigid motion and tell the stage: the same result (frames, not numbers).
  Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();
  std::vector<Eigen::Vector3f> moved;
  for (const Eigen::Vector3f& p : cloud) moved.push_back(cam1_T_probe * p);
  const ContactRimResult m = rim.apply(moved, cam1_T_probe);
  EXPECT_EQ(m.in_contact, 7);
  EXPECT_EQ(m.max_gap_sector, 4);

  // Drop the -x sector's points: it is unseen, not lifted.
  std::vector<Eigen::Vector3f> part;
  for (const Eigen::Vector3f& p : cloud)
    if (!(p.allFinite() && p.z() > 0.001f)) part.push_back(p);
  const ContactRimResult& q = rim.apply(part, Eigen::Isometry3f::Identity());
  ASSERT_EQ(q.status, Status::kOk);
  EXPECT_EQ(q.judged, 7);
  EXPECT_EQ(q.count[4], 0u);
  EXPECT_EQ(q.gap[4], 0.0f);
  EXPECT_FLOAT_EQ(q.share, 1.0f);
}

// Degenerate input: no finite point, too few points, a bad transform, bad settings. Never kOk,
// never NaN, share 0.
TEST(ContactRim, DegenerateInputGivesAStatusAndNoNaN) {
  ContactRim rim;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> empty, all_nan(500, Eigen::Vector3f::Constant(nan)),
      few{Eigen::Vector3f(0.04f, 0.0f, 0.0f), Eigen::Vector3f(-0.04f, 0.0f, 0.0f)};
  const Eigen::Isometry3f I = Eigen::Isometry3f::Identity();
  Eigen::Isometry3f bad = I;
  bad.translation().x() = nan;
  struct Case {
    const char* what;
    const std::vector<Eigen::Vector3f>* cloud;
    Eigen::Isometry3f T;
    Status want;
  } cases[] = {{"empty", &empty, I, Status::kEmptyInput},
               {"all NaN", &all_nan, I, Status::kEmptyInput},
               {"two points", &few, I, Status::kTooFewPoints},
               {"NaN transform", &few, bad, Status::kInvalidArgument}};
  for (const Case& c : cases) {
    const ContactRimResult& r = rim.apply(*c.cloud, c.T);
    EXPECT_EQ(r.status, c.want) << c.what;
    EXPECT_EQ(r.share, 0.0f) << c.what;
    EXPECT_EQ(r.judged, 0) << c.what;
    EXPECT_EQ(r.max_gap_sector, -1) << c.what;
    expect_finite(r);
  }
  for (auto set : {+[](ContactRim::Settings& s) { s.sectors = 20; }, +[](ContactRim::Settings& s) { s.band_outer = 0.004f; },
                   +[](ContactRim::Settings& s) { s.gap_threshold = std::numeric_limits<float>::quiet_NaN(); }, +[](ContactRim::Settings& s) { s.min_judged = 9; }}) {
    ContactRim r2;
    set(r2.settings);
    const ContactRimResult& r = r2.apply(few, I);
    EXPECT_EQ(r.status, Status::kInvalidArgument);
    expect_finite(r);
  }
  EXPECT_EQ(ContactRim{}.check_settings(), "");
}
