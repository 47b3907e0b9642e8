// SPDX-License-Identifier: MIT
// The D405-faithful simulated rig (examples/sim): Intel's stereo depth RMS and its correlation
// measured on rendered walls, the 7 cm near limit, the skin's dimple as the cameras and the force
// model see it, and the calibration error's size. Tolerances are stated where they are set.
#include <gtest/gtest.h>

#include "sim/calibration_error.hpp"
#include "sim/depth_camera.hpp"
#include "sim/rig.hpp"
#include "support/counting_new.hpp"

#include <chrono>
#include <cstdio>

// The render's steady state allocates nothing: counted by support/counting_new.hpp.

using namespace asee;

namespace {

// Intel's formula with the guide's and data sheet's numbers, written out (not read from the code).
double intel_sigma(double z, double fx) { return z * z * 0.08 / (fx * 0.018); }

struct WallStats {
  double sigma = 0.0;         ///< residual std, quantization removed [m]
  double rho_x = 0.0, rho_y = 0.0;  ///< neighbour correlation along rows, columns [1]
  std::size_t n = 0;          ///< pixels used
};

// A fronto-parallel wall at z0 rendered `frames` times at 848x480; over a central 256 x 256 window,
// the residual of a least-squares plane in (u, v) (the wall is flat: the plane removes its
// depth and nothing of the noise but 3 degrees of freedom). Depth quantization (0.1 mm counts)
// adds q^2/12 of white variance (Sheppard), removed from the variance and left out of the lag-1
// covariance it does not touch.
WallStats wall_stats(sim::DepthCamera& cam, double z0, std::uint64_t seed, int frames) {
  sim::Scene scene;
  scene.add<sim::Plane>(Eigen::Vector3d(0, 0, z0), Eigen::Vector3d(0, 0, -1));
  const int w = cam.intrinsics.width, h = cam.intrinsics.height, half = 128;
  const double q = cam.intrinsics.depth_unit;
  std::mt19937_64 rng(seed);
  std::vector<std::uint16_t> depth;
  double var_sum = 0.0, cx = 0.0, cy = 0.0;
  std::size_t n_sum = 0;
  for (int f = 0; f < frames; ++f) {
    cam.render(scene, Eigen::Isometry3d::Identity(), depth, rng);
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    const int u0 = w / 2 - half, v0 = h / 2 - half;
    for (int v = v0; v < v0 + 2 * half; ++v)
      for (int u = u0; u < u0 + 2 * half; ++u) {
        const std::uint16_t d = depth[static_cast<std::size_t>(v) * w + u];
        if (!d) continue;
        const Eigen::Vector3d phi(1.0, u - w / 2, v - h / 2);
        A += phi * phi.transpose();
        b += phi * (d * q);
      }
    const Eigen::Vector3d c = A.ldlt().solve(b);
    std::vector<double> r(static_cast<std::size_t>(4 * half * half), 0.0);
    std::vector<char> ok(r.size(), 0);
    double ss = 0.0;
    std::size_t n = 0;
    for (int v = 0; v < 2 * half; ++v)
      for (int u = 0; u < 2 * half; ++u) {
        const std::uint16_t d = depth[static_cast<std::size_t>(v + v0) * w + u + u0];
        if (!d) continue;
        const std::size_t i = static_cast<std::size_t>(v) * 2 * half + u;
        r[i] = d * q - c.dot(Eigen::Vector3d(1.0, u + u0 - w / 2, v + v0 - h / 2));
        ok[i] = 1;
        ss += r[i] * r[i];
        ++n;
      }
    var_sum += ss / static_cast<double>(n - 3) - q * q / 12.0;
    double sx = 0.0, sy = 0.0;
    std::size_t nx = 0, ny = 0;
    for (int v = 0; v + 1 < 2 * half; ++v)
      for (int u = 0; u + 1 < 2 * half; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * 2 * half + u;
        if (ok[i] && ok[i + 1]) sx += r[i] * r[i + 1], ++nx;
        if (ok[i] && ok[i + 2 * half]) sy += r[i] * r[i + 2 * half], ++ny;
      }
    cx += sx / static_cast<double>(nx);
    cy += sy / static_cast<double>(ny);
    n_sum += n;
  }
  WallStats s;
  const double var = var_sum / frames;
  s.sigma = std::sqrt(std::max(var, 0.0));
  s.rho_x = cx / frames / var;
  s.rho_y = cy / frames / var;
  s.n = n_sum;
  return s;
}

double angle_deg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 57.29577951308232; }

