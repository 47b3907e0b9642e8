// SPDX-License-Identifier: MIT
// asee_normal: the perception pipeline on recorded captures. Reads one or two clouds (PCD
// organized or not, ascii/binary/binary_compressed; PLY; NumPy .npy N x 3 or H x W x 3, float32
// or float64), each in its own camera's frame, and the rig's transforms, then prints what each
// stage did and, on its last line, a JSON object with the probe normal.
// Exit codes: 0 valid estimate; 2 invalid estimate (the status says why); 1 bad input.
#include <asee/io/cloud_file.hpp>
#include <asee/io/rig_json.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <asee/version.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

const char* kHelp =
    "usage: asee_normal --cam1 FILE [--cam2 FILE] --rig RIG.json [stage flags]\n"
    "  --cam1 FILE           camera 1's cloud (.pcd, .ply, .npy), in camera 1's frame [m]\n"
    "  --cam2 FILE           camera 2's cloud, in camera 2's frame [m] (optional)\n"
    "  --rig FILE            JSON with cam1_T_cam2 and cam1_T_probe (4x4 row-major nested lists) [m],\n"
    "                        optionally probe_box_min / probe_box_max (probe frame) [m]\n"
    "stage flags (defaults are the paper's / the library's):\n"
    "  --z-min M             z-crop near limit [m] (0.02)\n"
    "  --z-max M             z-crop far limit [m] (0.25)\n"
    "  --max-points N        downsample: points kept per camera [points] (35000)\n"
    "  --seed N              downsample seed (24301)\n"
    "  --leaf M              voxel grid edge [m] (0.004)\n"
    "  --sor-k N             outlier removal: neighbours [points] (50)\n"
    "  --sor-std X           outlier removal: threshold in standard deviations [1] (1.0)\n"
    "  --estimator NAME      'tip' (default: surface fit at the tip) or 'paper' (ROI average, eq. 1)\n"
    "  --roi M               ROI side along probe x and y [m] (0.10)\n"
    "  --normal-radius M     paper estimator: local-normal neighbourhood radius [m] (0.012)\n"
    "  --min-points N        paper estimator: fewest local normals for a valid estimate [points] (300)\n"
    "  --fit-radius M        tip estimator: fit radius around the probe axis [m] (0.045)\n"
    "  --help                this text\n"
    "output: progress lines, then one JSON line:\n"
    "  {\"status\": \"ok\", \"normal_probe\": [x, y, z], \"normal_cam1\": [x, y, z], \"points_in_roi\": N,\n"
    "   \"stage_counts\": {...}}   (normals are null when the status is not ok)\n"
    "exit: 0 valid estimate, 2 invalid estimate, 1 bad input\n";

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "asee_normal: %s\n", what.c_str());
  std::exit(1);
}

double parse_number(const char* flag, const char* s, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi))
    fail(std::string(flag) + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
         s + "'");
  return v;
}

