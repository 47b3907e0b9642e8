// SPDX-License-Identifier: MIT
// Evaluation metrics (paper Sec. III/IV): angle error, Chamfer distance (with its kd-tree against
// brute force), CNR (eq. 8), response time, mean ± std. Hand-computed cases and laws.
#include <asee/metrics/angle.hpp>
#include <asee/metrics/chamfer.hpp>
#include <asee/metrics/cnr.hpp>
#include <asee/metrics/response_time.hpp>
#include <asee/metrics/stats.hpp>
#include <asee/points/point_view.hpp>
#include <asee/search/kd_tree.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace {

using asee::Status;
using Cloud = std::vector<Eigen::Vector3f>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- angle --------------------------------------------------------------------------------------

TEST(Angle, HandComputedCases) {
  EXPECT_NEAR(asee::angle_between(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)).angle_deg, 90.0, 1e-12);
  EXPECT_NEAR(asee::angle_between(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0)).angle_deg, 45.0, 1e-12);
  EXPECT_NEAR(asee::angle_between(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 1, std::sqrt(3.0))).angle_deg, 30.0,
              1e-12);
  EXPECT_NEAR(asee::angle_between(Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(1, 2, 3)).angle_deg, 0.0, 1e-12);
}

TEST(Angle, Laws) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d v(g(rng), g(rng), g(rng)), w(g(rng), g(rng), g(rng));
    SCOPED_TRACE(testing::Message() << "v " << v.transpose() << " w " << w.transpose());
    EXPECT_NEAR(asee::angle_between(v, -v).angle_deg, 180.0, 1e-12);
    EXPECT_NEAR(asee::angle_between(v, v).angle_deg, 0.0, 1e-12);
    const double a = asee::angle_between(v, w).angle_deg;
    EXPECT_NEAR(asee::angle_between(w, v).angle_deg, a, 1e-12);          // symmetric
    EXPECT_NEAR(asee::angle_between(3.0 * v, 0.5 * w).angle_deg, a, 1e-12);  // scale invariant
    EXPECT_NEAR(asee::angle_between(v, -w).angle_deg, 180.0 - a, 1e-12);
    EXPECT_NEAR(asee::angle_between_axes(v, -w).angle_deg, std::min(a, 180.0 - a), 1e-12);
  }
  // Accurate for tiny angles, where acos(dot) would lose everything: 1e-9 rad.
  EXPECT_NEAR(asee::angle_between(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1e-9, 0)).angle_deg,
              1e-9 * asee::kDegPerRad<double>, 1e-18);
}

TEST(Angle, DegenerateInputHasStatus) {
  EXPECT_EQ(asee::angle_between(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0)).status, Status::kDegenerate);
  EXPECT_EQ(asee::angle_between(Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d(1, 0, 0)).status,
            Status::kNonFiniteInput);
}

// ---- kd-tree ------------------------------------------------------------------------------------

std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, std::size_t n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

TEST(KdTree, ExactAgainstBruteForce) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    for (std::size_t n : {1u, 2u, 7u, 100u, 2000u}) {
      auto pts = random_points(rng, n, 0.5);
      if (n == 2000) {  // duplicates and a flat slab exercise ties and zero extents
        for (std::size_t i = 0; i < 200; ++i) pts[i] = pts[1000 + i % 5];
        for (std::size_t i = 200; i < 600; ++i) pts[i].z() = 0.0;
      }
      const asee::KdTree3 tree(pts, 4);
      const auto queries = random_points(rng, 500, 0.7);
      for (const auto& q : queries) {
        double best = std::numeric_limits<double>::infinity();
        for (const auto& p : pts) best = std::min(best, (p - q).squaredNorm());
        std::size_t idx = 0;
        double d2 = -1.0;
        ASSERT_TRUE(tree.nearest(q, &idx, &d2));
        ASSERT_EQ(d2, best) << "seed " << seed << " n " << n << " q " << q.transpose();
        ASSERT_EQ((pts[idx] - q).squaredNorm(), best) << "seed " << seed << " n " << n;
      }
    }
  }
  EXPECT_FALSE(asee::KdTree3().nearest(Eigen::Vector3d::Zero(), nullptr, nullptr));
}