Eigen::Matrix<double, 7, 1> q_ready() {  // Franka's "ready" pose [rad] (the pipeline's q_home)
  return (Eigen::Matrix<double, 7, 1>() << 0.0, -0.785398163, 0.0, -2.35619449, 0.0, 1.57079633, 0.785398163).finished();
}

}  // namespace

TEST(D405Noise, WallSigmaIsIntelsStereoRms) {
  // 2 frames x ~65k pixels; with correlation the std's sampling error is that of N / (2 pi s^2)
  // = N / 14 independent pixels: 1 / sqrt(2 * 9300) = 0.7 %. 10 % is the brief's bound, far
  // outside that, and far inside the factor 5 between this model and the old one.
  sim::DepthCamera cam;
  ASSERT_DOUBLE_EQ(cam.intrinsics.fx, 426.0);
  int k = 0;
  for (double z : {0.10, 0.18, 0.25}) {
    const WallStats s = wall_stats(cam, z, 100 + k++, 2);
    const double want = intel_sigma(z, 426.0);
    EXPECT_NEAR(s.sigma / want, 1.0, 0.10) << "z " << z << ": " << s.sigma * 1e3 << " mm vs " << want * 1e3 << " mm";
    EXPECT_GT(s.n, 120000u);
    std::printf("[ sigma_z ] z = %.2f m: measured %.4f mm, Intel %.4f mm (ratio %.3f, %zu px)\n", z, s.sigma * 1e3,
                want * 1e3, s.sigma / want, s.n);
  }
  EXPECT_NEAR(cam.depth_noise_k(), 0.08 / (426.0 * 0.018), 1e-12);
  EXPECT_NEAR(intel_sigma(0.18, 426.0), 0.34e-3, 0.005e-3);  // the brief's 0.34 mm at 18 cm
  // The stream's own f_x: a 424x240 stream has twice the error.
  cam.intrinsics = sim::d405_intrinsics(424, 240);
  EXPECT_NEAR(cam.depth_noise_k(), 2.0 * 0.08 / (426.0 * 0.018), 1e-12);
}

TEST(D405Noise, NoiseIsCorrelatedAsTheFilterImplies) {
  // Field of a Gaussian of s = 1.5 px: lag-1 correlation exp(-1/(4 s^2)) = 0.895 (the discrete
  // kernel's value is the reference). Sampling error of rho: (1 - rho^2) / sqrt(N_eff) < 0.005;
  // 0.03 allows for the flying/dropout gaps and the residual quantization.
  sim::DepthCamera cam;
  std::mt19937_64 rng(1);
  std::vector<std::uint16_t> depth;
  sim::Scene scene;
  scene.add<sim::Plane>(Eigen::Vector3d(0, 0, 0.25), Eigen::Vector3d(0, 0, -1));
  cam.render(scene, Eigen::Isometry3d::Identity(), depth, rng);  // builds the kernel
  const double implied = cam.noise_field().correlation(1);
  EXPECT_NEAR(implied, std::exp(-1.0 / 9.0), 0.01);
  const WallStats s = wall_stats(cam, 0.25, 7, 2);
  EXPECT_NEAR(s.rho_x, implied, 0.03);
  EXPECT_NEAR(s.rho_y, implied, 0.03);
  std::printf("[ rho(1) ] measured %.3f (rows) %.3f (columns), implied %.3f\n", s.rho_x, s.rho_y, implied);
  // White noise (correlation_px = 0) has none: the measurement can tell.
  cam.noise.correlation_px = 0.0;
  const WallStats white = wall_stats(cam, 0.25, 8, 1);
  EXPECT_LT(std::fabs(white.rho_x), 0.03);
  EXPECT_NEAR(white.sigma / intel_sigma(0.25, 426.0), 1.0, 0.10);
}

