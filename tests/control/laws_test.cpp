// SPDX-License-Identifier: MIT
// Laws of the moving average, the PD orientation law (eq. (2)) and the force law (eqs. (3)-(4)).
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "asee/control/force_law.hpp"
#include "asee/control/moving_average.hpp"
#include "asee/control/orientation_law.hpp"
#include "asee/core/constants.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;
using asee_test::rng_for;
using asee_test::seed_count;

// Hand-computed values: |actual - expected| <= 1e-12 |expected|, the rounding of a few double
// operations and nothing looser.
void expect_rel(double actual, double expected, const std::string& what) {
  EXPECT_NEAR(actual, expected, 1e-12 * std::abs(expected)) << what;
}

// ---- moving average ---------------------------------------------------------------------

template <class S>
class MovingAverageTest : public ::testing::Test {};
TYPED_TEST_SUITE(MovingAverageTest, asee_test::Scalars);

TYPED_TEST(MovingAverageTest, AverageOfConstantIsThatConstant) {
  using S = TypeParam;
  using V3 = Eigen::Matrix<S, 3, 1>;
  const int n = seed_count(50);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(1, i);
    std::normal_distribution<double> g(0, 1);
    const V3 c = V3(S(g(rng)), S(g(rng)), S(g(rng))).normalized();
    asee::NormalMovingAverage<S> f;
    V3 out = V3::Zero();
    for (int k = 0; k < 20; ++k) {
      ASSERT_EQ(f.push(c, out), Status::kOk);
      EXPECT_LT((out - c).norm(), asee_test::tight_tol<S>() * 10) << "case " << i << " c=" << c.transpose();
    }
  }
}

TYPED_TEST(MovingAverageTest, StartUpAveragesTheSamplesHeld) {
  using S = TypeParam;
  using V3 = Eigen::Matrix<S, 3, 1>;
  auto rng = rng_for(2, 0);
  std::normal_distribution<double> g(0, 0.2);
  asee::NormalMovingAverage<S> f;  // W = 7
  V3 sum = V3::Zero();
  V3 out = V3::Zero();
  EXPECT_EQ(f.value(out), Status::kNotInitialized);
  for (int k = 1; k <= 7; ++k) {
    const V3 n = V3(S(g(rng)), S(g(rng)), S(1)).normalized();
    sum += n;
    ASSERT_EQ(f.push(n, out), Status::kOk);
    EXPECT_EQ(f.size(), k);
    EXPECT_LT((out - sum.normalized()).norm(), asee_test::tight_tol<S>() * 10) << "k=" << k;
  }
  // The 8th sample drops the first one: only the last W count.
  V3 last[7];
  for (int k = 0; k < 7; ++k) {
    last[k] = V3(S(g(rng)), S(g(rng)), S(1)).normalized();
    f.push(last[k], out);
  }
  V3 s2 = V3::Zero();
  for (const auto& v : last) s2 += v;
  EXPECT_EQ(f.size(), 7);
  EXPECT_LT((out - s2.normalized()).norm(), asee_test::tight_tol<S>() * 10);
}

TYPED_TEST(MovingAverageTest, ResetAndInvalidSamples) {
  using S = TypeParam;
  using V3 = Eigen::Matrix<S, 3, 1>;
  asee::NormalMovingAverage<S> f;
  V3 out = V3::Zero();
  f.push(V3(1, 0, 1), out);
  f.push(V3(0, 1, 1), out);
  f.reset();
  EXPECT_EQ(f.size(), 0);
  EXPECT_EQ(f.value(out), Status::kNotInitialized);
  ASSERT_EQ(f.push(V3(0, 0, 2), out), Status::kOk);  // first sample after reset, normalized
  EXPECT_LT((out - V3(0, 0, 1)).norm(), asee_test::tight_tol<S>());
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(f.push(V3(nan, 0, 1), out), Status::kNonFiniteInput);
  EXPECT_EQ(f.push(V3(0, 0, 0), out), Status::kDegenerate);
  EXPECT_EQ(f.size(), 1);
  EXPECT_EQ(f.configure({0}), Status::kInvalidArgument);
  EXPECT_EQ(f.configure({3}), Status::kOk);
  EXPECT_EQ(f.settings().window, 3);
}

