// SPDX-License-Identifier: MIT
// Park–Martin eye-in-hand calibration, AX = XB (the paper's Sec. II-B, Task 1: twenty flange poses
// from forward kinematics paired with checkerboard poses seen by the camera; its ref. [21]:
// F. C. Park, B. J. Martin, "Robot sensor calibration: solving AX = XB on the Euclidean group",
// IEEE Trans. Robot. Autom. 10(5), 1994).
//
// Frames: a_T_b maps points from frame b into frame a. Inputs per pose i: base_T_flange[i] (forward
// kinematics) and cam_T_target[i] (the checkerboard seen by the camera). Output: flange_T_cam = X.
// Eye-in-hand: base_T_flange[i] * X * cam_T_target[i] = base_T_target is the same for every i, so
// for two poses i, j the relative motions
//   A = base_T_flange[j]^-1 * base_T_flange[i]   (flange_j_T_flange_i)
//   B = cam_T_target[j] * cam_T_target[i]^-1      (cam_j_T_cam_i)
// satisfy A X = X B. The pairs (i, j) are all i < j (default, as OpenCV's CALIB_HAND_EYE_PARK) or
// consecutive j = i + 1 (HandEyePairing::kConsecutive).
//
// Rotation: alpha = log(R_A), beta = log(R_B) [rad] satisfy alpha = R_X beta; with M = sum beta alpha^T,
// R_X = (M^T M)^{-1/2} M^T. It is computed as the Kabsch / polar factor of M^T by SVD (M^T = U S V^T,
// R_X = U diag(1, 1, det(U V^T)) V^T), which equals (M^T M)^{-1/2} M^T whenever M is non-singular
// with det > 0, and stays a proper rotation when the axes span only 2 dimensions.
// Translation: least squares of the stacked (R_A - I) t_X = R_X t_B - t_A [m] (SVD solve).
// Residuals: RMS over the relative motions of the rotation angle of (A X)^-1 (X B) [rad] and of
// |t(A X) - t(X B)| [m].
// Degenerate input returns a status, not an answer: fewer than 3 poses (kTooFewSamples), rotation
// angles all ~0, or motion rotation axes spanning fewer than 2 dimensions (kDegenerate).
// Offline code: allocates; never throws; never returns NaN with kOk.
#pragma once

#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace asee {

/// Which pose pairs (i, j) become relative motions A X = X B.
enum class HandEyePairing : std::uint8_t {
  kAllPairs,     ///< every i < j: n (n - 1) / 2 motions (as OpenCV's Park-Martin)
  kConsecutive,  ///< j = i + 1: n - 1 motions
};

/// Settings of solve_hand_eye_park_martin(). All public; defaults suit a 20-pose calibration.
struct HandEyeSettings {
  HandEyePairing pairing = HandEyePairing::kAllPairs;
  /// A relative motion rotating less than this [rad] has no usable axis; it still enters the least
  /// squares but not the degeneracy check. If no motion rotates more, the input is degenerate.
  double min_motion_angle = 0.01;
  /// The motion axes must spread at least this much [rad] (0.035 rad ~ 2 deg); see
  /// HandEyeResult::axis_spread_rad.
  double min_axis_spread = 0.035;
  /// Inputs must be rigid: |R^T R - I| entries and |det R - 1| below this, last row 0 0 0 1 [-].
  double rigid_tolerance = 1e-6;
};

/// Result of solve_hand_eye_park_martin(). Use flange_T_cam only when status == kOk.
struct HandEyeResult {
  Status status = Status::kNotInitialized;
  std::string message;                                              ///< what went wrong ("" when ok)
  Eigen::Isometry3d flange_T_cam = Eigen::Isometry3d::Identity();  ///< X: camera in flange [m]
  double rotation_residual_rad = 0.0;    ///< RMS angle of (A X)^-1 (X B) over the motions [rad]
  double translation_residual_m = 0.0;   ///< RMS |t(A X) - t(X B)| over the motions [m]
  std::size_t poses = 0;                 ///< pose pairs given
  std::size_t motions = 0;               ///< relative motions (A, B) used
  /// Spread of the motion rotation axes [rad]: 2 atan(sqrt(l2 / l1)) with l1 >= l2 >= l3 the
  /// eigenvalues of sum alpha alpha^T over the rotation vectors alpha = log R_A of the motions
  /// rotating more than min_motion_angle (so each axis is weighted by its angle^2, and axes of
  /// near-zero rotations, which are mostly noise, hardly count). For two motions of equal angle it
  /// is the angle between their axes; 0 when all axes are parallel.
  double axis_spread_rad = 0.0;
};