// ---- Chamfer ------------------------------------------------------------------------------------

TEST(Chamfer, HandComputedCase) {
  const Cloud a{{0, 0, 0}, {1, 0, 0}};
  const Cloud b{{0, 0, 1}};
  // A -> B: 1 and sqrt(2); B -> A: 1.
  auto r = asee::chamfer_distance(a, b);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_DOUBLE_EQ(r.mean_a_to_b, (1.0 + std::sqrt(2.0)) / 2.0);
  EXPECT_DOUBLE_EQ(r.mean_b_to_a, 1.0);
  EXPECT_DOUBLE_EQ(r.distance, 0.5 * ((1.0 + std::sqrt(2.0)) / 2.0 + 1.0));
  EXPECT_EQ(r.count_a, 2u);
  EXPECT_EQ(r.count_b, 1u);
  asee::ChamferSettings sq;
  sq.squared = true;  // A -> B: 1 and 2; B -> A: 1
  r = asee::chamfer_distance(a, b, sq);
  EXPECT_DOUBLE_EQ(r.mean_a_to_b, 1.5);
  EXPECT_DOUBLE_EQ(r.mean_b_to_a, 1.0);
  EXPECT_DOUBLE_EQ(r.distance, 1.25);
}

TEST(Chamfer, LawsOnSeededClouds) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.1f, 0.1f);
    Cloud a(300), b(450);
    for (auto& p : a) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
    for (auto& p : b) p = Eigen::Vector3f(u(rng), u(rng), 0.02f + u(rng));
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const auto ab = asee::chamfer_distance(a, b);
    const auto ba = asee::chamfer_distance(b, a);
    EXPECT_EQ(ab.distance, ba.distance);  // symmetric
    EXPECT_EQ(ab.mean_a_to_b, ba.mean_b_to_a);
    EXPECT_EQ(asee::chamfer_distance(a, a).distance, 0.0);  // CD(A, A) = 0
    EXPECT_GT(ab.distance, 0.0);
    // Brute force.
    double sa = 0.0, sb = 0.0;
    for (const auto& p : a) {
      double m = 1e30;
      for (const auto& q : b) m = std::min(m, (p.cast<double>() - q.cast<double>()).norm());
      sa += m;
    }
    for (const auto& q : b) {
      double m = 1e30;
      for (const auto& p : a) m = std::min(m, (p.cast<double>() - q.cast<double>()).norm());
      sb += m;
    }
    EXPECT_NEAR(ab.mean_a_to_b, sa / 300.0, 1e-15);
    EXPECT_NEAR(ab.mean_b_to_a, sb / 450.0, 1e-15);
    // Translating both clouds leaves CD unchanged (up to float rounding of the moved points).
    Cloud at = a, bt = b;
    const Eigen::Vector3f shift(0.3f, -0.2f, 0.1f);
    for (auto& p : at) p += shift;
    for (auto& p : bt) p += shift;
    EXPECT_NEAR(asee::chamfer_distance(at, bt).distance, ab.distance, 1e-6);
    // Duplicating every point of B does not change the means.
    Cloud bb = b;
    bb.insert(bb.end(), b.begin(), b.end());
    EXPECT_NEAR(asee::chamfer_distance(a, bb).distance, ab.distance, 1e-15);
  }
}

TEST(Chamfer, AnyCloudTypeAndNonFinitePointsSkipped) {
  const std::vector<double> xyz{0, 0, 0, kNaN, kNaN, kNaN, 1, 0, 0};
  const asee::PointView<double> view{xyz.data(), 3, 3};
  const std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> b{{0, 0, 1, 1}};
  const auto r = asee::chamfer_distance(view, b);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.count_a, 2u);
  EXPECT_DOUBLE_EQ(r.distance, 0.5 * ((1.0 + std::sqrt(2.0)) / 2.0 + 1.0));
  EXPECT_EQ(asee::chamfer_distance(Cloud{}, b).status, Status::kEmptyInput);
  const std::vector<double> nan_only{kNaN, 0, 0};
  EXPECT_EQ(asee::chamfer_distance(b, asee::PointView<double>{nan_only.data(), 1, 3}).status, Status::kEmptyInput);
}

