// SPDX-License-Identifier: MIT
// Local normals and the ROI probe normal (eq. 1) against analytic surfaces: tilted planes,
// spheres and cylinders rendered by simulated D405s with depth noise growing with z^2.
#include <asee/perception/organized_normal.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/scenes.hpp"

#include <random>
#include "support/rig_scenes.hpp"

using namespace asee;
using asee::test::angle_deg;

namespace {
// Stages b-h in the paper's order on one frame pair, with the paper's estimator.
NormalEstimate run_chain(const OrganizedCloud& c1, const OrganizedCloud& c2, std::vector<Eigen::Vector3f>* filtered = nullptr) {
  PerceptionPipeline<> p;
  p.estimator.settings.method = NormalMethod::kPaper;
  const PerceptionResult& r = p.process(c1, c2);
  if (filtered) *filtered = p.filtered_cloud();
  return r.estimate;
}
}  // namespace

TEST(LocalNormals, TiltedPlanesWithDepthNoise) {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  for (int deg = 0; deg <= 60; deg += 15) {
    const Eigen::Vector3f n = Eigen::AngleAxisf(float(deg) * kRadPerDeg<float>, Eigen::Vector3f(1, 2, 0).normalized()) *
                              Eigen::Vector3f::UnitZ();
    const Eigen::Vector3f c(0, 0, 0.2f);
    std::vector<Eigen::Vector3f> pts;
    const Eigen::Vector3f e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    for (int i = 0; i < 6000; ++i) {
      Eigen::Vector3f p = c + u(rng) * e1 + u(rng) * e2;
      p.z() += 0.002f * p.z() * p.z() * g(rng);  // sigma = k z^2 along the viewing axis
      pts.push_back(p);
    }
    LocalNormals ln;
    std::vector<Eigen::Vector3f> normals;
    ASSERT_EQ(ln.apply(pts, normals).status, Status::kOk);
    // Error of a PCA normal ~ sigma / (r_rms sqrt(N)): 8e-5 / (0.0085 * sqrt(25)) = 0.1 deg; 5x margin.
    for (std::size_t i = 0; i < pts.size(); i += 97) {
      if (!normals[i].allFinite()) continue;
      const double e = std::min(angle_deg(normals[i].cast<double>(), n.cast<double>()),
                                angle_deg(-normals[i].cast<double>(), n.cast<double>()));
      EXPECT_LT(e, 0.5) << "tilt " << deg << " point " << i;
    }
  }
}

TEST(LocalNormals, SphereAndCylinderNormalsAreRadial) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d c(0, 0, 0.3);
  const double R = 0.08;
  std::vector<Eigen::Vector3f> sphere, cyl;
  for (int i = 0; i < 40000; ++i) {
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() < 1e-3) continue;
    sphere.push_back((c + R * d.normalized()).cast<float>());
    const double th = kPi<double> * u(rng);
    cyl.push_back(Eigen::Vector3d(0.1 * u(rng), 0.03 * std::cos(th), 0.2 + 0.03 * std::sin(th)).cast<float>());
  }
  LocalNormals ln;
  ln.settings.radius = 0.01f;
  std::vector<Eigen::Vector3f> ns;
  ASSERT_EQ(ln.apply(sphere, ns).status, Status::kOk);
  // Curvature bias of a symmetric cap is zero; residual from float coordinates and sampling.
  for (std::size_t i = 0; i < sphere.size(); i += 101) {
    if (!ns[i].allFinite()) continue;
    const Eigen::Vector3d truth = (sphere[i].cast<double>() - c).normalized();
    EXPECT_LT(std::min(angle_deg(ns[i].cast<double>(), truth), angle_deg(-ns[i].cast<double>(), truth)), 1.0);
  }
  ASSERT_EQ(ln.apply(cyl, ns).status, Status::kOk);
  for (std::size_t i = 0; i < cyl.size(); i += 101) {
    if (!ns[i].allFinite() || std::fabs(cyl[i].x()) > 0.09f) continue;
    const Eigen::Vector3d truth = Eigen::Vector3d(0, cyl[i].y(), cyl[i].z() - 0.2).normalized();
    EXPECT_LT(std::min(angle_deg(ns[i].cast<double>(), truth), angle_deg(-ns[i].cast<double>(), truth)), 1.5);
  }
}