// ---- orientation law, eq. (2) -----------------------------------------------------------

template <class S>
class OrientationLawTest : public ::testing::Test {};
TYPED_TEST_SUITE(OrientationLawTest, asee_test::Scalars);

TYPED_TEST(OrientationLawTest, ZeroAtTheGoal) {
  using S = TypeParam;
  asee::OrientationLaw<S> law;
  Eigen::Matrix<S, 2, 1> w;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(law.update(Eigen::Matrix<S, 3, 1>(0, 0, 1), S(1) / 30, w), Status::kOk);
    EXPECT_EQ(w.norm(), S(0));
  }
}

// Kinematic closed loop at 30 Hz: the true normal is fixed in the base frame; each step the
// probe frame turns by exp(omega dt) (omega in the probe frame). From any tilt up to 60 deg
// about any axis the error must fall below 0.1 deg.
TYPED_TEST(OrientationLawTest, ClosedLoopAt30HzConverges) {
  using S = TypeParam;
  using V3 = Eigen::Matrix<S, 3, 1>;
  const S dt = S(1) / S(30);
  const int n = seed_count(200);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(3, i);
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> ang(0.0, 60.0);
    V3 axis = V3(S(g(rng)), S(g(rng)), S(g(rng))).normalized();
    S tilt = S(ang(rng)) * asee::kRadPerDeg<S>;
    if (i < 3) {  // the worst cases: a full 60 deg tilt about x, y and the diagonal
      axis = i == 0 ? V3::UnitX() : i == 1 ? V3::UnitY() : V3(1, 1, 0).normalized();
      tilt = S(60) * asee::kRadPerDeg<S>;
    }
    Eigen::Matrix<S, 3, 3> R = Eigen::AngleAxis<S>(tilt, axis).toRotationMatrix();  // base_R_probe
    const V3 n_base(0, 0, 1);
    asee::OrientationLaw<S> law;
    Eigen::Matrix<S, 2, 1> w;
    S err_deg = 0;
    for (int k = 0; k < 20 * 30; ++k) {
      const V3 n_probe = R.transpose() * n_base;
      ASSERT_EQ(law.update(n_probe, dt, w), Status::kOk) << "case " << i;
      const V3 omega(w(0), w(1), 0);
      if (omega.norm() > 0) R = R * Eigen::AngleAxis<S>(omega.norm() * dt, omega.normalized()).toRotationMatrix();
      err_deg = std::acos(std::min(S(1), R.col(2).dot(n_base))) * asee::kDegPerRad<S>;
    }
    EXPECT_LT(err_deg, S(0.1)) << "case " << i << " axis=" << axis.transpose() << " tilt_deg="
                               << tilt * asee::kDegPerRad<S>;
  }
}

TYPED_TEST(OrientationLawTest, SignsTurnProbeZTowardTheNormal) {
  using S = TypeParam;
  asee::OrientationLaw<S> law;
  Eigen::Matrix<S, 2, 1> w;
  // Normal toward +x: rotate about +y (turns z toward +x).
  law.update(Eigen::Matrix<S, 3, 1>(S(0.2), 0, 1), S(0.033), w);
  EXPECT_GT(w(1), S(0));
  EXPECT_EQ(w(0), S(0));
  law.reset();
  // Normal toward +y: rotate about -x (turns z toward +y).
  law.update(Eigen::Matrix<S, 3, 1>(0, S(0.2), 1), S(0.033), w);
  EXPECT_LT(w(0), S(0));
  EXPECT_EQ(w(1), S(0));
}

