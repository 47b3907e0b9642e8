// SPDX-License-Identifier: MIT
// Per-frame latency of asee against the stock PCL chain on identical input, in one binary and
// one run: two organized 848x480 D405-like clouds (NaN where no depth) of skin filling both views
// from the simulated rig, converted to pcl::PointCloud<pcl::PointXYZ> before timing starts. Both the
// library and PCL read that same pcl::PointCloud (asee through its PCL traits).
//   BM_Frame/asee                 how an integrator runs tip-normal perception: the default
//                                 pipeline with every stage the paper lists (crop, downsample,
//                                 fusion, probe exclusion, voxel grid, outlier removal, normal
//                                 estimation under the tip: the default tip surface fit) and the
//                                 moving average, the filtered probe normal, with the stated
//                                 option roi_precrop on (only the points that can reach the ROI go
//                                 past the downsample; perception_pipeline.hpp states its margin
//                                 and how close its normal is to the full chain's)
//   BM_Frame/asee_full_chain      the same with roi_precrop off: every sampled point goes through
//                                 the chain (also BM_Frame/asee_paper_normal, _2threads, scaling)
//   BM_Frame/asee_paper_normal    the same with the paper's estimator (local normals + ROI
//                                 average, eq. 1), the one the PCL chain computes
//   BM_Frame/asee_2threads        opt-in: the same with the outlier removal on two threads
//                                 (asee/parallel; not a single-thread figure)
//   BM_Frame/pcl_reference        PassThrough -> RandomSample -> concatenate -> CropBox ->
//                                 VoxelGrid -> StatisticalOutlierRemoval -> NormalEstimation ->
//                                 ROI average, same parameters
//   BM_Frame/open3d_reference     the same chain from Open3D 0.16's PointCloud API, same parameters,
//                                 one OpenMP thread, on an Open3D copy of the same points made
//                                 before timing (open3d_reference_chain.hpp; only when CMake found
//                                 Open3D)
//   BM_Stage/*                    each stage alone
//   BM_Resolution/asee/WxH, BM_Roi/asee/CM (paper estimator), BM_Unorganized/asee/N   scaling
//   BM_Frame/asee_unorganized, BM_Frame/pcl_reference_unorganized,
//   BM_Frame/open3d_reference_unorganized                             70k unorganized points
//   BM_ControlCycle               one robot-side cycle; reports the worst case too
// Single thread. Built without -march=native (Debian's PCL is built without it).
#include <asee/control/command_shaper.hpp>
#include <asee/control/probe_controller.hpp>
#include <asee/parallel/parallel_pipeline.hpp>
#include <asee/pcl/point_traits.hpp>
#include <asee/perception/organized_normal.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <benchmark/benchmark.h>

#include "pcl_reference_chain.hpp"
#ifdef ASEE_BENCH_OPEN3D
#include "open3d_reference_chain.hpp"
#endif
#include "sim/depth_camera.hpp"
#include "bench_scene.hpp"
#include "sim/scenes.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

using namespace asee;