// ---- CNR (eq. 8) --------------------------------------------------------------------------------

TEST(Cnr, HandComputedCase) {
  // 4 x 2 image, row-major. ROI = column 0 (1, 3): mean 2, population std 1.
  // Background = columns 2..3 (10, 12, 10, 12): mean 11, population std 1. CNR = 9 / sqrt(2).
  const std::array<std::uint8_t, 8> img{1, 50, 10, 12,  //
                                        3, 60, 10, 12};
  const auto r = asee::contrast_to_noise_ratio(img.data(), 4, 2, 4, {0, 0, 1, 2}, {2, 0, 2, 2});
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_DOUBLE_EQ(r.mean_roi, 2.0);
  EXPECT_DOUBLE_EQ(r.std_roi, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_bg, 11.0);
  EXPECT_DOUBLE_EQ(r.std_bg, 1.0);
  EXPECT_DOUBLE_EQ(r.cnr, 9.0 / std::sqrt(2.0));
}

TEST(Cnr, StrideAndEigenOverloadAgree) {
  // Same image with 3 padding pixels per row (garbage that must not be read).
  const std::array<float, 14> padded{1, 50, 10, 12, 999, -999, 1e9f,  //
                                     3, 60, 10, 12, 999, -999, 1e9f};
  const auto r = asee::contrast_to_noise_ratio(padded.data(), 4, 2, 7, {0, 0, 1, 2}, {2, 0, 2, 2});
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_DOUBLE_EQ(r.cnr, 9.0 / std::sqrt(2.0));
  Eigen::Matrix<double, 2, 4> m;
  m << 1, 50, 10, 12, 3, 60, 10, 12;
  EXPECT_DOUBLE_EQ(asee::contrast_to_noise_ratio(m, {0, 0, 1, 2}, {2, 0, 2, 2}).cnr, 9.0 / std::sqrt(2.0));
}

TEST(Cnr, Laws) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 255.0);
  Eigen::MatrixXd img(40, 60);
  for (Eigen::Index i = 0; i < img.size(); ++i) img(i) = u(rng);
  img.block(10, 10, 10, 10).array() += 80.0;  // brighter ROI
  const asee::PixelRect roi{10, 10, 10, 10}, bg{30, 5, 20, 30};
  const double c = asee::contrast_to_noise_ratio(img, roi, bg).cnr;
  EXPECT_GT(c, 0.0);
  EXPECT_NEAR(asee::contrast_to_noise_ratio(img, bg, roi).cnr, c, 1e-12);  // swap ROI and background
  const Eigen::MatrixXd scaled = (2.5 * img.array() + 17.0).matrix();     // gain and offset
  EXPECT_NEAR(asee::contrast_to_noise_ratio(scaled, roi, bg).cnr, c, 1e-12);
  const Eigen::MatrixXd inverted = (255.0 - img.array()).matrix();        // flipped contrast
  EXPECT_NEAR(asee::contrast_to_noise_ratio(inverted, roi, bg).cnr, c, 1e-12);
}

