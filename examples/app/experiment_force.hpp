// SPDX-License-Identifier: MIT
// The force experiment (Sec. III-C, Fig. 5(c)) as the whole workflow of Sec. II-E: from home the
// probe lands on a forearm lying on a table, holds 3.5 N while keeping normal, the operator's
// joystick slides it along the arm and twists it, then the scan ends and the robot returns
// home. Error statistics of the true contact force (and of the measured one) are taken over
// the teleoperated scan, from 2 s after contact to the end of the scan.
#pragma once

#include "app/closed_loop.hpp"
#include "app/progress.hpp"

#include <asee/metrics/stats.hpp>

#include <fstream>

namespace asee::app {

struct ForceResult {
  MeanStd error_true_n, error_measured_n, normal_error_deg;
  std::vector<double> t, force_true, force_measured;  ///< the force profile (Fig. 5(c))
  double t_contact = -1.0, t_finish = -1.0, t_home = -1.0;
  bool returned_home = false;
};

struct ForceSettings {
  double scan_s = 20.0;  ///< teleoperated scan after contact [s]
};

inline ForceResult run_force(const sim::RigSettings& rs, const ForceSettings& fs, const PipelineSetup& setup,
                             const Progress& progress, const std::string& csv_path) {
  sim::SimRig rig(rs);
  Pipeline<> pipe;
  setup(pipe);
  Eigen::Isometry3d home;
  rig.kinematics().forward(pipe.workflow.settings.q_home, home);
  const Eigen::Vector3d down = home.linear().col(2);
  // The arm's ridge 5 cm below the tip at home, the arm along the home probe x axis.
  Eigen::Isometry3d contact = home;
  contact.translation() += 0.05 * down;
  sim::ForearmGeometry arm;
  arm.length = 0.40;
  sim::add_forearm(rig.scene, contact, 0.0, arm);
  const auto& cyl = static_cast<const sim::EllipticCylinder&>(rig.scene[0]);
  rig.finish_scene();
  rig.reset(pipe.workflow.settings.q_home);
  ClosedLoop loop(rig, pipe);

  ForceResult r;
  WorkflowState last = WorkflowState::kHome;
  std::vector<double> err_true, err_meas, err_normal;
  Operator op;
  op.script = [&](double t, FrameInput& in) {
    in.request.start = t < 0.05;
    if (r.t_contact < 0.0) return;
    const double s = t - r.t_contact;  // scripted joystick, probe-frame axes
    if (s > 2.0 && s < 9.0) in.joystick.x = 0.6;                   // slide along the arm
    else if (s >= 10.0 && s < 15.0) in.joystick.x = -0.6;          // and back
    if (s >= 15.5 && s < 17.0) in.joystick.twist = 0.5;            // twist about the probe axis
    else if (s >= 17.0 && s < 18.5) in.joystick.twist = -0.5;
    in.request.finish = s >= fs.scan_s;
  };
  std::ofstream csv(csv_path);
  csv << "t_s,state,force_true_n,force_measured_n,normal_error_deg,normal_status\n";
  const double ref = pipe.controller.settings().force.force_ref;
  auto record = [&](const FrameRecord& f) {
    // True normal under the tip: the arm's surface normal where the probe axis meets it.
    const Eigen::Vector3d z = f.base_T_probe.linear().col(2);
    const Eigen::Vector3d n_true = -cyl.normal_at(f.base_T_probe.translation());
    const double en = angle_deg(z, n_true);
    csv << f.t << ',' << to_string(f.state) << ',' << f.force_true << ',' << f.force_measured << ',' << en << ','
        << to_string(f.normal_status) << '\n';
    r.t.push_back(f.t);
    r.force_true.push_back(f.force_true);
    r.force_measured.push_back(f.force_measured);
    if (f.state != last) {
      progress.line("FORCE", std::string("state ") + to_string(last) + " -> " + to_string(f.state) + " at t = " +
                                 fmt(f.t, 2) + " s, force " + fmt(f.force_true, 2) + " N");
      if (f.state == WorkflowState::kScanning && r.t_contact < 0.0) r.t_contact = f.t;
      if (f.state == WorkflowState::kReturning) r.t_finish = f.t;
      if (f.state == WorkflowState::kHome && last == WorkflowState::kReturning) {
        r.t_home = f.t;
        r.returned_home = true;
      }
      last = f.state;
    }
    if (f.state == WorkflowState::kScanning && r.t_contact >= 0.0 && f.t > r.t_contact + 2.0) {
      err_true.push_back(f.force_true - ref);
      err_meas.push_back(f.force_measured - ref);
      err_normal.push_back(en);
    }
  };
  progress.line("FORCE", "forearm scan: landing, 3.5 N contact, teleoperated slide and twist, return home");
  loop.run_until(8.0 + fs.scan_s, op, record);
  // Return home (bounded).
  for (int i = 0; i < 60 && !r.returned_home; ++i) loop.run_until(rig.time() + 0.5, op, record);
  r.error_true_n = mean_std(err_true);
  r.error_measured_n = mean_std(err_meas);
  r.normal_error_deg = mean_std(err_normal);
  progress.line("FORCE", "true force error " + format_mean_std(r.error_true_n, 3) + " N, measured " +
                             format_mean_std(r.error_measured_n, 3) + " N, normal error " +
                             format_mean_std(r.normal_error_deg, 2) + " deg");
  return r;
}

}  // namespace asee::app