namespace {

struct Frame {
  bench::Cloud::Ptr cam1{new bench::Cloud}, cam2{new bench::Cloud};
#ifdef ASEE_BENCH_OPEN3D
  mutable open3d::geometry::PointCloud o3d1, o3d2;  // the same points for the Open3D chain (with_open3d)
#endif
};

// The benchmark scene (bench_scene.hpp): a pressed abdomen filling both views, the probe in
// view, D405 noise.
const Frame& frame(int width = 848, int height = 480) {
  static std::map<int, Frame> cache;
  const int key = width * 10000 + height;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  OrganizedCloud c1, c2;
  bench::render_bench_scene(c1, c2, width, height);
  Frame& f = cache[key];
  bench::to_pcl(c1, *f.cam1);
  bench::to_pcl(c2, *f.cam2);
  return f;
}

// n finite points drawn from a dense 1920x1080 rendering of the same scene (half per camera, up
// to ~0.8M each), unorganized.
const Frame& unorganized(std::size_t n) {
  static std::map<std::size_t, Frame> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const Frame& big = frame(1920, 1080);
  Frame& f = cache[n];
  for (int c = 0; c < 2; ++c) {
    const bench::Cloud& src = c == 0 ? *big.cam1 : *big.cam2;
    bench::Cloud& dst = c == 0 ? *f.cam1 : *f.cam2;
    std::vector<std::size_t> finite;
    for (std::size_t i = 0; i < src.size(); ++i)
      if (pcl::isFinite(src[i])) finite.push_back(i);
    if (finite.size() < n / 2) {
      std::fprintf(stderr, "asee_bench: the source frame has only %zu finite points per camera, %zu wanted\n",
                   finite.size(), n / 2);
      std::exit(1);
    }
    const std::size_t want = n / 2;
    std::mt19937_64 rng(7 + c);
    std::shuffle(finite.begin(), finite.end(), rng);
    finite.resize(want);
    std::sort(finite.begin(), finite.end());
    for (std::size_t i : finite) dst.push_back(src[i]);
    dst.width = static_cast<std::uint32_t>(dst.size());
    dst.height = 1;
  }
  return f;
}

#ifdef ASEE_BENCH_OPEN3D
// The frame with its Open3D copy, made on first use (before timing; only the frames the Open3D
// chain reads get one).
const Frame& with_open3d(const Frame& f) {
  if (f.o3d1.points_.empty() && f.o3d2.points_.empty()) {
    bench::to_open3d(*f.cam1, f.o3d1);
    bench::to_open3d(*f.cam2, f.o3d2);
  }
  return f;
}
#endif

PerceptionPipeline<> paper_pipeline() {
  PerceptionPipeline<> p;
  p.estimator.settings.method = NormalMethod::kPaper;
  return p;
}

// The library's frame: the pipeline, then the moving average of Sec. II-C (the filtered normal).
template <class Pipe, class Cloud>
void run_frames(benchmark::State& state, Pipe& p, const Cloud& c1, const Cloud& c2) {
  NormalMovingAverage<double> avg;
  Eigen::Vector3d filtered = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 3; ++i) p.process(c1, c2);  // warm-up: buffers reach their size
  for (auto _ : state) {
    const PerceptionResult& r = p.process(c1, c2);
    if (r.estimate.valid()) avg.push(r.estimate.normal_probe.cast<double>(), filtered);
    benchmark::DoNotOptimize(filtered.data());
  }
  const PerceptionResult& r = p.last();
  state.counters["points_in"] = static_cast<double>(r.counts.cam1_in + r.counts.cam2_in);
  state.counters["voxels"] = static_cast<double>(r.counts.after_voxel_grid);
  state.counters["roi_normals"] = static_cast<double>(r.estimate.points_used);
  state.counters["valid"] = r.estimate.valid() ? 1.0 : 0.0;
}

// Only the tip normal is asked for here, so the integrator states the ROI pre-crop.
void BM_Frame_asee(benchmark::State& state) {
  PerceptionPipeline<> p;
  p.roi_precrop.enabled = true;
  const Frame& f = frame();
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Frame_asee)->Name("BM_Frame/asee")->Unit(benchmark::kMillisecond);

void BM_Frame_asee_full_chain(benchmark::State& state) {
  PerceptionPipeline<> p;  // the default pipeline as constructed: roi_precrop off
  const Frame& f = frame();
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Frame_asee_full_chain)->Name("BM_Frame/asee_full_chain")->Unit(benchmark::kMillisecond);

// Opt-in, not a single-thread figure: the outlier removal on two threads (asee/parallel).
void BM_Frame_asee_2threads(benchmark::State& state) {
  ParallelPerceptionPipeline p;
  const Frame& f = frame();
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Frame_asee_2threads)->Name("BM_Frame/asee_2threads")->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Frame_asee_paper_normal(benchmark::State& state) {
  auto p = paper_pipeline();
  const Frame& f = frame();
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Frame_asee_paper_normal)->Name("BM_Frame/asee_paper_normal")->Unit(benchmark::kMillisecond);

