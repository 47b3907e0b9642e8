// SPDX-License-Identifier: MIT
// The force-sensor tare: the median of the in-air readings, frozen at contact, bounded, and
// what ProbeController subtracts before the force law and the force cap.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "asee/control/force_tare.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/constants.hpp"
#include "control/test_util.hpp"

namespace {

using asee::ForceTare;
using asee::ForceTareSettings;
using asee_test::rng_for;
using asee_test::seed_count;

TEST(ForceTare, MedianOfTheInAirReadingsWithinItsSamplingError) {
  // Offset b plus white noise sigma: the median of n readings has a standard error of
  // sqrt(pi / 2) sigma / sqrt(n) (asymptotically); 4 of them bound every seeded case.
  const double sigma = 0.15;
  for (int c = 0; c < seed_count(50); ++c) {
    std::mt19937_64 rng = rng_for(31, c);
    std::uniform_real_distribution<double> ub(-0.4, 0.4);
    std::uniform_int_distribution<int> un(20, 300);
    std::normal_distribution<double> noise(0.0, sigma);
    const double b = ub(rng);
    const int n = un(rng);
    ForceTare<double> t;
    for (int i = 0; i < n; ++i) t.push_in_air(b + noise(rng));
    const double kept = std::min<double>(n, ForceTare<double>::kCapacity);
    const double se = std::sqrt(asee::kPi<double> / 2.0) * sigma / std::sqrt(kept);
    EXPECT_NEAR(t.offset(), b, 4.0 * se) << "case " << c << ", " << n << " readings";
    EXPECT_FALSE(t.rejected());
  }
}

TEST(ForceTare, ExactOnNoiseFreeReadingsAndRobustToSpikes) {
  ForceTare<double> t;
  for (int i = 0; i < 100; ++i) t.push_in_air(i % 20 == 0 ? 25.0 : 0.2);  // a 25 N spike every 20th
  EXPECT_DOUBLE_EQ(t.offset(), 0.2);
  ForceTare<double> even;  // an even count takes the mean of the two middle readings
  for (double f : {0.1, 0.3, 0.2, 0.4, 0.0, 0.5, 0.1, 0.3, 0.2, 0.4}) even.push_in_air(f);
  EXPECT_NEAR(even.offset(), 0.25, 1e-15);
}

TEST(ForceTare, NoTareBeforeMinSamplesBeyondTheBoundOrWhenDisabled) {
  ForceTareSettings s;
  ForceTare<double> t(s);
  for (int i = 0; i < s.min_samples - 1; ++i) t.push_in_air(0.3);
  EXPECT_EQ(t.offset(), 0.0) << "fewer than min_samples readings";
  t.push_in_air(0.3);
  EXPECT_DOUBLE_EQ(t.offset(), 0.3);

  ForceTare<double> far(s);  // 2 N in the air is not a zero offset: something touches
  for (int i = 0; i < 30; ++i) far.push_in_air(2.0);
  EXPECT_EQ(far.offset(), 0.0);
  EXPECT_TRUE(far.rejected());

  s.enabled = false;
  ForceTare<double> off(s);
  for (int i = 0; i < 30; ++i) off.push_in_air(0.3);
  EXPECT_EQ(off.offset(), 0.0);

  ForceTare<double> nan;
  for (int i = 0; i < 30; ++i) nan.push_in_air(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(nan.offset(), 0.0) << "non-finite readings are not counted";
}

TEST(ForceTare, FrozenAtContactUntilReset) {
  ForceTare<double> t;
  for (int i = 0; i < 20; ++i) t.push_in_air(0.3);
  t.freeze();
  for (int i = 0; i < 200; ++i) t.push_in_air(-0.4);
  EXPECT_DOUBLE_EQ(t.offset(), 0.3);
  t.reset();
  EXPECT_EQ(t.offset(), 0.0);
  EXPECT_FALSE(t.frozen());
}

// ---- in ProbeController --------------------------------------------------------------------

using Ctrl = asee::ProbeController<double>;

asee::ControlInput<double> landing_input(double now, double force, double near_dz) {
  const double pi = asee::kPi<double>;
  asee::ControlInput<double> in;
  in.normal_probe = Eigen::Vector3d::UnitZ();
  in.normal_valid = true;
  in.normal_time = now;
  in.force_z = force;
  in.force_time = now;
  in.near_dz = near_dz;
  in.now = now;
  in.dt = 1.0 / 30;
  in.q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  return in;
}

TEST(ForceTareInController, InAirReadingsTareTheForceLawAndTheCap) {
  Ctrl c;
  const double d = c.settings().force.d_threshold, b = 0.3;
  asee::ControlOutput<double> out;
  double now = 1.0;
  // Landing, the skin 5 cm beyond d~: every reading is the offset.
  for (int i = 0; i < 30; ++i, now += 1.0 / 30) c.update(landing_input(now, b, d + 0.05), out);
  EXPECT_DOUBLE_EQ(out.force_offset, b);
  // No skin in view (near_dz NaN) neither tares nor freezes: 40 such readings of 0.45 N would
  // have moved the median to 0.45.
  for (int i = 0; i < 40; ++i, now += 1.0 / 30)
    c.update(landing_input(now, 0.45, std::numeric_limits<double>::quiet_NaN()), out);
  EXPECT_DOUBLE_EQ(out.force_offset, b);
  // Contact: frozen; in scanning, a reading of force_ref + b is the reference, so the force
  // law's velocity along z settles to zero (eq. (3)) where an untared loop would retract.
  const double fref = c.settings().force.force_ref;
  for (int i = 0; i < 300; ++i, now += 1.0 / 30) c.update(landing_input(now, fref + b, d - 0.01), out);
  EXPECT_EQ(out.stage, asee::ContactStage::kScanning);
  EXPECT_DOUBLE_EQ(out.force_offset, b);
  EXPECT_NEAR(out.twist_body(2), 0.0, 1e-9) << "v_z at the tared reference";
  // The cap sees the tared force: cap + b / 2 as read is below the cap.
  const double cap = c.settings().safety.force_cap;
  EXPECT_NE(c.update(landing_input(now, cap + 0.5 * b, d - 0.01), out), asee::Status::kForceCapExceeded);
  now += 1.0 / 30;
  EXPECT_EQ(c.update(landing_input(now, cap + 1.5 * b, d - 0.01), out), asee::Status::kForceCapExceeded);
  // A new landing tares again.
  c.reset();
  now += 1.0 / 30;
  c.update(landing_input(now, 0.1, d + 0.05), out);
  EXPECT_EQ(out.force_offset, 0.0);
}

TEST(ForceTareInController, ContactFromTheFirstCycleMeansNoTare) {
  Ctrl c;
  const double d = c.settings().force.d_threshold;
  asee::ControlOutput<double> out;
  double now = 1.0;
  for (int i = 0; i < 30; ++i, now += 1.0 / 30) c.update(landing_input(now, 0.3, d - 0.01), out);
  EXPECT_EQ(out.force_offset, 0.0);
  EXPECT_FALSE(out.flags.tare_rejected);
}

TEST(ForceTareInController, SettingsAreValidated) {
  asee::ProbeControllerSettings<double> s;
  s.force_tare.min_samples = 0;
  EXPECT_NE(asee::validate(s), "");
  s = {};
  s.force_tare.max_offset = s.force.force_ref;
  EXPECT_NE(asee::validate(s), "");
  s = {};
  EXPECT_EQ(asee::validate(s), "");
}

}  // namespace
