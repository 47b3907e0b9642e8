// SPDX-License-Identifier: MIT
// The A-SEE 2.0 rig's transforms as published with the authors' code (MXHsj/asee2,
// asee2_core/constants.py): defaults for the perception stages and the simulated rig.
// a_T_b maps points from frame b into frame a [m].
#pragma once

#include <Eigen/Geometry>

namespace asee::asee2 {

/// Camera 2 in camera 1: a pure 0.12544 m shift along y (Sec. II-B, "F_cam2^cam1").
template <class S = float>
Eigen::Transform<S, 3, Eigen::Isometry> cam1_T_cam2() {
  Eigen::Transform<S, 3, Eigen::Isometry> T = Eigen::Transform<S, 3, Eigen::Isometry>::Identity();
  T.translation() = Eigen::Matrix<S, 3, 1>(S(0), S(0.12544), S(0));
  return T;
}

/// Probe tip frame in camera 1 (z along the probe axis, tip about 0.179 m in front of cam1).
template <class S = float>
Eigen::Transform<S, 3, Eigen::Isometry> cam1_T_probe() {
  Eigen::Matrix<double, 4, 4> M;
  M << -0.9997596514674911, 0.01895868516356237, -0.011009430251793509, 0.003494285383665675,  //
      -0.019020413904005103, -0.9998038049115955, 0.005529515278539474, 0.04646526225586623,   //
      -0.010902437916377784, 0.005737590187891416, 0.9999241055731759, 0.17898964143239388,    //
      0, 0, 0, 1;
  // Re-orthonormalize the published rotation (it is orthonormal to ~1e-8).
  Eigen::Transform<double, 3, Eigen::Isometry> T;
  T.setIdentity();
  T.linear() = Eigen::Quaterniond(Eigen::Matrix3d(M.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T.template cast<S>();
}

/// Probe tip in the Panda flange: 0.224 m along the flange z axis.
template <class S = float>
Eigen::Transform<S, 3, Eigen::Isometry> flange_T_probe() {
  Eigen::Transform<S, 3, Eigen::Isometry> T = Eigen::Transform<S, 3, Eigen::Isometry>::Identity();
  T.translation() = Eigen::Matrix<S, 3, 1>(S(0), S(0), S(0.224));
  return T;
}

}  // namespace asee::asee2
