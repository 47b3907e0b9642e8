// SPDX-License-Identifier: MIT
// Pipeline: one call per camera frame pair turns the two clouds, the tip force, the joystick
// and the joint positions into a safe robot command, with every stage visible. It composes the
// perception chain (Sec. II-C), the control laws (eqs. 2-7, ProbeController) and the workflow
// of Sec. II-E. Both halves are template parameters; their settings are public members.
// Nothing is allocated per frame once the buffers have grown to the frame size.
#pragma once

#include "asee/control/probe_controller.hpp"
#include "asee/pipeline/perception_pipeline.hpp"
#include "asee/pipeline/workflow.hpp"

#include <chrono>

namespace asee {

/// Per-frame inputs besides the two clouds. Times are on one clock [s].
struct FrameInput {
  double cam1_stamp = 0.0;  ///< capture time of camera 1's frame [s] (NaN if the camera dropped)
  double cam2_stamp = 0.0;  ///< capture time of camera 2's frame [s]
  double force_z = 0.0;     ///< measured tip force along probe z [N], > 0 pressing into the body
  double force_stamp = 0.0; ///< time of the force reading [s]
  JoystickAxes<double> joystick{};                       ///< x, y slide and twist in [-1, 1]
  Eigen::Matrix<double, 7, 1> q = Eigen::Matrix<double, 7, 1>::Zero();  ///< joint positions [rad]
  double now = 0.0;         ///< current time [s]
  WorkflowRequest request{};
};

struct FrameTimings {
  double perception = 0.0;  ///< [s]
  double control = 0.0;     ///< [s]
};

/// One frame's result: the workflow's output (state, fault, the controller's output and the
/// command to stream: tip_twist_base [v; w] in the base frame, qdot [rad/s]), which
/// Workflow::step writes in place, plus the perception result and the frame's timings.
struct FrameOutput : WorkflowOutput {
  const PerceptionResult* perception = nullptr;  ///< normal estimate, stage counts and timings
  FrameTimings timings{};
};

template <class Perception = PerceptionPipeline<>, class Controller = ProbeController<double>>
class Pipeline {
 public:
  Perception perception;   ///< stages b-h; e.g. perception.voxel_grid.settings.leaf = 0.004f
  Controller controller;   ///< control laws; reconfigure with controller.configure(settings)
  Workflow<Controller> workflow;  ///< Fig. 3's states; its settings: workflow.settings

  Pipeline() { set_rig(asee2::cam1_T_cam2<double>(), asee2::cam1_T_probe<double>(), asee2::flange_T_probe<double>()); }

  /// Rig transforms [m]: a_T_b maps points from b into a. The rig is the one source of the
  /// landing threshold d~ of eq. (4): the tip's depth in cam1 (camera lens to probe tip).
  /// kInvalidArgument (nothing changed) when the perception or the controller rejects it.
  Status set_rig(const Eigen::Isometry3d& cam1_T_cam2, const Eigen::Isometry3d& cam1_T_probe,
                 const Eigen::Isometry3d& flange_T_probe) {
    auto s = controller.settings();
    s.flange_T_probe = flange_T_probe;
    s.force.d_threshold = cam1_T_probe.translation().z();
    if (!validate(s).empty()) return Status::kInvalidArgument;
    if (perception.set_rig(cam1_T_cam2.cast<float>(), cam1_T_probe.cast<float>()) != Status::kOk)
      return Status::kInvalidArgument;
    return controller.configure(s);
  }

  /// Replaces the controller's settings, keeping the rig's flange_T_probe and d~ (set_rig).
  /// kInvalidArgument (nothing changed) when validate() rejects them.
  Status set_controller_settings(ProbeControllerSettings<double> s) {
    s.flange_T_probe = controller.settings().flange_T_probe;
    s.force.d_threshold = controller.settings().force.d_threshold;
    return controller.configure(s);
  }

  WorkflowState state() const { return workflow.state(); }

  /// One frame pair; either cloud may be empty (a dropped camera). Clouds are in their own
  /// camera's frame. The returned reference stays valid until the next call.
  template <class Cloud1, class Cloud2>
  const FrameOutput& step(const Cloud1& cam1, const Cloud2& cam2, const FrameInput& in) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const PerceptionResult& pr = perception.process(cam1, cam2);
    const auto t1 = clock::now();
    const FrameOutput& out = control_step(pr, cloud_size(cam1) > 0, cloud_size(cam2) > 0, in);
    out_.timings.perception = std::chrono::duration<double>(t1 - t0).count();
    return out;
  }

  /// The control half of step(): the workflow and the control laws on a perception result
  /// computed elsewhere (e.g. on a perception thread; a copy of a PerceptionResult is fine).
  /// has_cam1 / has_cam2: whether that camera's cloud held points (a dropped camera's stamp
  /// is ignored). The returned reference, and its `perception` pointer (to `pr`), stay valid
  /// until the next call.
  const FrameOutput& control_step(const PerceptionResult& pr, bool has_cam1, bool has_cam2, const FrameInput& in) {
    using clock = std::chrono::steady_clock;
    FrameOutput& out = out_;
    out = FrameOutput{};
    out.perception = &pr;
    const auto t1 = clock::now();

    ControlInput<double> ci;
    ci.normal_valid = pr.estimate.valid();
    ci.normal_probe = pr.estimate.valid() ? Eigen::Vector3d(pr.estimate.normal_probe.cast<double>())
                                           : Eigen::Vector3d::UnitZ();
    ci.normal_sigma = pr.estimate.valid() ? double(pr.estimate.sigma_deg) * kRadPerDeg<double> : 0.0;
    ci.normal_time = frame_time(in.cam1_stamp, in.cam2_stamp, has_cam1, has_cam2);
    ci.force_z = in.force_z;
    ci.force_time = in.force_stamp;
    ci.near_dz = pr.near_dz;
    ci.joystick = in.joystick;
    ci.now = in.now;
    ci.dt = std::isfinite(last_now_) ? in.now - last_now_ : 0.0;
    ci.q = in.q;
    if (!(ci.dt > 0.0)) ci.dt = nominal_dt_;  // first frame, or a clock that did not advance
    last_now_ = std::isfinite(in.now) && (!std::isfinite(last_now_) || in.now > last_now_) ? in.now : last_now_;

    workflow.step(controller, ci, in.request, static_cast<WorkflowOutput&>(out));
    const auto t2 = clock::now();
    out.timings.control = std::chrono::duration<double>(t2 - t1).count();
    return out;
  }

  /// Expected frame interval used when the clock gives none [s] (30 Hz).
  void set_nominal_dt(double dt) { nominal_dt_ = dt > 0.0 && std::isfinite(dt) ? dt : nominal_dt_; }

 private:
  static double frame_time(double s1, double s2, bool has1, bool has2) {
    const bool ok1 = has1 && std::isfinite(s1), ok2 = has2 && std::isfinite(s2);
    if (ok1 && ok2) return std::max(s1, s2);
    if (ok1) return s1;
    if (ok2) return s2;
    return std::numeric_limits<double>::quiet_NaN();
  }

  FrameOutput out_;
  double last_now_ = std::numeric_limits<double>::quiet_NaN();
  double nominal_dt_ = 1.0 / 30.0;
};

}  // namespace asee
