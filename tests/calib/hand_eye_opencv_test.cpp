// SPDX-License-Identifier: MIT
// Oracle test: asee's Park–Martin against OpenCV's cv::calibrateHandEye(CALIB_HAND_EYE_PARK) on the
// same input. OpenCV uses all pairs i < j, as HandEyePairing::kAllPairs does, so the two agree to
// rounding, with and without noise. Built only when OpenCV (core, calib3d) is found.
#include <asee/calib/hand_eye.hpp>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "calib/hand_eye_fixture.hpp"

namespace {

Eigen::Isometry3d opencv_park(const asee_test::HandEyeCase& c) {
  std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
  auto to_cv = [](const Eigen::Isometry3d& T, std::vector<cv::Mat>& R, std::vector<cv::Mat>& t) {
    cv::Mat r(3, 3, CV_64F), v(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r.at<double>(i, j) = T.linear()(i, j);
      v.at<double>(i, 0) = T.translation()(i);
    }
    R.push_back(r);
    t.push_back(v);
  };
  for (std::size_t i = 0; i < c.base_T_flange.size(); ++i) {
    to_cv(c.base_T_flange[i], R_g2b, t_g2b);  // gripper2base = base_T_flange
    to_cv(c.cam_T_target[i], R_t2c, t_t2c);   // target2cam = cam_T_target
  }
  cv::Mat R, t;
  cv::calibrateHandEye(R_g2b, t_g2b, R_t2c, t_t2c, R, t, cv::CALIB_HAND_EYE_PARK);  // cam2gripper
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = R.at<double>(i, j);
    X.translation()(i) = t.at<double>(i, 0);
  }
  return X;
}

TEST(HandEyeOpenCv, AgreesWithCalibrateHandEyePark) {
  for (double sigma : {0.0, 1e-3, 5e-3}) {
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
      for (std::size_t n : {3u, 8u, 20u}) {
        const auto c = asee_test::make_hand_eye_case(seed, n, sigma, sigma);
        const auto ours = asee::solve_hand_eye_park_martin(c.base_T_flange, c.cam_T_target);
        ASSERT_EQ(ours.status, asee::Status::kOk) << ours.message;
        const Eigen::Isometry3d theirs = opencv_park(c);
        EXPECT_LT((ours.flange_T_cam.matrix() - theirs.matrix()).cwiseAbs().maxCoeff(), 1e-9)
            << "sigma " << sigma << " seed " << seed << " n " << n << "\nasee:\n"
            << ours.flange_T_cam.matrix() << "\nopencv:\n"
            << theirs.matrix();
        if (sigma == 0.0) {
          EXPECT_LT((theirs.matrix() - c.flange_T_cam.matrix()).cwiseAbs().maxCoeff(), 1e-9);
        }
      }
    }
  }
}

}  // namespace
