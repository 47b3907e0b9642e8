// SPDX-License-Identifier: MIT
// Park–Martin AX = XB (paper Sec. II-B): exact recovery, degenerate input, noise consistent with
// a bound derived from the noise level and the motion geometry.
#include <asee/calib/hand_eye.hpp>
#include <gtest/gtest.h>

#include "calib/hand_eye_fixture.hpp"

#include <cmath>
#include <limits>

namespace {

using asee::HandEyePairing;
using asee::HandEyeSettings;
using asee::Status;
using asee_test::make_hand_eye_case;

double max_abs_diff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(HandEye, RecoversKnownXWithoutNoise) {
  for (HandEyePairing pairing : {HandEyePairing::kAllPairs, HandEyePairing::kConsecutive}) {
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
      for (std::size_t n : {3u, 5u, 20u}) {
        const auto c = make_hand_eye_case(seed, n);
        HandEyeSettings s;
        s.pairing = pairing;
        const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target, s);
        ASSERT_EQ(r.status, Status::kOk) << "seed " << seed << " n " << n << ": " << r.message;
        EXPECT_LT(max_abs_diff(r.flange_T_cam, c.flange_T_cam), 1e-9)
            << "seed " << seed << " n " << n << "\n" << r.flange_T_cam.matrix();
        EXPECT_LT(r.rotation_residual_rad, 1e-9) << "seed " << seed;
        EXPECT_LT(r.translation_residual_m, 1e-9) << "seed " << seed;
        EXPECT_EQ(r.poses, n);
        EXPECT_EQ(r.motions, pairing == HandEyePairing::kAllPairs ? n * (n - 1) / 2 : n - 1);
      }
    }
  }
}

TEST(HandEye, ResultSatisfiesAXEqualsXBLaw) {
  // Law: for any two poses, A X = X B with the recovered X.
  const auto c = make_hand_eye_case(42, 12);
  const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const Eigen::Isometry3d& X = r.flange_T_cam;
  for (std::size_t i = 0; i < 12; ++i) {
    for (std::size_t j = 0; j < 12; ++j) {
      const Eigen::Isometry3d A = c.base_T_flange[j].inverse() * c.base_T_flange[i];
      const Eigen::Isometry3d B = c.cam_T_target[j] * c.cam_T_target[i].inverse();
      EXPECT_LT(max_abs_diff(A * X, X * B), 1e-9) << i << ", " << j;
    }
  }
}

TEST(HandEye, FewerThanThreePosesIsAnError) {
  const auto c = make_hand_eye_case(3, 3);
  for (std::size_t n = 0; n < 3; ++n) {
    std::vector<Eigen::Isometry3d> F(c.base_T_flange.begin(), c.base_T_flange.begin() + static_cast<long>(n));
    std::vector<Eigen::Isometry3d> C(c.cam_T_target.begin(), c.cam_T_target.begin() + static_cast<long>(n));
    const auto r = asee::solve_hand_eye_park_martin(F, C);
    EXPECT_EQ(r.status, Status::kTooFewSamples) << n;
    EXPECT_NE(r.message.find("fewer than 3 poses"), std::string::npos) << r.message;
    EXPECT_TRUE(r.flange_T_cam.matrix().isIdentity());
  }
}

TEST(HandEye, SizeMismatchIsInvalid) {
  auto c = make_hand_eye_case(4, 5);
  c.cam_T_target.pop_back();
  const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target);
  EXPECT_EQ(r.status, Status::kInvalidArgument);
}

TEST(HandEye, ParallelRotationAxesAreDegenerate) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto c = asee_test::make_parallel_axes_case(seed, 20);
    for (HandEyePairing p : {HandEyePairing::kAllPairs, HandEyePairing::kConsecutive}) {
      HandEyeSettings s;
      s.pairing = p;
      const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target, s);
      EXPECT_EQ(r.status, Status::kDegenerate) << "seed " << seed;
      EXPECT_NE(r.message.find("axes"), std::string::npos) << r.message;
      EXPECT_LT(r.axis_spread_rad, 1e-6);
    }
  }
}

TEST(HandEye, ParallelAxesStayDegenerateUnderNoise) {
  // Noise of 1e-3 rad (camera and kinematics) tilts the axes of ~1 rad motions by ~1e-3 rad (0.06 deg), far below the
  // 2 deg spread required: still an error, not a wrong answer.
  std::mt19937 rng(9);
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    auto c = asee_test::make_parallel_axes_case(seed, 20);
    for (auto& C : c.cam_T_target) C = asee_test::random_perturbation(rng, 1e-3, 1e-3) * C;
    // The spread is measured on the flange motions: perturb the kinematics too.
    for (auto& F : c.base_T_flange) F = F * asee_test::random_perturbation(rng, 1e-3, 1e-3);
    const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target);
    EXPECT_EQ(r.status, Status::kDegenerate) << "seed " << seed << " spread " << r.axis_spread_rad;
  }
}

