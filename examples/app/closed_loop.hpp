// SPDX-License-Identifier: MIT
// The closed loop of the reference app: camera frames at 30 Hz, each processed one frame later
// (so at least one frame old), the pipeline's command streamed to the robot at 1 kHz.
#pragma once

#include "sim/rig.hpp"

#include <asee/pipeline/pipeline.hpp>

#include <functional>

namespace asee::app {

/// Applies the app's settings to a fresh pipeline (each experiment starts from a clean state).
using PipelineSetup = std::function<void(Pipeline<>&)>;

/// What the operator does at time t: joystick axes and workflow requests.
struct Operator {
  std::function<void(double t, FrameInput& in)> script = [](double, FrameInput&) {};
};

/// One record per processed frame.
struct FrameRecord {
  double t = 0.0;                  ///< processing time [s]
  WorkflowState state = WorkflowState::kHome;
  Status normal_status = Status::kNotInitialized;
  Eigen::Vector3d normal_probe = Eigen::Vector3d::Zero();  ///< estimate (zero if invalid)
  Eigen::Isometry3d base_T_probe = Eigen::Isometry3d::Identity();  ///< true pose at processing
  double force_true = 0.0, force_measured = 0.0;  ///< [N]
  double perception_s = 0.0;       ///< [s]
  const FrameInput* in = nullptr;  ///< what the pipeline was given (after before_step)
  const FrameOutput* out = nullptr;
};

class ClosedLoop {
 public:
  double frame_period = 1.0 / 30.0;  ///< [s]
  /// Optional: may change the frame's clouds and inputs just before Pipeline::step (fault
  /// injection). The clouds are the captured frame, each in its own camera's frame.
  std::function<void(OrganizedCloud& cam1, OrganizedCloud& cam2, FrameInput& in)> before_step;
  /// Optional: called after every robot period (1 ms), e.g. to check the shaped command.
  std::function<void(const sim::SimRig& rig)> on_robot_step;

  ClosedLoop(sim::SimRig& rig, Pipeline<>& pipeline) : rig_(rig), pipe_(pipeline) {
    const sim::CalibratedRig& cal = rig.calibrated();  // what the pipeline knows, not the truth
    pipe_.set_rig(cal.cam1_T_cam2, cal.cam1_T_probe, cal.flange_T_probe);
    auto cs = pipe_.controller.settings();
    cs.robot = rig.robot();  // the controller bounds its commands for the arm the rig carries
    cs.path = rig.settings().path;  // and for the interface its stream feeds
    pipe_.set_controller_settings(cs);
    pipe_.set_nominal_dt(frame_period);
  }

  /// Runs until t_end [s]; on_frame is called after each processed frame.
  void run_until(double t_end, const Operator& op, const std::function<void(const FrameRecord&)>& on_frame) {
    while (rig_.time() + 1e-9 < t_end) {
      const double t = rig_.time();
      if (has_frame_) {
        FrameInput in;
        in.cam1_stamp = stamp_;
        in.cam2_stamp = stamp_;
        in.force_z = rig_.measured_force();
        in.force_stamp = t;
        in.q = rig_.q();
        in.now = t;
        op.script(t, in);
        if (before_step) before_step(cur1_, cur2_, in);
        const FrameOutput& out = pipe_.step(cur1_, cur2_, in);
        rig_.set_command(out.tip_twist_base);
        FrameRecord rec;
        rec.t = t;
        rec.state = out.state;
        rec.normal_status = out.perception->estimate.status;
        if (out.perception->estimate.valid()) rec.normal_probe = out.perception->estimate.normal_probe.cast<double>();
        rec.base_T_probe = rig_.base_T_probe();
        rec.force_true = rig_.true_force();
        rec.force_measured = in.force_z;
        rec.perception_s = out.timings.perception;
        rec.in = &in;
        rec.out = &out;
        on_frame(rec);
      }
      // Capture the next frame now; it is processed at the next tick (one frame old).
      rig_.render(cur1_, cur2_);
      stamp_ = t;
      has_frame_ = true;
      const int steps = static_cast<int>(std::lround(frame_period / rig_.settings().period));
      for (int i = 0; i < steps; ++i) {
        rig_.step();
        if (on_robot_step) on_robot_step(rig_);
      }
    }
  }

 private:
  sim::SimRig& rig_;
  Pipeline<>& pipe_;
  OrganizedCloud cur1_, cur2_;
  double stamp_ = 0.0;
  bool has_frame_ = false;
};

/// Angle between two directions [deg].
inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad<double>;
}

}  // namespace asee::app