/// Checks that T is a finite rigid transform: R orthonormal within tol (|R^T R - I| entries and
/// |det R - 1|) and last row 0 0 0 1 (within tol). Returns kOk, kNonFiniteInput or kInvalidArgument;
/// on failure *what (if given) says which ("R not orthonormal within 1e-06", "last row not 0 0 0 1").
inline Status check_rigid_transform(const Eigen::Matrix4d& T, double tol = 1e-6, std::string* what = nullptr) {
  auto fail = [what](Status s, const char* msg) {
    if (what != nullptr) *what = msg;
    return s;
  };
  if (!T.allFinite()) return fail(Status::kNonFiniteInput, "matrix has a non-finite entry");
  const Eigen::RowVector4d last = T.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol) {
    return fail(Status::kInvalidArgument, "last row not 0 0 0 1");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > tol || std::abs(R.determinant() - 1.0) > tol) {
    if (what != nullptr) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "R not orthonormal within %g", tol);
      *what = buf;
    }
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

/// Rotation vector (axis * angle) of a rotation matrix [rad], angle in [0, pi].
inline Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  return aa.angle() * aa.axis();
}

/// Angle of the rotation taking R1 to R2, |log(R1^T R2)| [rad] in [0, pi].
inline double rotation_angle_between(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2) {
  return Eigen::AngleAxisd(Eigen::Quaterniond(R1.transpose() * R2).normalized()).angle();
}

