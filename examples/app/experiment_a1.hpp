// SPDX-License-Identifier: MIT
// Expt. A1 (Sec. III-A, Fig. 4(a)): flat-plane tracking. The probe lands on a plane; the plane
// then pivots about the contact point by 15-25 deg in 4 phases, repeated 4 times, while the
// robot keeps the probe normal (rotation about x, y and z translation enabled, no teleop).
// Residual error: mean error over the last second of each phase (settled) [deg]; response time:
// from the phase's peak error to its valley (first sample within 0.5 deg of the phase minimum).
#pragma once

#include "app/closed_loop.hpp"
#include "app/progress.hpp"

#include <asee/metrics/response_time.hpp>
#include <asee/metrics/stats.hpp>

#include <fstream>

namespace asee::app {

struct A1Result {
  MeanStd residual_deg, response_s;
  std::vector<double> t, error_deg;   ///< the error series (Fig. 4(a))
  std::vector<double> phase_starts;   ///< [s]
  bool ok = false;
};

struct A1Settings {
  double phase_s = 4.0;     ///< duration of one phase [s]
  int repeats = 4;          ///< the 4 phases are repeated this often
  double settle_s = 1.0;    ///< the residual is averaged over the last settle_s of each phase [s]
  double band_deg = 0.5;    ///< valley band for the response time [deg]
};

inline A1Result run_a1(const sim::RigSettings& rs, const A1Settings& as, const PipelineSetup& setup,
                       const Progress& progress, const std::string& csv_path) {
  sim::SimRig rig(rs);
  Pipeline<> pipe;
  setup(pipe);
  const Eigen::Matrix<double, 7, 1> q_home = pipe.workflow.settings.q_home;
  Eigen::Isometry3d home;
  rig.kinematics().forward(q_home, home);
  const Eigen::Vector3d down = home.linear().col(2);  // the probe axis at home points down
  const Eigen::Vector3d x0 = home.linear().col(0), y0 = home.linear().col(1);
  sim::Plane& plane = rig.scene.add<sim::Plane>(home.translation() + 0.05 * down, -down);
  rig.finish_scene();
  rig.reset(q_home);
  ClosedLoop loop(rig, pipe);

  // Tilts of the plane's inward normal from vertical, about axes of the home probe frame.
  const double tilt_deg[4] = {20.0, 15.0, 25.0, 20.0};
  const Eigen::Vector3d axes[4] = {x0, y0, -x0, -y0};
  A1Result r;
  Operator op;
  bool scanning_seen = false;
  double t_contact = -1.0;
  op.script = [&](double t, FrameInput& in) { in.request.start = t < 0.05; };
  std::ofstream csv(csv_path);
  csv << "t_s,state,error_deg,force_true_n,force_measured_n,normal_status\n";
  auto record = [&](const FrameRecord& f) {
    const Eigen::Vector3d n_in = -plane.normal();
    const double e = angle_deg(f.base_T_probe.linear().col(2), n_in);
    csv << f.t << ',' << to_string(f.state) << ',' << e << ',' << f.force_true << ',' << f.force_measured << ','
        << to_string(f.normal_status) << '\n';
    if (t_contact >= 0.0) {
      r.t.push_back(f.t);
      r.error_deg.push_back(e);
    }
    if (!scanning_seen && f.state == WorkflowState::kScanning) {
      scanning_seen = true;
      t_contact = f.t;
    }
  };
  progress.line("A1", "landing on the plane");
  loop.run_until(6.0, op, record);
  if (!scanning_seen) {
    progress.line("A1", "the probe never reached scanning; A1 not measured");
    return r;
  }
  double t = rig.time();
  for (int rep = 0; rep < as.repeats; ++rep) {
    for (int ph = 0; ph < 4; ++ph) {
      // Pivot the plane about the contact point (where the probe axis meets it).
      const Eigen::Isometry3d T = rig.base_T_probe();
      const Eigen::Vector3d z = T.linear().col(2);
      const double depth = std::max(0.0, rig.penetration());
      const Eigen::Vector3d contact = T.translation() - depth * z;
      const Eigen::Vector3d n_in = Eigen::AngleAxisd(tilt_deg[ph] * kRadPerDeg<double>, axes[ph]) * down;
      plane.set(contact, -n_in);
      r.phase_starts.push_back(t);
      loop.run_until(t + as.phase_s, op, record);
      t = rig.time();
      progress.line("A1", "phase " + std::to_string(rep * 4 + ph + 1) + "/" + std::to_string(4 * as.repeats) +
                              ": plane tilted " + fmt(tilt_deg[ph], 0) + " deg, error now " +
                              fmt(r.error_deg.empty() ? 0.0 : r.error_deg.back(), 2) + " deg");
    }
  }
  // Residual per phase and response time per phase.
  std::vector<double> residuals;
  for (std::size_t p = 0; p < r.phase_starts.size(); ++p) {
    const double end = p + 1 < r.phase_starts.size() ? r.phase_starts[p + 1] : t;
    std::vector<double> tail;
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (r.t[i] >= end - as.settle_s && r.t[i] < end) tail.push_back(r.error_deg[i]);
    residuals.push_back(mean_std(tail).mean);
  }
  r.residual_deg = mean_std(residuals);
  ResponseTimeSettings rts;
  rts.settle_band = as.band_deg;
  rts.min_peak = 5.0;
  const ResponseTimeSeries series = response_times(r.t, r.error_deg, r.phase_starts, rts);
  std::vector<double> resp;
  for (const auto& ph : series.phases)
    if (ph.status == Status::kOk) resp.push_back(ph.response_time_s);
  r.response_s = mean_std(resp);
  r.ok = r.residual_deg.status == Status::kOk && r.response_s.status == Status::kOk &&
         resp.size() == r.phase_starts.size();
  return r;
}

}  // namespace asee::app