TYPED_TEST(OrientationLawTest, BadDtGivesNoDerivativeKick) {
  using S = TypeParam;
  using V3 = Eigen::Matrix<S, 3, 1>;
  asee::OrientationLawSettings s;
  s.kd = 0.5;
  s.max_rate = 100;
  const V3 n0(S(0.05), S(-0.02), 1), n1(S(0.3), S(0.2), 1);
  for (S bad : {S(0), S(-0.01), std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity()}) {
    asee::OrientationLaw<S> law(s);
    Eigen::Matrix<S, 2, 1> w, w_ref;
    ASSERT_EQ(law.update(n0, S(0.033), w), Status::kOk);
    EXPECT_EQ(law.update(n1, bad, w), Status::kInvalidArgument) << "dt=" << bad;
    EXPECT_EQ(w.norm(), S(0)) << "dt=" << bad;
    // The next valid call: proportional term only (same as a law with no history).
    ASSERT_EQ(law.update(n1, S(0.033), w), Status::kOk);
    asee::OrientationLaw<S> fresh(s);
    fresh.update(n1, S(0.033), w_ref);
    EXPECT_LT((w - w_ref).norm(), asee_test::tight_tol<S>()) << "dt=" << bad;
  }
}

TYPED_TEST(OrientationLawTest, DerivativeOverDt) {
  using S = TypeParam;
  asee::OrientationLawSettings s;
  s.kp = 0;
  s.kd = 1;
  s.max_rate = 100;
  asee::OrientationLaw<S> law(s);
  Eigen::Matrix<S, 2, 1> w;
  const S a0 = S(0.1), a1 = S(0.15), dt = S(0.02);
  law.update(Eigen::Matrix<S, 3, 1>(std::sin(a0), 0, std::cos(a0)), dt, w);
  EXPECT_EQ(w.norm(), S(0));  // first call: no derivative
  law.update(Eigen::Matrix<S, 3, 1>(std::sin(a1), 0, std::cos(a1)), dt, w);
  EXPECT_NEAR(w(1), (a1 - a0) / dt, S(1e-3));
}

// Eq. (2) by hand at the default settings (K_p = 4 1/s, K_d = 0.05, |omega| <= 1 rad/s) and
// dt = 1/30 s. n = (tan a, tan b, 1) has e_xz = atan2(tan a, 1) = a and e_yz = b.
//   call 1, a = 0.10, b = -0.05, no derivative yet:
//     omega_y = 4 (0.10) = 0.4,   omega_x = -(4 (-0.05)) = 0.2
//   call 2, a = 0.08, b = -0.02: de_xz/dt = (0.08 - 0.10) 30 = -0.6, de_yz/dt = (-0.02 + 0.05) 30 = 0.9
//     omega_y = 4 (0.08) + 0.05 (-0.6) = 0.32 - 0.03 = 0.29
//     omega_x = -(4 (-0.02) + 0.05 (0.9)) = -(-0.08 + 0.045) = 0.035          (|omega| = 0.292)
//   call 3, a = 0.30, b = 0: de_xz/dt = (0.30 - 0.08) 30 = 6.6, de_yz/dt = (0 + 0.02) 30 = 0.6
//     omega_y = 4 (0.30) + 0.05 (6.6) = 1.2 + 0.33 = 1.53,  omega_x = -(0 + 0.05 (0.6)) = -0.03
//     |omega| = sqrt(1.53^2 + 0.03^2) = sqrt(2.3418) = 1.530294 > 1: scaled to norm 1,
//     omega = (-0.03, 1.53) / sqrt(2.3418) = (-0.0196041, 0.9998078)
TEST(OrientationLaw, HandComputedStepsAtTheDefaults) {
  using V3 = Eigen::Vector3d;
  asee::OrientationLaw<double> law;
  Eigen::Vector2d w;
  bool sat = true;
  const double dt = 1.0 / 30.0;
  ASSERT_EQ(law.update(V3(std::tan(0.10), std::tan(-0.05), 1), dt, w, &sat), Status::kOk);
  expect_rel(w(0), 0.2, "call 1 omega_x");
  expect_rel(w(1), 0.4, "call 1 omega_y");
  EXPECT_FALSE(sat);
  ASSERT_EQ(law.update(V3(std::tan(0.08), std::tan(-0.02), 1), dt, w, &sat), Status::kOk);
  expect_rel(w(0), 0.035, "call 2 omega_x");
  expect_rel(w(1), 0.29, "call 2 omega_y");
  EXPECT_FALSE(sat);
  ASSERT_EQ(law.update(V3(std::tan(0.30), 0, 1), dt, w, &sat), Status::kOk);
  expect_rel(w(0), -0.03 / std::sqrt(2.3418), "call 3 omega_x");
  expect_rel(w(1), 1.53 / std::sqrt(2.3418), "call 3 omega_y");
  EXPECT_TRUE(sat);
}