void BM_Frame_pcl_reference(benchmark::State& state) {
  const Frame& f = frame();
  bench::PclChainSettings s;
  std::size_t used = 0;
  for (auto _ : state) {
    Eigen::Vector3f n = bench::pcl_reference_chain(f.cam1, f.cam2, s, &used);
    benchmark::DoNotOptimize(n.data());
  }
  state.counters["roi_normals"] = static_cast<double>(used);
}
BENCHMARK(BM_Frame_pcl_reference)->Name("BM_Frame/pcl_reference")->Unit(benchmark::kMillisecond);

#ifdef ASEE_BENCH_OPEN3D
void BM_Frame_open3d_reference(benchmark::State& state) {
  bench::use_one_open3d_thread();
  const Frame& f = with_open3d(frame());
  bench::ReferenceChainSettings s;
  std::size_t used = 0;
  for (auto _ : state) {
    Eigen::Vector3f n = bench::open3d_reference_chain(f.o3d1, f.o3d2, s, &used);
    benchmark::DoNotOptimize(n.data());
  }
  state.counters["roi_normals"] = static_cast<double>(used);
}
BENCHMARK(BM_Frame_open3d_reference)->Name("BM_Frame/open3d_reference")->Unit(benchmark::kMillisecond);
#endif

void BM_Frame_asee_unorganized(benchmark::State& state) {
  PerceptionPipeline<> p;
  const Frame& f = unorganized(70000);
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Frame_asee_unorganized)->Name("BM_Frame/asee_unorganized")->Unit(benchmark::kMillisecond);

void BM_Frame_pcl_reference_unorganized(benchmark::State& state) {
  const Frame& f = unorganized(70000);
  bench::PclChainSettings s;
  for (auto _ : state) {
    Eigen::Vector3f n = bench::pcl_reference_chain(f.cam1, f.cam2, s);
    benchmark::DoNotOptimize(n.data());
  }
}
BENCHMARK(BM_Frame_pcl_reference_unorganized)->Name("BM_Frame/pcl_reference_unorganized")->Unit(benchmark::kMillisecond);

#ifdef ASEE_BENCH_OPEN3D
void BM_Frame_open3d_reference_unorganized(benchmark::State& state) {
  bench::use_one_open3d_thread();
  const Frame& f = with_open3d(unorganized(70000));
  bench::ReferenceChainSettings s;
  for (auto _ : state) {
    Eigen::Vector3f n = bench::open3d_reference_chain(f.o3d1, f.o3d2, s);
    benchmark::DoNotOptimize(n.data());
  }
}
BENCHMARK(BM_Frame_open3d_reference_unorganized)->Name("BM_Frame/open3d_reference_unorganized")
    ->Unit(benchmark::kMillisecond);
#endif

// ---- the cost of touching the data: one pass over both clouds' z ------------------------------
// Counts the pixels with depth in range: one read of each point, an integer add, no float
// dependency chain, so it runs at the speed of the memory reads.
void BM_Touch(benchmark::State& state) {
  const Frame& f = frame();
  for (auto _ : state) {
    std::size_t n0 = 0, n1 = 0;
    for (const bench::Cloud* c : {f.cam1.get(), f.cam2.get()}) {
      const std::size_t n = c->size();
      std::size_t i = 0;
      for (; i + 2 <= n; i += 2) {
        n0 += (*c)[i].z <= 0.25f;
        n1 += (*c)[i + 1].z <= 0.25f;
      }
      if (i < n) n0 += (*c)[i].z <= 0.25f;
    }
    benchmark::DoNotOptimize(n0 + n1);
  }
}
BENCHMARK(BM_Touch)->Name("BM_Touch/read_both_clouds")->Unit(benchmark::kMillisecond);