TEST(RoiNormal, WholeChainOnTiltedPlanesAtTheRigGeometry) {
  // Tilts 0-60 deg about several probe-frame axes; the plane passes through the probe tip.
  const Eigen::Vector3d axes[] = {{1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {-1, 2, 0}};
  int cases = 0;
  for (int deg = 0; deg <= 60; deg += 15) {
    for (const auto& axis : axes) {
      if (deg == 0 && cases > 0) break;
      sim::Scene scene;
      const Eigen::Vector3d truth = test::tilted_normal_probe(deg, axis);
      test::add_plane_under_tip(scene, truth);
      OrganizedCloud c1, c2;
      test::render_pair(scene, c1, c2, 100 + cases, 424, 240);
      const NormalEstimate est = run_chain(c1, c2);
      ASSERT_EQ(est.status, Status::kOk) << "tilt " << deg << " " << to_string(est.status);
      EXPECT_GE(est.normal_probe.z(), 0.0f);                          // eq. (1)
      EXPECT_NEAR(est.normal_probe.norm(), 1.0f, 1e-6f);              // renormalized
      EXPECT_LT(angle_deg(est.normal_probe.cast<double>(), truth), 0.5) << "tilt " << deg << " axis " << axis.transpose();
      EXPECT_GE(est.points_used, 300u);
      EXPECT_LT(est.spread_deg, 5.0f);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 17);
}

TEST(RoiNormal, SignRuleSurvivesAFlippedProbeFrame) {
  sim::Scene scene;
  const Eigen::Vector3d truth = test::tilted_normal_probe(20, {1, 0, 0});
  test::add_plane_under_tip(scene, truth);
  OrganizedCloud c1, c2;
  test::render_pair(scene, c1, c2, 3, 424, 240);
  std::vector<Eigen::Vector3f> filtered;
  const NormalEstimate a = run_chain(c1, c2, &filtered);
  ASSERT_TRUE(a.valid());
  // Same ROI, probe frame turned upside down (z flips): the sign rule still gives z >= 0.
  RoiNormal roi;
  const Eigen::Isometry3f flipped = test::RigFrames().cam1_T_probe * Eigen::AngleAxisf(kPi<float>, Eigen::Vector3f::UnitX());
  const NormalEstimate b = roi.apply(filtered, flipped);
  ASSERT_TRUE(b.valid());
  EXPECT_GE(b.normal_probe.z(), 0.0f);
  // Rx(pi) maps (x, y, z) to (x, -y, -z); eq. (1) then flips the whole vector.
  const Eigen::Vector3f expect(-a.normal_probe.x(), a.normal_probe.y(), a.normal_probe.z());
  EXPECT_LT((b.normal_probe - expect).norm(), 1e-5f);
  // Averager: mixed-sign inputs average as if all had z >= 0.
  NormalAverager avg;
  const Eigen::Vector3d n = truth;
  for (int i = 0; i < 10; ++i) avg.add(i % 2 ? n : Eigen::Vector3d(-n));
  NormalEstimate e;
  e.points_in_roi = 10;
  avg.finish(1, Eigen::Matrix3f::Identity(), e);
  ASSERT_TRUE(e.valid());
  EXPECT_LT(angle_deg(e.normal_probe.cast<double>(), n), 1e-4);
  EXPECT_NEAR(e.spread_deg, 0.0f, 0.1f);
}

TEST(RoiNormal, InvalidStatusesNeverInventANormal) {
  RoiNormal roi;
  const Eigen::Isometry3f cam1_T_probe = test::RigFrames().cam1_T_probe;
  std::vector<Eigen::Vector3f> far{{1, 1, 0.2f}, {1.001f, 1, 0.2f}, {1, 1.001f, 0.2f}};
  NormalEstimate e = roi.apply(far, cam1_T_probe);
  EXPECT_EQ(e.status, Status::kEmptyRoi);
  EXPECT_EQ(e.normal_probe, Eigen::Vector3f::Zero());
  std::vector<Eigen::Vector3f> few;
  const Eigen::Vector3f tip = cam1_T_probe.translation();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) few.push_back(tip + Eigen::Vector3f(0.003f * i, 0.003f * j, 0));
  e = roi.apply(few, cam1_T_probe);
  EXPECT_EQ(e.status, Status::kTooFewPoints);  // 100 < 300
  EXPECT_EQ(e.points_in_roi, 100u);
  EXPECT_EQ(e.normal_probe, Eigen::Vector3f::Zero());
  few.push_back({NAN, 0, 0});
  EXPECT_EQ(roi.apply(few, cam1_T_probe).status, Status::kNonFiniteInput);
  EXPECT_EQ(roi.apply({}, cam1_T_probe).status, Status::kEmptyInput);
  RoiSettings empty_roi;
  empty_roi.half_x = 0.0f;
  EXPECT_EQ(roi.apply(far, cam1_T_probe, empty_roi).status, Status::kInvalidArgument);
  Eigen::Isometry3f broken = cam1_T_probe;
  broken.translation().x() = NAN;
  EXPECT_EQ(roi.apply(far, broken).status, Status::kInvalidArgument);
}

TEST(PerceptionPipeline, TheFirstFailingStageNamesTheCause) {
  sim::Scene scene;
  test::add_plane_under_tip(scene, test::tilted_normal_probe(10, {1, 0, 0}));
  OrganizedCloud c1, c2, none;
  test::render_pair(scene, c1, c2, 7, 424, 240);
  PerceptionPipeline<> p;
  ASSERT_EQ(p.process(c1, c2).estimate.status, Status::kOk);
  EXPECT_EQ(p.process(c1, none).estimate.status, Status::kOk) << "a dropped camera is tolerated";
  EXPECT_EQ(p.process(none, none).estimate.status, Status::kEmptyInput);  // fusion: nothing from either
  // A bad setting of an early stage is reported as itself, not as the empty cloud it leaves.
  p.crop.settings.z_min = 1.0f;
  p.crop.settings.z_max = 0.5f;
  EXPECT_EQ(p.process(c1, c2).estimate.status, Status::kInvalidArgument);
  p.crop.settings = PerceptionPipeline<>().crop.settings;
  p.downsample.settings.max_points = 0;
  EXPECT_EQ(p.process(c1, c2).estimate.status, Status::kInvalidArgument);
  p.downsample.settings = PerceptionPipeline<>().downsample.settings;
  p.voxel_grid.settings.leaf = -1.0f;
  EXPECT_EQ(p.process(c1, c2).estimate.status, Status::kInvalidArgument);
  p.voxel_grid.settings = PerceptionPipeline<>().voxel_grid.settings;
  EXPECT_EQ(p.process(c1, c2).estimate.status, Status::kOk);
  EXPECT_EQ(p.process(c1, c2).estimate.normal_probe.allFinite(), true);
}

TEST(OrganizedRoiNormal, ImageSpaceFastPathOnTiltedPlanes) {
  const test::RigFrames rig;
  OrganizedRoiNormal org;
  for (int deg = 0; deg <= 60; deg += 20) {
    sim::Scene scene;
    const Eigen::Vector3d truth = test::tilted_normal_probe(deg, {1, -1, 0});
    test::add_plane_under_tip(scene, truth);
    OrganizedCloud c1, c2;
    test::render_pair(scene, c1, c2, 40 + deg);
    const NormalEstimate est = org.apply(c1, c2, rig.cam1_T_cam2, rig.cam1_T_probe);
    ASSERT_EQ(est.status, Status::kOk) << deg;
    EXPECT_LT(angle_deg(est.normal_probe.cast<double>(), truth), 0.5) << deg;
    // One camera dropped: still valid from the other.
    OrganizedCloud none;
    EXPECT_TRUE(org.apply(c1, none, rig.cam1_T_cam2, rig.cam1_T_probe).valid());
  }
  std::vector<Eigen::Vector3f> flat(10, Eigen::Vector3f(0, 0, 0.1f));
  OrganizedCloud none;
  EXPECT_EQ(org.apply(flat, none, rig.cam1_T_cam2, rig.cam1_T_probe).status, Status::kInvalidArgument);  // not organized
  EXPECT_EQ(org.apply(none, none, rig.cam1_T_cam2, rig.cam1_T_probe).status, Status::kEmptyInput);
}

TEST(TipSurfaceNormal, ForearmOffTheRidgeBeatsThePaperAverage) {
  // The probe stands normal to the table, 0-1.5 cm off the ridge of a 6 cm wide forearm.
  const Eigen::Isometry3d cam1_T_probe = test::RigFrames().cam1_T_probe.cast<double>();
  for (double off_cm : {0.0, 0.5, 1.0, 1.5}) {
    sim::Scene scene;
    const Eigen::Vector3d truth = sim::add_forearm(scene, cam1_T_probe, off_cm * 0.01);
    OrganizedCloud c1, c2;
    test::render_pair(scene, c1, c2, 60 + static_cast<int>(off_cm * 10), 424, 240);
    PerceptionPipeline<> p;
    const NormalEstimate tip = p.process(c1, c2).estimate;
    ASSERT_EQ(tip.status, Status::kOk) << off_cm << " " << to_string(tip.status);
    const double tip_err = angle_deg(tip.normal_probe.cast<double>(), truth);
    EXPECT_LT(tip_err, 3.0) << "offset " << off_cm << " cm";
    RoiNormal paper;
    RoiSettings roi;
    roi.min_points = 1;
    const NormalEstimate avg = paper.apply(p.filtered_cloud(), p.rig().cam1_T_probe, roi);
    ASSERT_TRUE(avg.valid());
    const double paper_err = angle_deg(avg.normal_probe.cast<double>(), truth);
    if (off_cm >= 1.5) {
      EXPECT_GT(paper_err, 10.0);  // the table and the far side bias the average
    }
    EXPECT_LE(tip_err, paper_err + 0.5) << "offset " << off_cm;
  }
}

TEST(TipSurfaceNormal, PlanesAndTorsoAsAccurateAsThePaper) {
  const Eigen::Isometry3d cam1_T_probe = test::RigFrames().cam1_T_probe.cast<double>();
  for (int deg : {0, 20, 40}) {
    sim::Scene scene;
    const Eigen::Vector3d truth = sim::add_tilted_plane(scene, cam1_T_probe, test::tilted_normal_probe(deg, {1, 1, 0}));
    OrganizedCloud c1, c2;
    test::render_pair(scene, c1, c2, 70 + deg, 424, 240);
    PerceptionPipeline<> p;
    const NormalEstimate e = p.process(c1, c2).estimate;
    ASSERT_TRUE(e.valid()) << to_string(e.status);
    EXPECT_LT(angle_deg(e.normal_probe.cast<double>(), truth), 0.5) << deg;
  }
  sim::Scene scene;
  const Eigen::Vector3d truth = sim::add_torso(scene, cam1_T_probe, 0.6, 0.2, 0.15);
  OrganizedCloud c1, c2;
  test::render_pair(scene, c1, c2, 80, 424, 240);
  PerceptionPipeline<> p;
  const NormalEstimate e = p.process(c1, c2).estimate;
  ASSERT_TRUE(e.valid()) << to_string(e.status);
  EXPECT_LT(angle_deg(e.normal_probe.cast<double>(), truth), 2.0);
}

TEST(TipSurfaceNormal, FlatContactAtFullResolutionStillSeeds) {
  // The probe flat on the skin at the D405's 848 x 480: its footprint hides the skin under it
  // and the probe exclusion removes what lies there, so after the downsample (1 in 11 pixels),
  // voxel grid and outlier removal the strip within seed_radius of the axis can be empty. The
  // seed then comes from within seed_fallback_radius; these frames used to give kTooFewPoints.
  for (double deg : {0.0, 2.0, 5.0}) {
    for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0.4, 0), Eigen::Vector3d(0, 1, 0)}) {
      for (std::uint64_t seed = 30; seed < 34; ++seed) {
        sim::Scene scene;
        const Eigen::Vector3d truth = test::tilted_normal_probe(deg, axis);
        test::add_plane_under_tip(scene, truth);
        OrganizedCloud c1, c2;
        test::render_pair(scene, c1, c2, seed, 848, 480);
        PerceptionPipeline<> p;
        const NormalEstimate e = p.process(c1, c2).estimate;
        ASSERT_TRUE(e.valid()) << deg << " deg, seed " << seed << ": " << to_string(e.status);
        EXPECT_LT(angle_deg(e.normal_probe.cast<double>(), truth), 0.5) << deg << " deg, seed " << seed;
        EXPECT_GE(e.points_used, 100u);
      }
    }
  }
}

