// SPDX-License-Identifier: MIT
// The README's ScanSession snippet, built and run against the installed package: the lines
// between "readme:begin" and "readme:end" (less two spaces of indent) are the README's block
// after its two #include lines, character for character (package.readme_snippet checks it).
// One frame and one tick at home: the command is exactly no motion.
#include <asee/core/asee2_rig.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <asee/session/scan_session.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "readme_session: %s\n", why.c_str());
  std::exit(1);
}

int g_sent = 0;
void send(const Eigen::Matrix<double, 7, 1>& qdot) {
  if (!qdot.isZero(0.0)) fail("a command at home that is not exactly zero");
  ++g_sent;
}

}  // namespace

int main() {
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  const Eigen::Isometry3d cam1_T_probe = asee::asee2::cam1_T_probe<double>();
  static asee::PerceptionPipeline<> perception;
  std::vector<Eigen::Vector3f> cloud_cam1, cloud_cam2;  // a plane 0.2 m in front of camera 1
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) cloud_cam1.emplace_back(0.002f * float(i), 0.002f * float(j), 0.2f);
  const double cam1_time = 0.001, cam2_time = 0.001, now = 0.001, force_along_probe = 0.05;
  const bool operator_start = false;
  const Eigen::Matrix<double, 7, 1> q_measured = asee::WorkflowSettings{}.q_home;
  // readme:begin
  static asee::ScanSession session;  // the whole scan at 1 kHz: laws, force cap, faults, return
  asee::ProbeControllerSettings<double> laws;              // the arm is set once, here:
  laws.robot = asee::fr3_model();                          // or iiwa14_model(), or your own
  laws.flange_T_probe = flange_T_probe;                    // the probe mount [m]
  laws.force.d_threshold = cam1_T_probe.translation().z(); // eq. (4)'s d~ [m]
  asee::SessionSettings settings;
  settings.path = asee::CommandPath::kJointVelocity;       // or kCartesianVelocity
  if (session.configure(laws, settings) != asee::Status::kOk) fail(asee::validate_session(settings, laws));
  // perception thread, per frame pair (the capture times on the control loop's clock [s]):
  asee::PerceptionSnapshot frame;
  frame.result = perception.process(cloud_cam1, cloud_cam2);
  frame.cam1_stamp = cam1_time;
  frame.cam2_stamp = cam2_time;
  session.mailbox().publish(frame);                        // wait-free
  // every 1 ms, in the robot's callback:
  asee::SessionInput in;
  in.q = q_measured;  in.q_stamp = now;                    // [rad], [s]
  in.force_z = force_along_probe;  in.force_stamp = now;   // [N], > 0 pressing into the body
  in.request.start = operator_start;                       // also finish, reset_fault, stop
  in.now = now;
  asee::SessionOutput out;
  session.tick(in, out);                                   // out.status says why it is what it is
  send(out.qdot);                                          // out.tip_twist_base on the Cartesian path
  // readme:end
  if (g_sent != 1 || out.state != asee::SessionState::kHome || !out.flags.new_frame || out.flags.frame_rejected)
    fail("unexpected tick");
  std::printf("readme_session: %s, status %s\n", asee::to_string(out.state), asee::to_string(out.status));
  return 0;
}