TEST(Cnr, BadRectanglesAndZeroVarianceHaveStatus) {
  const std::array<std::uint8_t, 8> img{1, 50, 10, 12, 3, 60, 10, 12};
  EXPECT_EQ(asee::contrast_to_noise_ratio(img.data(), 4, 2, 4, {3, 0, 2, 1}, {0, 0, 1, 1}).status,
            Status::kInvalidArgument);  // ROI leaves the image on the right
  EXPECT_EQ(asee::contrast_to_noise_ratio(img.data(), 4, 2, 4, {0, 0, 1, 1}, {0, -1, 1, 1}).status,
            Status::kInvalidArgument);
  EXPECT_EQ(asee::contrast_to_noise_ratio(img.data(), 4, 2, 4, {0, 0, 0, 1}, {0, 0, 1, 1}).status,
            Status::kInvalidArgument);  // empty ROI
  EXPECT_EQ(asee::contrast_to_noise_ratio(img.data(), 4, 2, 3, {0, 0, 1, 1}, {0, 0, 1, 1}).status,
            Status::kInvalidArgument);  // stride < width
  EXPECT_EQ(asee::contrast_to_noise_ratio<std::uint8_t>(nullptr, 4, 2, 4, {0, 0, 1, 1}, {0, 0, 1, 1}).status,
            Status::kInvalidArgument);
  // Constant ROI and constant background: sigma_roi = sigma_bg = 0.
  EXPECT_EQ(asee::contrast_to_noise_ratio(img.data(), 4, 2, 4, {2, 0, 1, 2}, {3, 0, 1, 2}).status,
            Status::kDegenerate);
  const std::array<float, 4> nan_img{1, 2, kNaN, 4};
  EXPECT_EQ(asee::contrast_to_noise_ratio(nan_img.data(), 2, 2, 2, {0, 0, 1, 2}, {1, 0, 1, 2}).status,
            Status::kNonFiniteInput);
}

// ---- response time ------------------------------------------------------------------------------

TEST(ResponseTime, HandComputedCase) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<double> e{0, 1, 5, 3, 2, 1, 1.5, 1, 1.2};
  // Peak 5 at t = 2; minimum after it 1, first reached at t = 5: 3 s.
  auto r = asee::response_time(t, e);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_DOUBLE_EQ(r.response_time_s, 3.0);
  EXPECT_EQ(r.i_peak, 2u);
  EXPECT_EQ(r.i_valley, 5u);
  EXPECT_DOUBLE_EQ(r.e_peak, 5.0);
  EXPECT_DOUBLE_EQ(r.e_valley, 1.0);
  // Band 1.0 above the minimum: first sample <= 2 after the peak is t = 4.
  asee::ResponseTimeSettings s;
  s.settle_band = 1.0;
  r = asee::response_time(t, e, s);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_DOUBLE_EQ(r.response_time_s, 2.0);
  // A peak threshold above the max: no peak.
  s = {};
  s.min_peak = 6.0;
  EXPECT_EQ(asee::response_time(t, e, s).status, Status::kDegenerate);
}

TEST(ResponseTime, NoValleyAndBadInputHaveStatus) {
  const std::vector<double> t{0, 1, 2, 3};
  EXPECT_EQ(asee::response_time(t, std::vector<double>{0, 1, 2, 3}).status, Status::kDegenerate);  // peak last
  EXPECT_EQ(asee::response_time(t, std::vector<double>{2, 2, 2, 2}).status, Status::kDegenerate);  // flat
  EXPECT_EQ(asee::response_time(t, std::vector<double>{0, 1, 2}).status, Status::kInvalidArgument);
  EXPECT_EQ(asee::response_time(std::vector<double>{0, 2, 1, 3}, std::vector<double>{0, 3, 1, 0}).status,
            Status::kInvalidArgument);  // t not increasing
  EXPECT_EQ(asee::response_time(t, std::vector<double>{0, kNaN, 1, 0}).status, Status::kNonFiniteInput);
  EXPECT_EQ(asee::response_time(std::vector<double>{}, std::vector<double>{}).status, Status::kEmptyInput);
  EXPECT_EQ(asee::response_time(std::vector<double>{0}, std::vector<double>{1}).status, Status::kTooFewSamples);
}

