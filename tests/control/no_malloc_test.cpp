// SPDX-License-Identifier: MIT
// Real-time hygiene: the per-cycle calls make no heap allocation. Eigen's runtime check
// (EIGEN_RUNTIME_NO_MALLOC) asserts on any Eigen allocation while it is disallowed; the test
// binary is built without NDEBUG (tests/CMakeLists.txt) so the assertion is live, and with
// EIGEN_RUNTIME_NO_MALLOC on every translation unit so all inline Eigen code agrees (ODR).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#ifdef NDEBUG
#undef NDEBUG
#endif

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "asee/control/command_shaper.hpp"
#include "asee/control/joint_space_shaper.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/control/pseudoinverse.hpp"
#include "asee/core/constants.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;

using asee_test::NoMallocScope;

// The check itself works: a dynamic matrix inside the scope aborts.
TEST(NoMallocDeathTest, TheCheckIsLive) {
  ::testing::FLAGS_gtest_death_test_style = "threadsafe";
  EXPECT_DEATH(
      {
        NoMallocScope guard;
        Eigen::MatrixXd m(20, 20);
        m.setZero();
      },
      "heap allocation is forbidden");
}

template <class S>
void run_cycles() {
  using V3 = Eigen::Matrix<S, 3, 1>;
  using V6 = Eigen::Matrix<S, 6, 1>;
  using V7 = Eigen::Matrix<S, 7, 1>;
  // Everything constructed before the scope.
  asee::ProbeController<S> ctrl;
  asee::ControlInput<S> in;
  asee::ControlOutput<S> out;
  asee::CartesianCommandShaper<S> shaper;
  asee::NormalMovingAverage<S> avg;
  asee::OrientationLaw<S> orient;
  asee::ForceLaw<S> force;
  asee::SerialKinematics<S> kin(asee::franka_kinematics());
  const S pi = asee::kPi<S>;
  in.q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  in.normal_valid = true;
  in.near_dz = S(0.2);
  in.dt = S(1) / S(30);
  in.joystick = {S(0.3), S(-0.2), S(0.5)};
  V6 cmd;
  V3 filt = V3::Zero();
  Eigen::Matrix<S, 2, 1> w;
  S vz = 0;
  Eigen::Matrix<S, 6, 7> J;
  Eigen::Matrix<S, 7, 6> Jp;
  Eigen::Transform<S, 3, Eigen::Isometry> T;
  asee::JointSpaceShaper<S> jshaper;
  asee::JointShaperOutput jout;
  {
    NoMallocScope guard;
    for (int k = 0; k < 300; ++k) {
      in.now = S(k) / S(30);
      in.normal_time = in.now;
      in.normal_probe = V3(S(0.1) * std::sin(S(k) * S(0.1)), S(0.05), S(1));
      in.force_z = S(k % 50 == 0 ? 11 : 3);
      in.force_time = k % 70 == 0 ? in.now - S(1) : in.now;
      if (k == 150) in.q = V7::Zero();  // near-singular branch
      ASSERT_TRUE(ctrl.update(in, out) != Status::kInvalidArgument);
      shaper.set_target(out.tip_twist_base);
      for (int t = 0; t < 33; ++t) shaper.step(cmd);
      jshaper.set_target_tip_twist(out.tip_twist_base);
      for (int t = 0; t < 33; ++t) jshaper.step(in.q, jout);
      // The building blocks, one by one.
      avg.push(in.normal_probe, filt);
      orient.update(filt, in.dt, w);
      force.update(in.near_dz, in.force_z, vz);
      kin.jacobian(in.q, J, T);
      asee::pseudoinverse(J, Jp);
      asee::damped_pseudoinverse(J, Jp);
      const V6 vs = asee::body_to_space(T, out.twist_body);
      const V6 vb = asee::space_to_body(T, vs);
      const asee::Matrix6<S> ad = asee::adjoint(T);
      ASSERT_TRUE((ad * vb).allFinite());
    }
  }
  EXPECT_TRUE(out.qdot.allFinite());
}

TEST(NoMalloc, PerCycleCallsDouble) { run_cycles<double>(); }
TEST(NoMalloc, PerCycleCallsFloat) { run_cycles<float>(); }

}  // namespace