TEST(D405Noise, NothingBelowSevenCentimetres) {
  // A plane tilted 50 deg through z = 9 cm spans 5-20 cm across the image.
  sim::Scene scene;
  const Eigen::Vector3d n = Eigen::AngleAxisd(50.0 * 0.017453292519943295, Eigen::Vector3d::UnitX()) * Eigen::Vector3d(0, 0, -1);
  scene.add<sim::Plane>(Eigen::Vector3d(0, 0, 0.09), n);
  sim::DepthCamera cam, exact;
  exact.noise.enabled = false;
  std::mt19937_64 rng(3);
  std::vector<std::uint16_t> depth, truth;
  cam.render(scene, Eigen::Isometry3d::Identity(), depth, rng);
  exact.render(scene, Eigen::Isometry3d::Identity(), truth, rng);
  std::size_t near = 0, valid = 0;
  const double unit = cam.intrinsics.depth_unit;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (truth[i] && truth[i] * unit < 0.07) {
      ++near;
      EXPECT_EQ(depth[i], 0) << "pixel " << i << " true z " << truth[i] * unit;
    }
    if (depth[i]) {
      ++valid;
      EXPECT_GE(depth[i], 700) << "pixel " << i;  // 700 counts of 0.1 mm = 7 cm
    }
  }
  EXPECT_GT(near, 10000u);   // the scene does reach inside 7 cm
  EXPECT_GT(valid, 100000u);
}

TEST(D405Noise, SteadyStateAllocatesNothingAndRenderTime) {
  sim::Scene scene;
  scene.add<sim::Plane>(Eigen::Vector3d(0, 0, 0.18), Eigen::Vector3d(0.1, 0.2, -1));
  auto time_ms = [&](sim::DepthCamera& cam, int frames) {
    std::mt19937_64 rng(5);
    std::vector<std::uint16_t> depth;
    cam.render(scene, Eigen::Isometry3d::Identity(), depth, rng);  // warm-up: buffers sized
    long allocations = 0;
    std::chrono::steady_clock::time_point t0, t1;
    {
      asee_test::CountingAllocations counting;
      t0 = std::chrono::steady_clock::now();
      for (int f = 0; f < frames; ++f) cam.render(scene, Eigen::Isometry3d::Identity(), depth, rng);
      t1 = std::chrono::steady_clock::now();
      allocations = counting.count();
    }
    EXPECT_EQ(allocations, 0) << "allocations in steady state";
    return std::chrono::duration<double, std::milli>(t1 - t0).count() / frames;
  };
  sim::DepthCamera stereo, legacy;
  legacy.noise = sim::D405Noise::legacy();
  const double ms_legacy = time_ms(legacy, 10), ms_stereo = time_ms(stereo, 10);
  // A 4 mm dimple in view (probe axis along the optical axis): ~3800 rays bisect the skin.
  scene.dimple.world_T_probe = Eigen::Translation3d(0.0, 0.0, 0.18) * Eigen::Isometry3d::Identity();
  scene.dimple.depth = 0.004;
  const double ms_dimple = time_ms(stereo, 10);
  std::printf("[ render ] 848x480, one camera: old k_z model %.2f ms/frame, D405 stereo model %.2f ms/frame, "
              "with a dimple in view %.2f ms/frame\n", ms_legacy, ms_stereo, ms_dimple);
}

namespace {
// A rig at the ready pose over a skin plane `p` [m] above the tip (along the probe axis).
struct SkinRig {
  sim::SimRig rig;
  Eigen::Isometry3d base_T_probe;
  explicit SkinRig(double p, bool probe_body = false) : rig(settings()) {
    rig.reset(q_ready());
    base_T_probe = rig.base_T_probe();
    const Eigen::Vector3d z = base_T_probe.linear().col(2);
    rig.scene.add<sim::Plane>(base_T_probe * Eigen::Vector3d(0, 0, -p), -z);
    if (probe_body) rig.finish_scene();
    rig.reset(q_ready());  // contact with the skin now there
  }
  static sim::RigSettings settings() {
    sim::RigSettings s;
    s.width = 424;
    s.height = 240;
    s.noise.enabled = false;
    return s;
  }
};
}  // namespace