TYPED_TEST(OrientationLawTest, SaturatesKeepingDirection) {
  using S = TypeParam;
  asee::OrientationLawSettings s;
  s.max_rate = 0.1;
  asee::OrientationLaw<S> law(s);
  Eigen::Matrix<S, 2, 1> w;
  bool sat = false;
  const Eigen::Matrix<S, 3, 1> n(S(0.8), S(-0.5), S(0.4));
  ASSERT_EQ(law.update(n, S(0.033), w, &sat), Status::kOk);
  EXPECT_TRUE(sat);
  EXPECT_NEAR(w.norm(), S(0.1), asee_test::tight_tol<S>());
  const auto e = asee::tilt_angles(n);
  Eigen::Matrix<S, 2, 1> dir(-e.out_of_plane, e.in_plane);
  EXPECT_LT((w.normalized() - dir.normalized()).norm(), asee_test::tight_tol<S>() * 10);
}

TYPED_TEST(OrientationLawTest, InvalidNormalGivesZero) {
  using S = TypeParam;
  asee::OrientationLaw<S> law;
  Eigen::Matrix<S, 2, 1> w;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(law.update(Eigen::Matrix<S, 3, 1>(nan, 0, 1), S(0.033), w), Status::kNonFiniteInput);
  EXPECT_EQ(w.norm(), S(0));
  EXPECT_EQ(law.update(Eigen::Matrix<S, 3, 1>(1, 0, 0), S(0.033), w), Status::kDegenerate);
  EXPECT_EQ(w.norm(), S(0));
}

// ---- force law, eqs. (3)-(4) ------------------------------------------------------------

TEST(ForceLaw, ContinuousAtTheStageSwitch) {
  asee::ForceLawSettings s;
  double v_land = 0, v_scan = 0;
  asee::ForceLaw<double> a(s), b(s);
  ASSERT_EQ(a.update(s.d_threshold, 0.0, v_land), Status::kOk);  // min d_z = d~: still landing
  EXPECT_EQ(a.stage(), asee::ContactStage::kLanding);
  ASSERT_EQ(b.update(s.d_threshold - 1e-9, 0.0, v_scan), Status::kOk);  // just past it, F_z = 0
  EXPECT_EQ(b.stage(), asee::ContactStage::kScanning);
  EXPECT_NEAR(v_land, v_scan, 1e-9);
  // Along an approach at constant speed the output never jumps by more than one step's worth.
  asee::ForceLaw<double> c(s);
  double prev = 0, v = 0, max_jump_at_switch = 0;
  for (int k = 0; k < 400; ++k) {
    const double dz = s.d_threshold + 0.02 - k * 1e-4;
    c.update(dz, 0.0, v);
    if (k > 50) max_jump_at_switch = std::max(max_jump_at_switch, std::abs(v - prev));
    prev = v;
  }
  EXPECT_LT(max_jump_at_switch, s.kp_landing * 1e-4 * 1.01);  // no more than a regular step
}

