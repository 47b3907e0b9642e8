// SPDX-License-Identifier: MIT
// 1 kHz command shaper: property test over random stepwise command sequences (seeded):
// zero violations of the velocity, acceleration and jerk limits at every 1 ms sample, and a
// held target is reached exactly.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "asee/control/command_shaper.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;
using asee_test::rng_for;
using asee_test::seed_count;

template <class S>
class ShaperTest : public ::testing::Test {};
TYPED_TEST_SUITE(ShaperTest, asee_test::Scalars);

// Relative slack for rounding: the checks difference commanded samples (as libfranka does),
// which amplifies the rounding of v by 1/T (acceleration) and 1/T^2 (jerk).
template <class S>
double slack() {
  return sizeof(S) == sizeof(float) ? 2e-3 : 1e-9;
}

struct Violations {
  long vel = 0, acc = 0, jerk = 0;
  long total() const { return vel + acc + jerk; }
};

template <class S>
void check_norms(const Eigen::Matrix<double, 6, 1>& v, const Eigen::Matrix<double, 6, 1>& v1,
                 const Eigen::Matrix<double, 6, 1>& v2, const asee::CartesianShaperSettings& s, Violations& bad) {
  const double T = s.period, k = slack<S>();
  const double lim_v[2] = {s.max_lin_vel, s.max_rot_vel}, lim_a[2] = {s.max_lin_acc, s.max_rot_acc},
               lim_j[2] = {s.max_lin_jerk, s.max_rot_jerk};
  for (int g = 0; g < 2; ++g) {
    const auto x = v.segment<3>(3 * g), x1 = v1.segment<3>(3 * g), x2 = v2.segment<3>(3 * g);
    if (x.norm() > lim_v[g] * (1 + k)) ++bad.vel;
    if ((x - x1).norm() / T > lim_a[g] * (1 + k) + 1e-9) ++bad.acc;
    // Jerk slack: the rounding of three samples, divided by T^2.
    const double jr = sizeof(S) == sizeof(float) ? 4 * 6e-8 * lim_v[g] / (T * T) : 1e-6;
    if ((x - 2 * x1 + x2).norm() / (T * T) > lim_j[g] * (1 + k) + jr) ++bad.jerk;
  }
}

TYPED_TEST(ShaperTest, RandomStepwiseCommandsNeverBreakTheLimits) {
  using S = TypeParam;
  using V6 = Eigen::Matrix<S, 6, 1>;
  const int n = seed_count(40);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(20, i);
    asee::CartesianShaperSettings s;  // Panda limits by default
    if (i % 3 == 1) {                 // gentler, integrator-chosen limits
      s.max_lin_vel = 0.1;
      s.max_lin_acc = 0.5;
      s.max_lin_jerk = 50;
      s.max_rot_vel = 0.3;
      s.max_rot_acc = 1;
      s.max_rot_jerk = 100;
    }
    asee::CartesianCommandShaper<S> sh(s);
    std::uniform_real_distribution<double> u(-1.3, 1.3);  // beyond the limits too: clamped
    std::uniform_int_distribution<int> hold(11, 34);        // 30-90 Hz updates
    std::uniform_int_distribution<int> kind(0, 19);
    Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero(), v1 = v, v2 = v;  // at rest
    Violations bad;
    long samples = 0;
    for (int seg = 0; seg < 150; ++seg) {
      V6 tgt;
      for (int a = 0; a < 6; ++a) tgt(a) = S(u(rng) * (a < 3 ? s.max_lin_vel : s.max_rot_vel));
      const int kd = kind(rng);
      if (kd == 0) tgt.setZero();
      if (kd == 1) tgt(2) = std::numeric_limits<S>::quiet_NaN();  // invalid: smooth stop
      sh.set_target(tgt);
      const int steps = hold(rng);
      for (int t = 0; t < steps; ++t) {
        V6 out;
        sh.step(out);
        v2 = v1;
        v1 = v;
        v = out.template cast<double>();
        ASSERT_TRUE(v.allFinite());
        check_norms<S>(v, v1, v2, s, bad);
        ++samples;
      }
    }
    EXPECT_EQ(bad.total(), 0) << "case " << i << ": " << bad.vel << " velocity, " << bad.acc << " acceleration, "
                              << bad.jerk << " jerk violations in " << samples << " samples";
    // Hold a final target: reached exactly, limits still held on the way, then stays.
    V6 tgt;
    for (int a = 0; a < 6; ++a) tgt(a) = S(0.5 * u(rng) * (a < 3 ? s.max_lin_vel : s.max_rot_vel) / std::sqrt(3.0));
    sh.set_target(tgt);
    V6 out;
    for (int t = 0; t < 3000; ++t) {
      sh.step(out);
      v2 = v1;
      v1 = v;
      v = out.template cast<double>();
      check_norms<S>(v, v1, v2, s, bad);
    }
    EXPECT_EQ(bad.total(), 0) << "case " << i << " while settling";
    for (int a = 0; a < 6; ++a) EXPECT_EQ(out(a), tgt(a)) << "case " << i << " axis " << a;
  }
}