TEST(Skin, DimpleIsForceOverStiffnessForCamerasAndForceModel) {
  const double p = 0.003, k = SkinRig::settings().tissue_stiffness, R = SkinRig::settings().indentation_radius;
  SkinRig s(p);
  sim::SimRig& rig = s.rig;
  const Eigen::Isometry3d& T = s.base_T_probe;
  // The force model: F = k p at rest, the dimple F / k deep (1e-12: the plane cast's rounding).
  EXPECT_NEAR(rig.true_force(), k * p, 1e-9);
  EXPECT_NEAR(rig.indentation_depth(), rig.true_force() / k, 1e-12);
  EXPECT_NEAR(rig.scene.dimple.depth, rig.true_force() / k, 1e-12);
  // Ray casts from cam1 to skin points at distance r from the axis (probe frame). The indented
  // skin lies at z = -p + (F / k) profile(r); bisection stops at 1e-8 m along the ray.
  const Eigen::Isometry3d base_T_cam1 = T * rig.settings().cam1_T_probe.inverse();
  const Eigen::Vector3d o = base_T_cam1.translation();
  for (double r : {0.0, 0.004, 0.0075, 0.012, 0.0149, 0.0151, 0.02}) {
    for (double phi : {0.3, 2.0, 4.0}) {
      const double zs = -p + (rig.true_force() / k) * sim::dimple_profile(r, R);
      const Eigen::Vector3d target = T * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), zs);
      sim::Hit hit;
      ASSERT_TRUE(rig.scene.intersect(o, (target - o).normalized(), hit));
      const Eigen::Vector3d got = T.inverse() * (o + hit.t * (target - o).normalized());
      EXPECT_NEAR(got.z(), zs, 1e-6) << "r " << r << " phi " << phi;
      if (r == 0.0) {
        EXPECT_NEAR(got.norm(), 0.0, 1e-6);  // the skin meets the tip: F / k deep
      }
      if (r > R) {
        EXPECT_NEAR(got.z(), -p, 1e-9);  // beyond the radius: undeformed
      }
    }
  }
  // The rendered depth image sees it: cam1's noise-free cloud in the probe frame.
  OrganizedCloud c1, c2;
  rig.render_at(T, c1, c2);
  const Eigen::Isometry3d probe_T_cam1 = rig.settings().cam1_T_probe.inverse();
  int centre = 0, outside = 0;
  for (const Eigen::Vector3f& pc : c1.points) {
    if (!pc.allFinite()) continue;
    const Eigen::Vector3d q = probe_T_cam1 * pc.cast<double>();
    const double r = q.head<2>().norm();
    // Depth counts of 0.1 mm along the optical axis: <= 0.05 mm / cos(view) off in z; 0.1 mm.
    if (r < 0.001) {
      EXPECT_NEAR(q.z(), -p + p * sim::dimple_profile(r, R), 1e-4) << "r " << r;
      ++centre;
    } else if (r > R + 0.001 && r < R + 0.01) {
      EXPECT_NEAR(q.z(), -p, 1e-4) << "r " << r;
      ++outside;
    }
  }
  EXPECT_GT(centre, 3);
  EXPECT_GT(outside, 100);
}

TEST(Skin, RigidWhenDisabledAndTheProbeBodyStillOccludes) {
  sim::RigSettings st = SkinRig::settings();
  st.skin_deforms = false;
  sim::SimRig rig(st);
  rig.reset(q_ready());
  const Eigen::Isometry3d T = rig.base_T_probe();
  rig.scene.add<sim::Plane>(T * Eigen::Vector3d(0, 0, -0.003), -T.linear().col(2));
  rig.reset(q_ready());
  EXPECT_NEAR(rig.true_force(), 3.0, 1e-9);  // the force is there, the dimple is not
  EXPECT_EQ(rig.indentation_depth(), 0.0);
  OrganizedCloud c1, c2;
  rig.render_at(T, c1, c2);
  const Eigen::Isometry3d probe_T_cam1 = rig.settings().cam1_T_probe.inverse();
  for (const Eigen::Vector3f& pc : c1.points) {
    if (pc.allFinite()) {
      EXPECT_NEAR((probe_T_cam1 * pc.cast<double>()).z(), -0.003, 1e-4);
    }
  }
  // With the probe body, no ray sees skin through it: every skin point is outside its footprint.
  SkinRig b(0.003, true);
  b.rig.render_at(b.base_T_probe, c1, c2);
  const sim::ProbeBody body;
  for (const Eigen::Vector3f& pc : c1.points) {
    if (!pc.allFinite()) continue;
    const Eigen::Vector3d q = probe_T_cam1 * pc.cast<double>();
    if (q.z() < -0.0035) continue;  // the body itself
    EXPECT_FALSE(std::fabs(q.x()) < body.half_extents.x() - 1e-3 && std::fabs(q.y()) < body.half_extents.y() - 1e-3)
        << q.transpose();
  }
}