// Eqs. (3)-(4) by hand at the default settings: d~ = 0.150 m, F~ = 3.5 N, K_p1 = 0.5 1/s,
// K_p2 = 0.0015 m/(N s), w = 0.5, contact force 1 N, |v| <= 0.05 m/s; v_fz(0) = 0.
//   1. landing,  min d_z = 0.19 >= d~, F_z = 0:
//      v = 0.5 (0.19 - 0.15) + 0.0015 (3.5) = 0.02 + 0.00525 = 0.02525
//      v_fz = 0.5 (0.02525) + 0.5 (0) = 0.012625
//   2. landing,  min d_z = 0.17, F_z = 0:   v = 0.5 (0.02) + 0.00525 = 0.01525
//      v_fz = 0.5 (0.01525) + 0.5 (0.012625) = 0.007625 + 0.0063125 = 0.0139375
//   3. scanning, min d_z = 0.149 < d~, F_z = 2.0:   v = 0.0015 (3.5 - 2.0) = 0.00225
//      v_fz = 0.5 (0.00225) + 0.5 (0.0139375) = 0.001125 + 0.00696875 = 0.00809375
//   4. scanning, min d_z = 0.148, F_z = 4.3:   v = 0.0015 (3.5 - 4.3) = -0.0012
//      v_fz = 0.5 (-0.0012) + 0.5 (0.00809375) = -0.0006 + 0.004046875 = 0.003446875
//   A fresh law at min d_z = 0.30: v = 0.5 (0.15) + 0.00525 = 0.08025, saturated to 0.05;
//      v_fz = 0.5 (0.05) = 0.025
// At w = 0.5 eq. (3) cannot tell w from 1 - w, so steps 1-2 once more at w = 0.2:
//      v_fz = 0.2 (0.02525) = 0.00505, then 0.2 (0.01525) + 0.8 (0.00505) = 0.00305 + 0.00404 = 0.00709
TEST(ForceLaw, HandComputedStepsAtTheDefaults) {
  using asee::ContactStage;
  struct Step {
    double near_dz, force_z;  // [m], [N]
    ContactStage stage;
    double v_fz;  // [m/s], by hand above
  };
  const Step steps[] = {{0.19, 0.0, ContactStage::kLanding, 0.012625},
                        {0.17, 0.0, ContactStage::kLanding, 0.0139375},
                        {0.149, 2.0, ContactStage::kScanning, 0.00809375},
                        {0.148, 4.3, ContactStage::kScanning, 0.003446875}};
  asee::ForceLaw<double> law;
  double v = 0;
  for (const Step& st : steps) {
    const std::string what = "near_dz " + std::to_string(st.near_dz);
    ASSERT_EQ(law.update(st.near_dz, st.force_z, v), Status::kOk) << what;
    EXPECT_EQ(law.stage(), st.stage) << what;
    expect_rel(v, st.v_fz, what);
  }
  asee::ForceLaw<double> fresh;
  ASSERT_EQ(fresh.update(0.30, 0.0, v), Status::kOk);
  expect_rel(v, 0.025, "saturated");
  asee::ForceLawSettings s;
  s.smoothing = 0.2;
  asee::ForceLaw<double> w02(s);
  ASSERT_EQ(w02.update(0.19, 0.0, v), Status::kOk);
  expect_rel(v, 0.00505, "w = 0.2, step 1");
  ASSERT_EQ(w02.update(0.17, 0.0, v), Status::kOk);
  expect_rel(v, 0.00709, "w = 0.2, step 2");
}

TEST(ForceLaw, ContactForceEndsLandingAndHysteresis) {
  asee::ForceLawSettings s;
  asee::ForceLaw<double> law(s);
  double v = 0;
  law.update(0.30, 0.0, v);
  EXPECT_EQ(law.stage(), asee::ContactStage::kLanding);
  const double v_land = v;
  law.update(0.30, s.contact_force + 0.5, v);  // touching although the camera says "far"
  EXPECT_EQ(law.stage(), asee::ContactStage::kScanning);
  EXPECT_LT(v, v_land);  // now on force: slows down
  asee::ForceLaw<double> h(s);
  h.update(s.d_threshold - 0.001, 0.0, v);
  EXPECT_EQ(h.stage(), asee::ContactStage::kScanning);
  h.update(s.d_threshold + 0.5 * s.stage_hysteresis, 0.0, v);  // inside the hysteresis band
  EXPECT_EQ(h.stage(), asee::ContactStage::kScanning);
  h.update(s.d_threshold + 2 * s.stage_hysteresis, 0.0, v);  // beyond it: lift-off
  EXPECT_EQ(h.stage(), asee::ContactStage::kLanding);
}

TEST(ForceLaw, LandingApproachesAndSlowsDown) {
  asee::ForceLaw<double> law;
  double prev = 1e9, v = 0;
  for (double dz = 0.40; dz >= 0.151; dz -= 0.01) {
    asee::ForceLaw<double> fresh;
    ASSERT_EQ(fresh.update(dz, 0.0, v), Status::kOk);
    EXPECT_EQ(fresh.stage(), asee::ContactStage::kLanding);
    EXPECT_GT(v, 0.0) << "dz=" << dz;  // v > 0: toward the body
    EXPECT_LE(v, prev + 1e-15) << "dz=" << dz;
    prev = v;
  }
}

