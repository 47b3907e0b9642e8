// SPDX-License-Identifier: MIT
// Downstream check of the whole per-frame call, and the file whose compile time
// docs/performance.md reports (benchmarks/compile_cost.sh): an integrator's translation unit
// that runs the default Pipeline<> on one synthetic frame pair. Camera 1 sees a plane through
// the probe tip, tilted 10 deg about probe x; the pipeline must find its normal. Built against
// asee::asee (everything compiled here) and against asee::instances (the heavy solvers linked).
#include <asee/pipeline/pipeline.hpp>

// Linked with asee::instances, the surface fits' bodies must stay out of this file.
#if defined(ASEE_CONSUMER_EXPECT_INSTANCES) && ASEE_INSTANCE_BODIES
#error "asee::instances did not take the precompiled bodies out of this file"
#endif

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  const Eigen::Isometry3f cam1_T_probe = asee::asee2::cam1_T_probe<float>();
  const Eigen::Vector3f n_probe = Eigen::AngleAxisf(0.17453293f, Eigen::Vector3f::UnitX()) * Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f n_cam1 = cam1_T_probe.linear() * n_probe;
  const Eigen::Vector3f tip_cam1 = cam1_T_probe.translation();
  // Pinhole rays of a 212x120 image, f = 106 px, cut with the plane n . (p - tip) = 0.
  std::vector<Eigen::Vector3f> cam1, cam2;  // camera 2 dropped this frame
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 212; ++u) {
      const Eigen::Vector3f d((static_cast<float>(u) - 105.5f) / 106.0f, (static_cast<float>(v) - 59.5f) / 106.0f, 1.0f);
      const float t = n_cam1.dot(tip_cam1) / n_cam1.dot(d);
      if (t > 0.0f) cam1.push_back(t * d);
    }
  }
  static asee::Pipeline<> pipeline;  // the perception chain, the control laws and the workflow
  asee::FrameInput in;
  in.cam1_stamp = in.force_stamp = in.now = 0.001;
  in.cam2_stamp = std::nan("");
  in.q = asee::WorkflowSettings{}.q_home;
  const asee::FrameOutput& out = pipeline.step(cam1, cam2, in);
  const asee::NormalEstimate& e = out.perception->estimate;
  if (!e.valid()) {
    std::fprintf(stderr, "consumer_pipeline: %s\n", asee::to_string(e.status));
    return 1;
  }
  const double err_deg = std::acos(std::fmin(1.0, static_cast<double>(e.normal_probe.dot(n_probe)))) * 57.29577951308232;
  std::printf("consumer_pipeline: %zu points, normal off by %.3f deg, state %s\n", cam1.size(), err_deg,
              asee::to_string(out.state));
  return err_deg < 0.5 ? 0 : 1;
}