// ---- stages alone -------------------------------------------------------------------------
struct StageInputs {
  std::vector<std::uint32_t> i1, i2, s1, s2, kept;
  FusedCloud fused, excluded;
  std::vector<Eigen::Vector3f> voxels, filtered;
  PerceptionPipeline<> p = paper_pipeline();
  StageInputs() {
    const Frame& f = frame();
    p.crop.apply(*f.cam1, i1);
    p.crop.apply(*f.cam2, i2);
    p.downsample.apply(i1, s1);
    p.downsample.apply(i2, s2);
    p.fusion.apply(*f.cam1, s1, *f.cam2, s2, p.rig().cam1_T_cam2, fused);
    excluded = fused;
    p.probe_exclusion.apply(excluded, p.rig().cam1_T_probe);
    p.voxel_grid.apply(excluded, voxels);
    p.outlier_removal.apply(voxels, kept);
    for (auto i : kept) filtered.push_back(voxels[i]);
  }
};
StageInputs& stage_inputs() {
  static StageInputs s;
  return s;
}

void BM_Stage_crop(benchmark::State& state) {
  auto& s = stage_inputs();
  const Frame& f = frame();
  std::vector<std::uint32_t> out;
  for (auto _ : state) {
    s.p.crop.apply(*f.cam1, out);
    s.p.crop.apply(*f.cam2, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Stage_crop)->Name("BM_Stage/b_z_crop_both")->Unit(benchmark::kMicrosecond);

void BM_Stage_downsample(benchmark::State& state) {
  auto& s = stage_inputs();
  std::vector<std::uint32_t> out;
  for (auto _ : state) {
    s.p.downsample.apply(s.i1, out);
    s.p.downsample.apply(s.i2, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Stage_downsample)->Name("BM_Stage/c_downsample_both")->Unit(benchmark::kMicrosecond);

void BM_Stage_fusion(benchmark::State& state) {
  auto& s = stage_inputs();
  const Frame& f = frame();
  FusedCloud out;
  for (auto _ : state) {
    s.p.fusion.apply(*f.cam1, s.s1, *f.cam2, s.s2, s.p.rig().cam1_T_cam2, out);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_Stage_fusion)->Name("BM_Stage/d_fusion")->Unit(benchmark::kMicrosecond);

void BM_Stage_exclusion(benchmark::State& state) {
  auto& s = stage_inputs();
  FusedCloud work;
  for (auto _ : state) {
    state.PauseTiming();
    work = s.fused;
    state.ResumeTiming();
    s.p.probe_exclusion.apply(work, s.p.rig().cam1_T_probe);
    benchmark::DoNotOptimize(work.points.data());
  }
}
BENCHMARK(BM_Stage_exclusion)->Name("BM_Stage/e_probe_exclusion")->Unit(benchmark::kMicrosecond);

void BM_Stage_voxel(benchmark::State& state) {
  auto& s = stage_inputs();
  std::vector<Eigen::Vector3f> out;
  for (auto _ : state) {
    s.p.voxel_grid.apply(s.excluded, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Stage_voxel)->Name("BM_Stage/f_voxel_grid")->Unit(benchmark::kMicrosecond);

void BM_Stage_sor(benchmark::State& state) {
  auto& s = stage_inputs();
  std::vector<std::uint32_t> out;
  for (auto _ : state) {
    s.p.outlier_removal.apply(s.voxels, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points"] = static_cast<double>(s.voxels.size());
}
BENCHMARK(BM_Stage_sor)->Name("BM_Stage/g_outlier_removal")->Unit(benchmark::kMicrosecond);

void BM_Stage_sor_2threads(benchmark::State& state) {
  auto& s = stage_inputs();
  ParallelStatisticalOutlierRemoval sor;
  std::vector<std::uint32_t> out;
  for (auto _ : state) {
    sor.apply(s.voxels, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Stage_sor_2threads)->Name("BM_Stage/g_outlier_removal_2threads")->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_Stage_normal_paper(benchmark::State& state) {
  auto& s = stage_inputs();
  RoiNormal est;
  const Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();
  for (auto _ : state) benchmark::DoNotOptimize(est.apply(s.filtered, cam1_T_probe).normal_probe.data());
}
BENCHMARK(BM_Stage_normal_paper)->Name("BM_Stage/h_normal_paper")->Unit(benchmark::kMicrosecond);

void BM_Stage_normal_tip(benchmark::State& state) {
  auto& s = stage_inputs();
  TipSurfaceNormal est;
  const Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();
  for (auto _ : state) benchmark::DoNotOptimize(est.apply(s.filtered, cam1_T_probe).normal_probe.data());
}
BENCHMARK(BM_Stage_normal_tip)->Name("BM_Stage/h_normal_tip")->Unit(benchmark::kMicrosecond);

void BM_Stage_normal_organized(benchmark::State& state) {
  const Frame& f = frame();
  OrganizedRoiNormal est;
  const Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>(), cam1_T_cam2 = asee2::cam1_T_cam2<float>();
  for (auto _ : state)
    benchmark::DoNotOptimize(est.apply(*f.cam1, *f.cam2, cam1_T_cam2, cam1_T_probe).normal_probe.data());
}
BENCHMARK(BM_Stage_normal_organized)->Name("BM_Stage/h_normal_organized_fast_path")->Unit(benchmark::kMicrosecond);

// ---- scaling --------------------------------------------------------------------------------
void BM_Resolution(benchmark::State& state) {
  PerceptionPipeline<> p;
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Resolution)->Name("BM_Resolution/asee")->ArgNames({"w", "h"})->Args({424, 240})->Args({640, 480})
    ->Args({848, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond);

// The ROI is the paper estimator's (eq. 1's 10 x 10 cm square), so this scales that estimator.
void BM_Roi(benchmark::State& state) {
  auto p = paper_pipeline();
  const float half = 0.005f * static_cast<float>(state.range(0));
  p.estimator.settings.roi.half_x = p.estimator.settings.roi.half_y = half;
  p.estimator.settings.roi.min_points = 1;
  const Frame& f = frame();
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Roi)->Name("BM_Roi/asee")->ArgName("cm")->Arg(4)->Arg(8)->Arg(12)->Arg(16)->Unit(benchmark::kMillisecond);

void BM_Unorganized(benchmark::State& state) {
  PerceptionPipeline<> p;
  p.downsample.settings.max_points = 1u << 30;  // keep every point: the cost of n points
  const Frame& f = unorganized(static_cast<std::size_t>(state.range(0)));
  run_frames(state, p, *f.cam1, *f.cam2);
}
BENCHMARK(BM_Unorganized)->Name("BM_Unorganized/asee_all_points")->ArgName("n")->Arg(10000)->Arg(70000)->Arg(300000)
    ->Arg(1000000)->Unit(benchmark::kMillisecond);

// ---- the robot side ---------------------------------------------------------------------------
void BM_ControlCycle(benchmark::State& state) {
  ProbeController<double> ctl;
  CartesianCommandShaper<double> shaper;
  ControlInput<double> in;
  ControlOutput<double> out;
  Eigen::Matrix<double, 6, 1> cmd;
  in.q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  in.dt = 1.0 / 30.0;
  in.near_dz = 0.17;
  in.normal_valid = true;
  double worst = 0.0, sum = 0.0;
  long k = 0;
  for (auto _ : state) {
    ++k;
    in.now = static_cast<double>(k) / 30.0;
    in.normal_time = in.force_time = in.now;
    in.normal_probe = Eigen::Vector3d(0.1 * std::sin(0.01 * static_cast<double>(k)), 0.05, 1.0);
    in.force_z = 3.5 + 0.1 * std::cos(0.1 * static_cast<double>(k));
    in.joystick.x = 0.4;
    const auto t0 = std::chrono::steady_clock::now();
    ctl.update(in, out);  // orientation law, force law, teleop, twist (eq. 6), pseudoinverse (eq. 5)
    shaper.set_target(out.tip_twist_base);
    shaper.step(cmd);  // one 1 kHz shaper step
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    worst = std::max(worst, us);
    sum += us;
    benchmark::DoNotOptimize(cmd.data());
  }
  state.counters["worst_us"] = worst;
  state.counters["mean_us"] = k > 0 ? sum / static_cast<double>(k) : 0.0;
}
BENCHMARK(BM_ControlCycle)->Name("BM_ControlCycle")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