TEST(HandEye, NoRotationIsDegenerate) {
  auto c = make_hand_eye_case(5, 6);
  for (std::size_t i = 0; i < 6; ++i) {  // pure translations of the flange
    c.base_T_flange[i].linear() = c.base_T_flange[0].linear();
    c.cam_T_target[i] = c.flange_T_cam.inverse() * c.base_T_flange[i].inverse() * c.base_T_target;
  }
  const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("rotation angles all ~0"), std::string::npos) << r.message;
}

TEST(HandEye, TwoNonParallelMotionsSuffice) {
  // Three poses give two independent motions: the axes span 2 dimensions, enough for R_X and t_X.
  const auto c = make_hand_eye_case(6, 3);
  HandEyeSettings s;
  s.pairing = HandEyePairing::kConsecutive;
  const auto r = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target, s);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_LT(max_abs_diff(r.flange_T_cam, c.flange_T_cam), 1e-9);
}

TEST(HandEye, NonRigidAndNonFiniteInputAreRejected) {
  auto c = make_hand_eye_case(7, 5);
  auto bad = c;
  bad.base_T_flange[2].linear() *= 1.01;  // scaled: not orthonormal
  auto r = asee::solve_hand_eye_park_martin(bad.base_T_flange, bad.cam_T_target);
  EXPECT_EQ(r.status, Status::kInvalidArgument);
  EXPECT_EQ(r.message, "base_T_flange[2]: R not orthonormal within 1e-06");
  bad = c;
  bad.cam_T_target[4].matrix()(3, 0) = 0.5;
  r = asee::solve_hand_eye_park_martin(bad.base_T_flange, bad.cam_T_target);
  EXPECT_EQ(r.status, Status::kInvalidArgument);
  EXPECT_EQ(r.message, "cam_T_target[4]: last row not 0 0 0 1");
  bad = c;
  bad.cam_T_target[1].translation().x() = std::numeric_limits<double>::quiet_NaN();
  r = asee::solve_hand_eye_park_martin(bad.base_T_flange, bad.cam_T_target);
  EXPECT_EQ(r.status, Status::kNonFiniteInput);
  Eigen::Isometry3d mirror = Eigen::Isometry3d::Identity();
  mirror.linear().diagonal() << 1, 1, -1;  // orthonormal but det = -1
  bad = c;
  bad.base_T_flange[0] = mirror;
  r = asee::solve_hand_eye_park_martin(bad.base_T_flange, bad.cam_T_target);
  EXPECT_EQ(r.status, Status::kInvalidArgument);
}