TEST(CalibrationError, ExactSizeSeededAndZeroWhenDisabled) {
  const sim::RigSettings truth;
  sim::CalibrationErrorSettings e;
  for (std::uint64_t seed : {1u, 2u, 3u, 99u}) {
    e.seed = seed;
    const sim::CalibratedRig c = sim::calibrated_rig(truth.cam1_T_cam2, truth.cam1_T_probe, truth.flange_T_probe, e);
    for (const auto& pair : {std::make_pair(truth.cam1_T_cam2, c.cam1_T_cam2), std::make_pair(truth.cam1_T_probe, c.cam1_T_probe)}) {
      const Eigen::Isometry3d E = pair.first.inverse() * pair.second;
      // Exact sizes, to the rounding of composing two transforms (1e-12 m, 1e-6 deg: acos near 0).
      EXPECT_NEAR(E.translation().norm(), 0.0005, 1e-12) << seed;
      EXPECT_NEAR(angle_deg(E.linear()), 0.3, 1e-6) << seed;
    }
    const Eigen::Isometry3d L = truth.flange_T_probe.inverse() * c.flange_T_probe;
    EXPECT_NEAR(std::fabs(L.translation().z()), 0.0005, 1e-12);
    EXPECT_NEAR(L.translation().head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(angle_deg(L.linear()), 0.0, 1e-6);
    EXPECT_NEAR(std::fabs(c.force_zero_offset), 0.1, 1e-15);
    // Seeded: the same seed gives the same error, another seed another.
    const sim::CalibratedRig again = sim::calibrated_rig(truth.cam1_T_cam2, truth.cam1_T_probe, truth.flange_T_probe, e);
    EXPECT_TRUE(again.cam1_T_cam2.isApprox(c.cam1_T_cam2, 0.0));
    EXPECT_TRUE(again.cam1_T_probe.isApprox(c.cam1_T_probe, 0.0));
    e.seed = seed + 1000;
    const sim::CalibratedRig other = sim::calibrated_rig(truth.cam1_T_cam2, truth.cam1_T_probe, truth.flange_T_probe, e);
    EXPECT_GT((other.cam1_T_cam2.translation() - c.cam1_T_cam2.translation()).norm(), 1e-5);
  }
  // Other sizes are honoured too.
  e.translation = 0.002;
  e.rotation_deg = 1.0;
  sim::CalibratedRig c = sim::calibrated_rig(truth.cam1_T_cam2, truth.cam1_T_probe, truth.flange_T_probe, e);
  EXPECT_NEAR((truth.cam1_T_probe.inverse() * c.cam1_T_probe).translation().norm(), 0.002, 1e-12);
  EXPECT_NEAR(angle_deg((truth.cam1_T_probe.inverse() * c.cam1_T_probe).linear()), 1.0, 1e-6);
  // Disabled: the truth itself.
  e.enabled = false;
  c = sim::calibrated_rig(truth.cam1_T_cam2, truth.cam1_T_probe, truth.flange_T_probe, e);
  EXPECT_TRUE(c.cam1_T_cam2.isApprox(truth.cam1_T_cam2, 0.0));
  EXPECT_TRUE(c.cam1_T_probe.isApprox(truth.cam1_T_probe, 0.0));
  EXPECT_TRUE(c.flange_T_probe.isApprox(truth.flange_T_probe, 0.0));
  EXPECT_EQ(c.force_zero_offset, 0.0);
  // The rig hands the pipeline its calibrated rig, and the force sensor carries the offset.
  sim::RigSettings ideal = sim::RigSettings::ideal();
  sim::SimRig r(ideal);
  EXPECT_TRUE(r.calibrated().cam1_T_probe.isApprox(ideal.cam1_T_probe, 0.0));
  EXPECT_EQ(r.calibrated().force_zero_offset, 0.0);
}