TEST(ResponseTime, SixteenPhases) {
  // 16 steps at t = 10 k [s]; in phase k the error jumps to 10 + k at t = 10 k + 1 and decays
  // linearly to 1 over (1 + k / 4) s, then stays. Response time of phase k: 1 + k / 4 [s]
  // (the decay is sampled at 0.05 s, so it is exact on the grid).
  std::vector<double> t, e, starts;
  const double dt = 0.05;
  for (int k = 0; k < 16; ++k) starts.push_back(10.0 * k);
  for (int i = 0; i < 16 * 200; ++i) {
    const int k = i / 200, j = i % 200;  // phase, sample within the phase
    const int m = 20 + 5 * k;           // decay samples: (1 + k / 4) s / dt
    const double peak = 10.0 + k;
    double ei = 1.0;
    if (j >= 20 && j <= 20 + m) ei = peak - (peak - 1.0) * (j - 20) / m;  // exactly 1 at j = 20 + m
    t.push_back(i * dt);
    e.push_back(ei);
  }
  const auto res = asee::response_times(t, e, starts);
  ASSERT_EQ(res.status, Status::kOk);
  ASSERT_EQ(res.phases.size(), 16u);
  std::vector<double> rts;
  for (int k = 0; k < 16; ++k) {
    ASSERT_EQ(res.phases[k].status, Status::kOk) << "phase " << k;
    EXPECT_NEAR(res.phases[k].response_time_s, 1.0 + k / 4.0, 1e-9) << "phase " << k;
    EXPECT_NEAR(res.phases[k].t_peak, 10.0 * k + 1.0, 1e-9) << "phase " << k;
    rts.push_back(res.phases[k].response_time_s);
  }
  const auto ms = asee::mean_std(rts);  // 1 + k/4, k = 0..15: mean 2.875
  EXPECT_NEAR(ms.mean, 2.875, 1e-9);
  // Phase starts that are not increasing, or none.
  EXPECT_EQ(asee::response_times(t, e, {10.0, 5.0}).status, Status::kInvalidArgument);
  EXPECT_EQ(asee::response_times(t, e, {}).status, Status::kInvalidArgument);
  // A phase that holds no sample.
  const auto gap = asee::response_times(t, e, {0.0, 1000.0});
  ASSERT_EQ(gap.status, Status::kOk);
  EXPECT_EQ(gap.phases[1].status, Status::kTooFewSamples);
}

// ---- mean ± std ---------------------------------------------------------------------------------

TEST(Stats, HandComputedCase) {
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, sample std sqrt(32 / 7).
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  const auto m = asee::mean_std(v);
  ASSERT_EQ(m.status, Status::kOk);
  EXPECT_DOUBLE_EQ(m.mean, 5.0);
  EXPECT_DOUBLE_EQ(m.std, std::sqrt(32.0 / 7.0));
  EXPECT_EQ(m.count, 8u);
  EXPECT_EQ(asee::format_mean_std(m, 2), "5.00 \xC2\xB1 2.14");
  const std::array<float, 2> a{1.0f, 3.0f};
  EXPECT_DOUBLE_EQ(asee::mean_std(a).std, std::sqrt(2.0));
  Eigen::VectorXd ev(3);
  ev << 1, 2, 3;
  EXPECT_DOUBLE_EQ(asee::mean_std(ev).mean, 2.0);
  const double c_array[] = {4.0, 4.0, 4.0};
  EXPECT_DOUBLE_EQ(asee::mean_std(c_array).std, 0.0);  // law: a constant has zero spread
}

TEST(Stats, EdgeCasesHaveStatus) {
  EXPECT_EQ(asee::mean_std(std::vector<double>{}).status, Status::kEmptyInput);
  const auto one = asee::mean_std(std::vector<double>{3.5});
  EXPECT_EQ(one.status, Status::kTooFewSamples);
  EXPECT_DOUBLE_EQ(one.mean, 3.5);
  EXPECT_EQ(asee::mean_std(std::vector<double>{1.0, kNaN}).status, Status::kNonFiniteInput);
  EXPECT_EQ(asee::format_mean_std(asee::mean_std(std::vector<double>{})), "n/a (empty_input)");
}

}  // namespace