// Noise: cam_T_target[i] <- exp([w_i]x), v_i) * cam_T_target[i], w_i ~ N(0, sigma_r^2 I3) [rad],
// v_i ~ N(0, sigma_t^2 I3) [m]; consecutive motions k = (i, i+1).
// Rotation. Park–Martin solves min_R sum |alpha_k - R beta_k|^2. R_B = C_j C_i^-1 is perturbed by
// w_j - R_B w_i: per-axis std sqrt(2) sigma_r on beta_k. Linearizing R = exp([dphi]x) R_X, the
// Gauss–Markov covariance is 2 sigma_r^2 H^-1 with H = sum_k (|alpha_k|^2 I - alpha_k alpha_k^T).
// Neighbouring motions share one pose (correlation <= 1/2 between neighbours only), which at most
// doubles the variance (spectral norm of that correlation matrix <= 2). So each axis of dphi has
// std <= s_r = 2 sigma_r sqrt(lambda_max(H^-1)) ~ 2 sigma_r / (theta sqrt(N - 1)), and |dphi| (a
// 3-D Gaussian norm) stays below 5 s_r except with probability < 2e-5 (chi^2_3 > 25).
// Translation. d_k = R_X t_B - t_A is perturbed by R_X (w_j x t_B + v_j - R_B v_i): per-axis std <=
// sigma_d = sqrt(2 sigma_t^2 + sigma_r^2 |t_B|_max^2); with the same factor 2 for shared poses,
// each axis of dt has std <= s_t = 2 sigma_d / sigma_min(C), C the stacked (R_A - I). The rotation
// error adds dphi x (R_X t_B) to d, i.e. at most |dphi| sqrt(sum_k |t_B,k|^2) / sigma_min(C).
// Bound: |dt| <= 5 s_t + |dphi| sqrt(sum |t_B|^2) / sigma_min(C).
// Both bounds scale as sigma / sqrt(N) through H and C; nothing here is tuned to the data.
TEST(HandEye, NoiseGivesErrorsWithinTheDerivedBound) {
  const double sigma_r = 1e-3, sigma_t = 1e-3;  // [rad], [m]
  for (std::size_t n : {10u, 20u, 60u}) {
    for (std::uint32_t seed = 100; seed < 120; ++seed) {
      const auto clean = make_hand_eye_case(seed, n);
      const auto noisy = make_hand_eye_case(seed, n, sigma_r, sigma_t);
      HandEyeSettings s;
      s.pairing = HandEyePairing::kConsecutive;
      const auto r = asee::solve_hand_eye_park_martin(noisy.base_T_flange, noisy.cam_T_target, s);
      ASSERT_EQ(r.status, Status::kOk) << "seed " << seed << ": " << r.message;

      // Geometry of the noise-free motions.
      const Eigen::Matrix3d R_X = clean.flange_T_cam.linear();
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
      Eigen::MatrixXd C(3 * (n - 1), 3);
      double tb_max = 0.0, tb_sq_sum = 0.0;
      for (std::size_t i = 0; i + 1 < n; ++i) {
        const Eigen::Isometry3d A = clean.base_T_flange[i + 1].inverse() * clean.base_T_flange[i];
        const Eigen::Isometry3d B = clean.cam_T_target[i + 1] * clean.cam_T_target[i].inverse();
        const Eigen::Vector3d alpha = asee::rotation_log(A.linear());
        H += alpha.squaredNorm() * Eigen::Matrix3d::Identity() - alpha * alpha.transpose();
        C.middleRows<3>(3 * i) = A.linear() - Eigen::Matrix3d::Identity();
        tb_max = std::max(tb_max, B.translation().norm());
        tb_sq_sum += B.translation().squaredNorm();
      }
      (void)R_X;
      const double lambda_max_Hinv = 1.0 / Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(H).eigenvalues()(0);
      const double sigma_min_C = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues()(2);
      const double s_r = 2.0 * sigma_r * std::sqrt(lambda_max_Hinv);
      const double sigma_d = std::sqrt(2.0 * sigma_t * sigma_t + sigma_r * sigma_r * tb_max * tb_max);
      const double s_t = 2.0 * sigma_d / sigma_min_C;

      const double err_r = asee::rotation_angle_between(r.flange_T_cam.linear(), clean.flange_T_cam.linear());
      const double err_t = (r.flange_T_cam.translation() - clean.flange_T_cam.translation()).norm();
      const double bound_r = 5.0 * s_r;
      const double bound_t = 5.0 * s_t + err_r * std::sqrt(tb_sq_sum) / sigma_min_C;
      EXPECT_LT(err_r, bound_r) << "n " << n << " seed " << seed;
      EXPECT_LT(err_t, bound_t) << "n " << n << " seed " << seed;
      // The residual is the noise of R_B: per motion sqrt(2) sigma_r per axis, RMS sqrt(6) sigma_r.
      // Its RMS over 3 (n - 1) components, 3 of them fitted, has relative std ~ 1 / sqrt(2 * 3 (n - 1))
      // (<= 0.14 for n >= 10); allow 4 of those.
      const double expected_res = std::sqrt(6.0) * sigma_r;
      const double rel = 4.0 / std::sqrt(6.0 * static_cast<double>(n - 1));
      EXPECT_NEAR(r.rotation_residual_rad / expected_res, 1.0, rel) << "n " << n << " seed " << seed;
      if (seed == 100) {
        std::printf("n %zu: err_r %.3g rad (bound %.3g), err_t %.3g m (bound %.3g), residual %.3g rad\n", n, err_r,
                    bound_r, err_t, bound_t, r.rotation_residual_rad);
      }
    }
  }
}

TEST(HandEye, CheckRigidTransform) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  EXPECT_EQ(asee::check_rigid_transform(T), Status::kOk);
  T(0, 1) = 1e-5;
  std::string what;
  EXPECT_EQ(asee::check_rigid_transform(T, 1e-6, &what), Status::kInvalidArgument);
  EXPECT_EQ(what, "R not orthonormal within 1e-06");
  T = Eigen::Matrix4d::Identity();
  T(3, 3) = 2.0;
  EXPECT_EQ(asee::check_rigid_transform(T, 1e-6, &what), Status::kInvalidArgument);
  EXPECT_EQ(what, "last row not 0 0 0 1");
}

}  // namespace
