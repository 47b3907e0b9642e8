// SPDX-License-Identifier: MIT
// ForceRate: the least-squares slope of the last readings, against ramps computed by hand and
// the noise figure its header states.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "asee/session/force_rate.hpp"

namespace force_rate_test {

using asee::ForceRate;

TEST(ForceRate, SlopeOfARampIsExact) {
  ForceRate r;
  for (int k = 0; k < 50; ++k) r.push(1.0 + 1e-3 * k, 3.0 + 120.0 * 1e-3 * k);  // 120 N/s
  EXPECT_NEAR(r.rate(), 120.0, 1e-6);
  for (int k = 50; k < 80; ++k) r.push(1.0 + 1e-3 * k, 3.0 + 120.0 * 0.049 - 4.0 * 1e-3 * (k - 49));
  EXPECT_NEAR(r.rate(), -4.0, 1e-6);  // the window holds only the falling readings
}

TEST(ForceRate, UsesStampsNotTicks) {
  ForceRate r;
  // Readings 2 ms apart with every other one missing: still 50 N/s.
  for (int k = 0; k < 20; ++k) r.push(2e-3 * k, 50.0 * 2e-3 * k);
  EXPECT_NEAR(r.rate(), 50.0, 1e-6);
}

TEST(ForceRate, ZeroUntilHalfAWindowAndAfterClear) {
  ForceRate r;
  for (int k = 0; k < ForceRate::kWindow / 2 - 1; ++k) r.push(1e-3 * k, 100.0 * k);
  EXPECT_EQ(r.rate(), 0.0);
  r.push(1e-3 * (ForceRate::kWindow / 2 - 1), 100.0 * (ForceRate::kWindow / 2 - 1));
  EXPECT_NEAR(r.rate(), 1e5, 1e-3);
  r.clear();
  EXPECT_EQ(r.rate(), 0.0);
  for (int k = 0; k < ForceRate::kWindow; ++k) r.push(5.0 + 1e-3 * k, -7.0 * 1e-3 * k);
  EXPECT_NEAR(r.rate(), -7.0, 1e-6);
}

TEST(ForceRate, IgnoresRepeatedOrOlderStampsAndNonFinite) {
  ForceRate r;
  for (int k = 0; k < 20; ++k) r.push(1e-3 * k, 10.0 * 1e-3 * k);
  r.push(0.019, 1000.0);  // the newest stamp again: a repeated reading
  r.push(0.005, 1000.0);  // older
  r.push(0.030, std::nan(""));
  r.push(std::nan(""), 1000.0);
  EXPECT_NEAR(r.rate(), 10.0, 1e-6);
}

// The header's figure: sd sigma sqrt(12 / (n (n^2 - 1))) / 1 ms for white noise, 7.8 N/s at
// sigma 0.2 N; over 4000 windows the sample sd is within 5 % of it (a chi-square bound).
TEST(ForceRate, NoiseOfTheSlopeIsAsStated) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> n(0.0, 0.2);
  const int m = 4000, w = ForceRate::kWindow;
  double s2 = 0;
  for (int j = 0; j < m; ++j) {
    ForceRate r;
    for (int k = 0; k < w; ++k) r.push(1e-3 * k, 3.0 + n(g));
    s2 += r.rate() * r.rate();
  }
  const double sd = std::sqrt(s2 / m);
  const double stated = 0.2 * std::sqrt(12.0 / (w * (w * w - 1.0))) / 1e-3;
  EXPECT_NEAR(stated, 7.76, 0.01);
  EXPECT_NEAR(sd, stated, 0.05 * stated);
}

}  // namespace force_rate_test