std::string vec(const Eigen::Vector3f& v) {
  char b[128];
  std::snprintf(b, sizeof b, "[%.6f, %.6f, %.6f]", v.x(), v.y(), v.z());
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asee;
  std::string cam1_path, cam2_path, rig_path;
  PerceptionPipeline<> p;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (i + 1 >= argc) fail("unknown flag or missing value: '" + a + "' (see --help)");
    const char* v = argv[++i];
    if (a == "--cam1") cam1_path = v;
    else if (a == "--cam2") cam2_path = v;
    else if (a == "--rig") rig_path = v;
    else if (a == "--z-min") p.crop.settings.z_min = static_cast<float>(parse_number("--z-min", v, -10, 10));
    else if (a == "--z-max") p.crop.settings.z_max = static_cast<float>(parse_number("--z-max", v, -10, 10));
    else if (a == "--max-points") p.downsample.settings.max_points = static_cast<std::size_t>(parse_number("--max-points", v, 1, 1e8));
    else if (a == "--seed") p.downsample.settings.seed = static_cast<std::uint64_t>(parse_number("--seed", v, 0, 1e15));
    else if (a == "--leaf") p.voxel_grid.settings.leaf = static_cast<float>(parse_number("--leaf", v, 1e-5, 1));
    else if (a == "--sor-k") p.outlier_removal.settings.k = static_cast<std::size_t>(parse_number("--sor-k", v, 1, 1000));
    else if (a == "--sor-std") p.outlier_removal.settings.std_mul = parse_number("--sor-std", v, -10, 100);
    else if (a == "--estimator") {
      if (!parse_normal_method(v, p.estimator.settings.method)) fail("--estimator must be 'tip' or 'paper', got '" + std::string(v) + "'");
    } else if (a == "--roi") {
      const float half = static_cast<float>(0.5 * parse_number("--roi", v, 1e-3, 2));
      for (RoiSettings* r : {&p.estimator.paper.settings.roi, &p.estimator.tip.settings.roi}) r->half_x = r->half_y = half;
    } else if (a == "--normal-radius") p.estimator.paper.settings.local.radius = static_cast<float>(parse_number("--normal-radius", v, 1e-4, 1));
    else if (a == "--min-points") p.estimator.paper.settings.roi.min_points = static_cast<std::size_t>(parse_number("--min-points", v, 1, 1e8));
    else if (a == "--fit-radius") p.estimator.tip.settings.fit_radius = static_cast<float>(parse_number("--fit-radius", v, 1e-3, 1));
    else fail("unknown flag '" + a + "' (see --help)");
  }
  if (cam1_path.empty()) fail("--cam1 FILE is required (see --help)");
  if (rig_path.empty()) fail("--rig RIG.json is required (see --help)");
  if (!(p.crop.settings.z_min < p.crop.settings.z_max)) fail("--z-min must be below --z-max");

  io::RigConfig rig;
  if (const io::ReadResult r = io::read_rig_json_file(rig_path, rig); !r.ok) fail(rig_path + ": " + r.error);
  p.set_rig(rig.cam1_T_cam2, rig.cam1_T_probe);
  if (rig.probe_box_min && rig.probe_box_max) {
    p.probe_exclusion.settings.box_min_probe = *rig.probe_box_min;
    p.probe_exclusion.settings.box_max_probe = *rig.probe_box_max;
  }
  io::CloudData c1, c2;
  if (const io::ReadResult r = io::read_cloud_file(cam1_path, c1); !r.ok) fail(cam1_path + ": " + r.error);
  if (!cam2_path.empty()) {
    if (const io::ReadResult r = io::read_cloud_file(cam2_path, c2); !r.ok) fail(cam2_path + ": " + r.error);
  }
  std::printf("asee_normal %s: cam1 %s (%zu x %zu), cam2 %s (%zu x %zu), estimator '%s'\n", ASEE_VERSION_STRING,
              cam1_path.c_str(), c1.width, c1.height, cam2_path.empty() ? "-" : cam2_path.c_str(), c2.width, c2.height,
              to_string(p.estimator.settings.method));
  const PerceptionResult& r = p.process(c1.points, c2.points);
  const StageCounts& s = r.counts;
  std::printf("  z-crop: %zu -> %zu (cam1), %zu -> %zu (cam2); downsample: %zu, %zu; fused %zu; probe excluded -> %zu;"
              " voxels %zu; after outlier removal %zu\n",
              s.cam1_in, s.cam1_cropped, s.cam2_in, s.cam2_cropped, s.cam1_sampled, s.cam2_sampled, s.fused,
              s.after_probe_exclusion, s.after_voxel_grid, s.after_outlier_removal);
  const NormalEstimate& e = r.estimate;
  std::printf("  estimate: %s, %zu points in the ROI, %zu used, spread %.2f deg, %.2f ms\n", to_string(e.status),
              e.points_in_roi, e.points_used, e.spread_deg, r.timings.total * 1e3);
  std::printf(
      "{\"status\": \"%s\", \"normal_probe\": %s, \"normal_cam1\": %s, \"points_in_roi\": %zu, \"stage_counts\": "
      "{\"cam1_in\": %zu, \"cam2_in\": %zu, \"cam1_cropped\": %zu, \"cam2_cropped\": %zu, \"cam1_sampled\": %zu, "
      "\"cam2_sampled\": %zu, \"fused\": %zu, \"after_probe_exclusion\": %zu, \"after_voxel_grid\": %zu, "
      "\"after_outlier_removal\": %zu}}\n",
      to_string(e.status), e.valid() ? vec(e.normal_probe).c_str() : "null",
      e.valid() ? vec(e.normal_cam1).c_str() : "null", e.points_in_roi, s.cam1_in, s.cam2_in, s.cam1_cropped,
      s.cam2_cropped, s.cam1_sampled, s.cam2_sampled, s.fused, s.after_probe_exclusion, s.after_voxel_grid,
      s.after_outlier_removal);
  return e.valid() ? 0 : 2;
}
