// SPDX-License-Identifier: MIT
// Per-frame latency of asee's default pipeline against the stock PCL chain on identical input:
// two organized 848x480 D405-like clouds of a curved surface from the simulated rig, converted
// to pcl::PointCloud<pcl::PointXYZ> before timing starts. Both cases run in the same binary.
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <benchmark/benchmark.h>

#include "pcl_reference_chain.hpp"
#include "sim/depth_camera.hpp"

#include <map>

using namespace asee;

namespace {

struct Frame {
  bench::Cloud::Ptr cam1{new bench::Cloud}, cam2{new bench::Cloud};
};

void to_pcl(const OrganizedCloud& in, bench::Cloud& out) {
  out.width = static_cast<std::uint32_t>(in.width);
  out.height = static_cast<std::uint32_t>(in.height);
  out.is_dense = false;
  out.resize(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) out[i].getVector3fMap() = in.points[i];
  out.width = static_cast<std::uint32_t>(in.width);
  out.height = static_cast<std::uint32_t>(in.height);
}

// A torso-like ellipsoid touching the probe tip, slightly tilted, over a table.
const Frame& frame(int width = 848, int height = 480) {
  static std::map<int, Frame> cache;
  const int key = width * 10000 + height;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  sim::Scene scene;
  const Eigen::Vector3d semi(0.16, 0.12, 0.09);
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.linear() = Eigen::AngleAxisd(0.25, Eigen::Vector3d(1, 0.5, 0).normalized()).toRotationMatrix();
  // Place the surface so that its top passes through the tip.
  const Eigen::Vector3d tip = cam1_T_probe.translation();
  body.translation() = tip + body.linear() * Eigen::Vector3d(0, 0, semi.z());
  scene.add<sim::Ellipsoid>(body, semi);
  scene.add<sim::Plane>(Eigen::Vector3d(0, 0, tip.z() + 0.09), Eigen::Vector3d(0, 0, -1));
  sim::DepthCamera cam;
  cam.intrinsics = sim::d405_intrinsics(width, height);
  std::mt19937_64 rng(42);
  OrganizedCloud c1, c2;
  cam.render_cloud(scene, Eigen::Isometry3d::Identity(), c1, rng);
  cam.render_cloud(scene, asee2::cam1_T_cam2<double>(), c2, rng);
  Frame& f = cache[key];
  to_pcl(c1, *f.cam1);
  to_pcl(c2, *f.cam2);
  return f;
}

void BM_Frame_asee(benchmark::State& state) {
  const Frame& f = frame();
  PerceptionPipeline<> p;
  for (auto _ : state) {
    const PerceptionResult& r = p.process(*f.cam1, *f.cam2);
    benchmark::DoNotOptimize(r.estimate.normal_probe.data());
  }
  const PerceptionResult& r = p.last();
  state.counters["roi_points"] = static_cast<double>(r.estimate.points_used);
  state.counters["voxels"] = static_cast<double>(r.counts.after_voxel_grid);
  state.counters["t_crop_ms"] = r.timings.crop * 1e3;
  state.counters["t_voxel_ms"] = r.timings.voxel_grid * 1e3;
  state.counters["t_sor_ms"] = r.timings.outlier_removal * 1e3;
  state.counters["t_normal_ms"] = r.timings.normal * 1e3;
}
BENCHMARK(BM_Frame_asee)->Name("BM_Frame/asee")->Unit(benchmark::kMillisecond);

void BM_Frame_pcl_reference(benchmark::State& state) {
  const Frame& f = frame();
  bench::PclChainSettings s;
  std::size_t used = 0;
  for (auto _ : state) {
    Eigen::Vector3f n = bench::pcl_reference_chain(f.cam1, f.cam2, s, &used);
    benchmark::DoNotOptimize(n.data());
  }
  state.counters["roi_points"] = static_cast<double>(used);
}
BENCHMARK(BM_Frame_pcl_reference)->Name("BM_Frame/pcl_reference")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