TYPED_TEST(ShaperTest, ConstantTargetFromRestNoOvershootExactArrival) {
  using S = TypeParam;
  const int n = seed_count(100);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(21, i);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    asee::AxisShaper<S> ax({1.0, 13.0, 6500.0}, S(0.001));
    const S tgt = S(u(rng));
    S v = 0, prev = 0;
    int arrived = -1;
    for (int t = 0; t < 2000; ++t) {
      ax.step(tgt, v);
      if (tgt > 0) {
        EXPECT_LE(v, tgt) << "case " << i << " t=" << t;
      } else {
        EXPECT_GE(v, tgt) << "case " << i << " t=" << t;
      }
      EXPECT_GE((v - prev) * (tgt > 0 ? 1 : -1), S(0)) << "monotone, case " << i;  // no reversal
      prev = v;
      if (v == tgt && arrived < 0) arrived = t;
    }
    EXPECT_GE(arrived, 0) << "case " << i << " target " << tgt;
    EXPECT_EQ(v, tgt);
  }
}

// Positive finite limits are all accepted by configure(), so every one must give a step that
// returns: a jerk limit tiny for the velocity range once made g_inverse's rounding fix-up loop
// forever (m beyond 1 / epsilon, where m -= 1 does nothing; or, with J T^2 underflowing to 0,
// m += 1 while already on the target). Found by tests/fuzz/fuzz_control.
TYPED_TEST(ShaperTest, ExtremeValidLimitsStillStepWithinLimits) {
  using S = TypeParam;
  const S tiny = std::numeric_limits<S>::denorm_min(), huge = std::numeric_limits<S>::max() / 4;
  const asee::AxisLimits cases[] = {{1, 1, double(S(1e-30))}, {1, 1, double(tiny)}, {double(huge), 1, 1},
                                    {double(huge), double(huge), double(tiny)}};
  for (const asee::AxisLimits& lim : cases) {
    asee::AxisShaper<S> ax;
    ASSERT_EQ(ax.configure(lim, S(0.001)), Status::kOk);
    S v = 0, v_prev = 0;
    for (int k = 0; k < 10; ++k) {
      ax.step(k < 2 ? S(0) : S(lim.max_vel), v);  // at rest on the target first, then a step
      ASSERT_TRUE(std::isfinite(v));
      EXPECT_LE(std::abs(v), S(lim.max_vel));
      EXPECT_LE(std::abs(v - v_prev), S(lim.max_acc) * S(0.001) * S(1.0001));
      v_prev = v;
    }
  }
}

TEST(Shaper, InvalidSettingsAndTarget) {
  asee::CartesianShaperSettings s;
  s.max_lin_jerk = 0;
  asee::CartesianCommandShaper<double> sh;
  EXPECT_EQ(sh.configure(s), Status::kInvalidArgument);
  EXPECT_EQ(sh.settings().max_lin_jerk, 6500.0);  // unchanged
  Eigen::Matrix<double, 6, 1> t = Eigen::Matrix<double, 6, 1>::Constant(0.1);
  t(4) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sh.set_target(t), Status::kNonFiniteInput);
  EXPECT_EQ(sh.target().norm(), 0.0);
}

}  // namespace
