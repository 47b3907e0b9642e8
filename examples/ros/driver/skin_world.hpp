// SPDX-License-Identifier: MIT
// The integration test's world: a kinematic arm (the robot told, the library's kinematics, the
// probe tip at the flange as asee_control_node's default flange_T_probe) whose joints follow the
// commanded joint velocities exactly, and a flat skin fixed in the base frame, tilted under the
// probe at the start and `gap` [m] beyond its tip along the skin normal. The skin pushes back as
// a linear spring, F = k δ for a tip δ [m] inside it (soft tissue: k ~ 1 kN/m, 3.5 N at 3.5 mm).
// The clouds are rendered from the probe's pose at each frame's capture: a normal the probe has
// turned onto reads as zero tilt, as it would on a real rig.
#pragma once

#include "support/rig_scenes.hpp"

#include <asee/robot/robot_model.hpp>
#include <asee/robot/serial_kinematics.hpp>

#include <Eigen/Geometry>

namespace asee_ros_test {

class SkinWorld {
 public:
  using Vector7 = Eigen::Matrix<double, 7, 1>;

  /// n_probe0: the skin normal in the probe frame at q0 (into the body, z > 0).
  SkinWorld(const asee::RobotModel& robot, const Vector7& q0, const Eigen::Vector3d& n_probe0, double gap,
            double stiffness)
      : kin_(robot.kinematics), k_(stiffness) {
    const Eigen::Isometry3d T0 = pose(q0);
    n_base_ = (T0.linear() * n_probe0).normalized();
    p_skin_ = T0.translation() + gap * n_base_;
  }

  /// base_T_probe at q.
  Eigen::Isometry3d pose(const Vector7& q) const {
    Eigen::Isometry3d T;
    kin_.forward(q, T);
    return T;
  }
  /// The skin normal in the probe frame at q (the truth the perception node should find).
  Eigen::Vector3d normal_probe(const Vector7& q) const { return pose(q).linear().transpose() * n_base_; }
  /// Signed distance from the tip to the skin along the normal [m]: > 0 in the air.
  double gap(const Vector7& q) const { return n_base_.dot(p_skin_ - pose(q).translation()); }
  /// Contact force along the skin normal [N], >= 0. The sensor reads its part along probe z.
  double force(const Vector7& q) const { return gap(q) < 0 ? -k_ * gap(q) : 0.0; }
  double force_z(const Vector7& q) const { return force(q) * normal_probe(q).z(); }
  /// Angle between probe z and the skin normal [rad].
  double tilt(const Vector7& q) const {
    const Eigen::Vector3d n = normal_probe(q);
    return std::atan2(n.head<2>().norm(), n.z());
  }

  /// Both D405 clouds of the skin as the probe at q sees it.
  void render(const Vector7& q, std::uint64_t seed, int width, int height, asee::OrganizedCloud& c1,
              asee::OrganizedCloud& c2) const {
    asee::sim::Scene scene;
    asee::test::add_plane_under_tip(scene, normal_probe(q), gap(q));
    asee::test::render_pair(scene, c1, c2, seed, width, height);
  }

 private:
  asee::SerialKinematics<double> kin_;
  double k_;
  Eigen::Vector3d n_base_, p_skin_;
};

}  // namespace asee_ros_test