TEST(TipSurfaceNormal, NoSurfaceNearTheAxisIsAStatus) {
  TipSurfaceNormal tip;
  std::vector<Eigen::Vector3f> ring;  // points in the ROI but none within 3 cm of the axis
  for (int i = 0; i < 400; ++i) {
    const float a = 0.0157f * static_cast<float>(i);
    ring.emplace_back(0.04f * std::cos(a), 0.04f * std::sin(a), 0.01f);
  }
  NormalEstimate e = tip.apply(ring, Eigen::Isometry3f::Identity());
  EXPECT_EQ(e.status, Status::kTooFewPoints);
  EXPECT_EQ(e.normal_probe, Eigen::Vector3f::Zero());
  ring.push_back({NAN, 0, 0});
  EXPECT_EQ(tip.apply(ring, Eigen::Isometry3f::Identity()).status, Status::kNonFiniteInput);
}

// The voxel grid's per-voxel cameras, counted by hand: counts per camera and the gap between
// the two cameras' means; a voxel seen by one camera has no gap, and a cloud without camera
// tags gives none.
TEST(VoxelGridCameras, CountsEachCameraAndTheGapBetweenTheirMeans) {
  VoxelGrid vg;
  vg.settings.leaf = 0.01f;
  FusedCloud c;
  auto add = [&c](float x, float y, float z, std::uint8_t cam) {
    c.points.emplace_back(x, y, z);
    c.camera.push_back(cam);
  };
  add(0.001f, 0.002f, 0.003f, 1);  // voxel (0, 0, 0): two of camera 1, one of camera 2
  add(0.003f, 0.002f, 0.005f, 1);
  add(0.006f, 0.004f, 0.008f, 2);
  add(0.012f, 0.002f, 0.003f, 1);  // voxel (1, 0, 0): camera 1 only
  std::vector<Eigen::Vector3f> out;
  ASSERT_EQ(vg.apply(c, out).status, Status::kOk);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(vg.cameras().size(), 2u);
  const VoxelCameras& a = vg.cameras()[0];
  EXPECT_EQ(a.n1, 2u);
  EXPECT_EQ(a.n2, 1u);
  // camera 2's mean (6, 4, 8) mm minus camera 1's (2, 2, 4) mm; float sums of a few points
  EXPECT_LT((a.gap_cam1 - Eigen::Vector3f(0.004f, 0.002f, 0.004f)).norm(), 1e-7f);
  EXPECT_FLOAT_EQ(a.camera2_share(), 1.0f / 3.0f);
  const VoxelCameras& b = vg.cameras()[1];
  EXPECT_EQ(b.n1, 1u);
  EXPECT_EQ(b.n2, 0u);
  EXPECT_EQ(b.gap_cam1, Eigen::Vector3f::Zero());
  ASSERT_EQ(vg.apply(c.points, out).status, Status::kOk);  // no tags: no cameras
  EXPECT_TRUE(vg.cameras().empty());
}