TEST(ForceLaw, ScanningSignAndInvalidInputs) {
  asee::ForceLaw<double> law;
  double v = 0;
  law.update(0.1, 1.0, v);
  EXPECT_EQ(law.stage(), asee::ContactStage::kScanning);
  EXPECT_GT(v, 0.0);  // too little force: press in
  asee::ForceLaw<double> l2;
  l2.update(0.1, 6.0, v);
  EXPECT_LT(v, 0.0);  // too much: back off
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(l2.update(0.1, nan, v), Status::kNonFiniteInput);
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(l2.update(nan, 2.0, v), Status::kOk);  // scanning keeps going on force alone
  asee::ForceLaw<double> l3;
  EXPECT_EQ(l3.update(nan, 0.0, v), Status::kNonFiniteInput);  // landing without a distance
  EXPECT_EQ(v, 0.0);
  asee::ForceLawSettings bad;
  bad.smoothing = 1.0;
  asee::ForceLaw<double> l4(bad);
  EXPECT_EQ(l4.update(0.2, 0.0, v), Status::kInvalidArgument);
  EXPECT_EQ(v, 0.0);
}

// Spring contact model. The probe tip moves along probe z (the axis of the law). Skin at
// z_s; contact force F = k max(0, z - z_s), k in 0.2-5 N/mm. Simulated at 1 kHz; the law
// runs at 30 Hz on a force sample with Gaussian noise (sigma 0.1 N) and a min(d_z) with noise
// (sigma 0.5 mm). The robot follows the command with a first-order lag of 20 ms.
struct ContactRun {
  double max_force = 0;
  double mean_err_hold = 0;
  double t_contact = -1;
};

ContactRun simulate_contact(double k_n_per_mm, std::mt19937_64& rng, const asee::ForceLawSettings& s) {
  const double k = k_n_per_mm * 1000.0;  // [N/m]
  std::normal_distribution<double> f_noise(0.0, 0.1), d_noise(0.0, 0.0005);
  const double z_skin = 0.10;  // skin 100 mm beyond the tip at start
  double z = 0.0, v_robot = 0.0, v_cmd = 0.0;
  asee::ForceLaw<double> law(s);
  const double T = 0.001, t_end = 60.0, hold_from = 40.0;
  const int substeps = 33;  // 30.3 Hz control
  ContactRun r;
  double sum = 0;
  int cnt = 0;
  for (int tick = 0; tick * T < t_end; ++tick) {
    const double force = k * std::max(0.0, z - z_skin);
    if (tick % substeps == 0) {
      const double near_dz = s.d_threshold + (z_skin - z) + d_noise(rng);
      law.update(near_dz, force + f_noise(rng), v_cmd);
    }
    v_robot += (v_cmd - v_robot) * (T / 0.020);
    z += v_robot * T;
    const double f_true = k * std::max(0.0, z - z_skin);
    if (f_true > 0 && r.t_contact < 0) r.t_contact = tick * T;
    r.max_force = std::max(r.max_force, f_true);
    if (tick * T >= hold_from) {
      sum += f_true - s.force_ref;
      ++cnt;
    }
  }
  r.mean_err_hold = sum / cnt;
  return r;
}

TEST(ForceLaw, SpringContactLandsWithoutOvershootThenHolds) {
  const asee::ForceLawSettings s;
  const int n = seed_count(12);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(4, i);
    // Both ends of the range, then random stiffness in it.
    const double k = i == 0 ? 0.2 : i == 1 ? 5.0 : std::uniform_real_distribution<double>(0.2, 5.0)(rng);
    const ContactRun r = simulate_contact(k, rng, s);
    EXPECT_GT(r.t_contact, 0.0) << "k=" << k << " N/mm never landed";
    EXPECT_LE(r.max_force, s.force_ref + 0.5) << "k=" << k << " N/mm case " << i;
    EXPECT_LT(std::abs(r.mean_err_hold), 0.05) << "k=" << k << " N/mm case " << i;
  }
}

}  // namespace