/// Park–Martin AX = XB, eye-in-hand (paper Sec. II-B). base_T_flange[i] and cam_T_target[i] are the
/// i-th pose pair ([m] translations); returns flange_T_cam and the residuals. Statuses:
/// kInvalidArgument (size mismatch, non-rigid input, bad settings), kNonFiniteInput,
/// kTooFewSamples (fewer than 3 poses), kDegenerate (no rotation, parallel axes, rank-deficient).
inline HandEyeResult solve_hand_eye_park_martin(const std::vector<Eigen::Isometry3d>& base_T_flange,
                                                const std::vector<Eigen::Isometry3d>& cam_T_target,
                                                const HandEyeSettings& settings = {}) {
  HandEyeResult res;
  res.poses = base_T_flange.size();
  auto fail = [&res](Status s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.flange_T_cam = Eigen::Isometry3d::Identity();
    return res;
  };
  if (base_T_flange.size() != cam_T_target.size()) {
    return fail(Status::kInvalidArgument, "base_T_flange has " + std::to_string(base_T_flange.size()) +
                                              " poses but cam_T_target has " + std::to_string(cam_T_target.size()));
  }
  if (!(settings.min_motion_angle >= 0.0) || !(settings.min_axis_spread >= 0.0) ||
      !(settings.rigid_tolerance > 0.0)) {
    return fail(Status::kInvalidArgument, "settings: angles must be >= 0 and rigid_tolerance > 0");
  }
  const std::size_t n = base_T_flange.size();
  if (n < 3) {
    return fail(Status::kTooFewSamples, "fewer than 3 poses (" + std::to_string(n) + " given)");
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::string what;
    Status s = check_rigid_transform(base_T_flange[i].matrix(), settings.rigid_tolerance, &what);
    if (!ok(s)) return fail(s, "base_T_flange[" + std::to_string(i) + "]: " + what);
    s = check_rigid_transform(cam_T_target[i].matrix(), settings.rigid_tolerance, &what);
    if (!ok(s)) return fail(s, "cam_T_target[" + std::to_string(i) + "]: " + what);
  }

  // Relative motions A_k = flange_j_T_flange_i, B_k = cam_j_T_cam_i.
  std::vector<Eigen::Isometry3d> A, B;
  const std::size_t cap = settings.pairing == HandEyePairing::kAllPairs ? n * (n - 1) / 2 : n - 1;
  A.reserve(cap);
  B.reserve(cap);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j_end = settings.pairing == HandEyePairing::kAllPairs ? n : std::min(n, i + 2);
    for (std::size_t j = i + 1; j < j_end; ++j) {
      A.push_back(base_T_flange[j].inverse(Eigen::Isometry) * base_T_flange[i]);
      B.push_back(cam_T_target[j] * cam_T_target[i].inverse(Eigen::Isometry));
    }
  }
  const std::size_t K = A.size();
  res.motions = K;

  // Rotation: M = sum beta alpha^T; degeneracy from the spread of the motion axes.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  std::size_t rotating = 0;
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Vector3d alpha = rotation_log(A[k].linear());
    const Eigen::Vector3d beta = rotation_log(B[k].linear());
    M += beta * alpha.transpose();
    if (alpha.norm() > settings.min_motion_angle) {
      S += alpha * alpha.transpose();  // weighted by angle^2: near-zero rotations have noise for axes
      ++rotating;
    }
  }
  if (rotating == 0) {
    return fail(Status::kDegenerate, "rotation angles all ~0: no relative motion rotates more than " +
                                         std::to_string(settings.min_motion_angle) + " rad");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);  // ascending eigenvalues
  const double l1 = es.eigenvalues()(2), l2 = std::max(0.0, es.eigenvalues()(1));
  res.axis_spread_rad = 2.0 * std::atan(std::sqrt(l2 / l1));
  if (!(res.axis_spread_rad >= settings.min_axis_spread)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "motion rotation axes span fewer than 2 dimensions (axis spread %.3g deg < %.3g deg): "
                  "rotate about at least two non-parallel axes",
                  res.axis_spread_rad * kDegPerRad<double>, settings.min_axis_spread * kDegPerRad<double>);
    return fail(Status::kDegenerate, buf);
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd_m(M.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd_m.matrixU() * svd_m.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R_X = svd_m.matrixU() * D * svd_m.matrixV().transpose();

  // Translation: (R_A - I) t_X = R_X t_B - t_A, stacked over the motions.
  Eigen::MatrixXd C(3 * K, 3);
  Eigen::VectorXd d(3 * K);
  for (std::size_t k = 0; k < K; ++k) {
    C.middleRows<3>(3 * k) = A[k].linear() - Eigen::Matrix3d::Identity();
    d.segment<3>(3 * k) = R_X * B[k].translation() - A[k].translation();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd_c(C, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d sv = svd_c.singularValues();
  if (!(sv(2) > 1e-9 * sv(0))) {
    return fail(Status::kDegenerate, "translation system (R_A - I) t_X = R_X t_B - t_A is rank-deficient");
  }
  const Eigen::Vector3d t_X = svd_c.solve(d);

  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_X;
  X.translation() = t_X;

  double sum_r = 0.0, sum_t = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Isometry3d AX = A[k] * X;
    const Eigen::Isometry3d XB = X * B[k];
    const double er = rotation_angle_between(AX.linear(), XB.linear());
    const double et = (AX.translation() - XB.translation()).norm();
    sum_r += er * er;
    sum_t += et * et;
  }
  res.rotation_residual_rad = std::sqrt(sum_r / static_cast<double>(K));
  res.translation_residual_m = std::sqrt(sum_t / static_cast<double>(K));
  if (!X.matrix().allFinite() || !std::isfinite(res.rotation_residual_rad) ||
      !std::isfinite(res.translation_residual_m)) {
    return fail(Status::kDegenerate, "solution is not finite");
  }
  res.flange_T_cam = X;
  res.status = Status::kOk;
  res.message.clear();
  return res;
}

}  // namespace asee