// Camera 2's copy of a tilted plane displaced by 1 mm (a cam1_T_cam2 error), each camera seeing
// its own side best with a shared band under the tip: without the cameras the step between the
// two copies tilts the fit; with them the measured displacement is taken out. Noise-free and a
// pure translation, so what is left is float rounding and the voxels' sampling (< 0.05 deg).
TEST(TipSurfaceNormal, TakesOutCameraTwosDisplacement) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.15, -0.25, 1.0).normalized();
  // Camera 2's points against camera 1's [m], nearer the probe: the envelope would take them for the surface.
  const Eigen::Vector3d D(0.0003, -0.0002, -0.001);
  FusedCloud c;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.0003);  // a D405's depth RMS at 18 cm [m]
  for (double x = -0.05; x <= 0.05; x += 0.0011) {
    for (double y = -0.05; y <= 0.05; y += 0.0011) {
      const double z = 0.01 - (n.x() * x + n.y() * y) / n.z() + noise(rng);  // the plane through (0, 0, 0.01)
      const bool one = y < 0.01, two = y > -0.01;                // each camera's side, a 2 cm shared band
      if (one) {
        c.points.emplace_back(Eigen::Vector3d(x, y, z).cast<float>());
        c.camera.push_back(1);
      }
      if (two) {
        c.points.emplace_back(Eigen::Vector3d(x + 0.0004, y + 0.0004, z).cast<float>() + D.cast<float>());
        c.camera.push_back(2);
      }
    }
  }
  VoxelGrid vg;
  std::vector<Eigen::Vector3f> voxels;
  ASSERT_EQ(vg.apply(c, voxels).status, Status::kOk);
  TipSurfaceNormal tip;
  const NormalEstimate plain = tip.apply(voxels, Eigen::Isometry3f::Identity());
  const NormalEstimate taken = tip.apply(voxels, Eigen::Isometry3f::Identity(), RoiSettings{}, &vg.cameras());
  ASSERT_TRUE(plain.valid());
  ASSERT_TRUE(taken.valid());
  const double before = angle_deg(plain.normal_probe.cast<double>(), n);
  const double after = angle_deg(taken.normal_probe.cast<double>(), n);
  std::printf("camera 2's offset: %.3f deg off without taking it out, %.3f deg with\n", before, after);
  EXPECT_GT(before, 0.5) << "the step should tilt the plain fit";
  // With the noise the offset is measured, not known: a tenth of the tilt it made is left at most.
  EXPECT_LT(after, 0.1 * before) << "before " << before;
  tip.settings.min_shared_voxels = 0;  // off: the plain fit
  EXPECT_EQ(tip.apply(voxels, Eigen::Isometry3f::Identity(), RoiSettings{}, &vg.cameras()).normal_probe,
            plain.normal_probe);
  const std::vector<VoxelCameras> short_list(3);
  EXPECT_EQ(tip.apply(voxels, Eigen::Isometry3f::Identity(), RoiSettings{}, &short_list).status,
            Status::kInvalidArgument);
}

// The implicit quadric's matrices read off the moments (QuadricMoments) against Taubin's fit
// written out point by point: M = sum w (phi - mu)(phi - mu)^T, N = sum w J^T J. On a noisy
// ellipsoid patch the generalized eigenvectors agree to rounding, and so do sums of sectors.
TEST(SurfaceFits, QuadricFromMomentsIsTaubinsFitPointByPoint) {
  using V9 = Eigen::Matrix<double, 9, 1>;
  using M9 = Eigen::Matrix<double, 9, 9>;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-0.05, 0.05), w(0.1, 1.0);
  surface_fit::WeightedPoints pts;
  for (int i = 0; i < 600; ++i) {  // an ellipsoid (0.17, 0.13, 0.11 m) near its pole, 0.3 mm noise
    const double x = u(rng), y = u(rng);
    const double z = 0.11 * (1.0 - std::sqrt(std::max(0.0, 1.0 - x * x / 0.0289 - y * y / 0.0169))) + 3e-4 * g(rng);
    pts.push_back(Eigen::Vector4d(x, y, z, w(rng)));
  }
  const double L = 0.065;
  auto phi = [](const Eigen::Vector3d& p) {
    V9 f;
    f << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), p.x() * p.y(), p.x() * p.z(), p.y() * p.z(), p.x(), p.y(), p.z();
    return f;
  };
  V9 mu = V9::Zero();
  double W = 0.0;
  for (const Eigen::Vector4d& f : pts) {
    mu += f.w() * phi(f.head<3>() / L);
    W += f.w();
  }
  mu /= W;
  M9 M = M9::Zero(), N = M9::Zero();
  for (const Eigen::Vector4d& f : pts) {
    const Eigen::Vector3d p = f.head<3>() / L;
    const V9 d = phi(p) - mu;
    M += f.w() * d * d.transpose();
    Eigen::Matrix<double, 3, 9> J;
    J << 2 * p.x(), 0, 0, p.y(), p.z(), 0, 1, 0, 0, 0, 2 * p.y(), 0, p.x(), 0, p.z(), 0, 1, 0, 0, 0, 2 * p.z(), 0,
        p.x(), p.y(), 0, 0, 1;
    N += f.w() * J.transpose() * J;
  }
  N.diagonal().array() += 1e-9 * N.trace();
  Eigen::GeneralizedSelfAdjointEigenSolver<M9> ges(M, N);
  const V9 want = ges.eigenvectors().col(0).normalized();
  surface_fit::ImplicitQuadric q;
  ASSERT_TRUE(surface_fit::fit_implicit_quadric(pts, L * L, q));
  const V9 got = q.a.normalized();
  EXPECT_LT(std::min((got - want).norm(), (got + want).norm()), 1e-9);
  EXPECT_LT((q.mu - mu).norm(), 1e-12);
  // Two halves' moments add up to the whole's.
  surface_fit::QuadricMoments a(L), b(L), all(L);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    (i % 2 ? a : b).add(pts[i].head<3>(), pts[i].w());
    all.add(pts[i].head<3>(), pts[i].w());
  }
  a += b;
  for (int k = 0; k <= 4; ++k) EXPECT_NEAR(a(k, 0, 4 - k), all(k, 0, 4 - k), 1e-12 * std::fabs(all(k, 0, 4 - k)) + 1e-15);
}
