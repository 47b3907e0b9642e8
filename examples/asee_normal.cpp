// SPDX-License-Identifier: MIT
// asee_normal: the perception pipeline on recorded captures. Reads one or two clouds (PCD
// organized or not, ascii/binary/binary_compressed; PLY; NumPy .npy N x 3 or H x W x 3, float32
// or float64), each in its own camera's frame, and the rig's transforms, then prints what each
// stage did and, on its last line, a JSON object with the probe normal.
// Exit codes: 0 valid estimate; 2 invalid estimate (the status says why); 1 bad input.
// It reaches its pipeline's settings only through their description (visit_perception_settings),
// so a pipeline with stages of your own in `Perception` below gets its stages' flags.
#include "tool_cli.hpp"
#include "tool_json.hpp"

#include <asee/io/cloud_file.hpp>
#include <asee/io/rig_json.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <asee/pipeline/perception_settings.hpp>
#include <asee/version.hpp>


#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <utility>

namespace {

constexpr const char* kTool = "asee_normal";
using Perception = asee::PerceptionPipeline<>;  // the paper's stages; any slot may be your own

/// A normal as a JSON list, rounded to 1e-6 (the precision the tool always printed), or null.
asee::tool::Json vec(const Eigen::Vector3f& v, bool valid) {
  if (!valid) return nullptr;
  asee::tool::Json a = asee::tool::Json::array();
  for (int i = 0; i < 3; ++i) a.push_back(std::round(static_cast<double>(v[i]) * 1e6) / 1e6);
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asee;
  namespace cli = asee::tool;
  std::string cam1_path, cam2_path, rig_path;
  Perception p;
  const auto settings = [&p](auto&& f) { visit_perception_settings(p, f); };

  CLI::App app{"asee_normal: the perception pipeline on recorded captures: the probe normal from one or two clouds",
               kTool};
  cli::configure(app);
  app.add_option("--cam1", cam1_path, "camera 1's cloud (.pcd, .ply, .npy), in camera 1's frame [m]")
      ->type_name("FILE")
      ->required();
  app.add_option("--cam2", cam2_path, "camera 2's cloud, in camera 2's frame [m] (optional)")->type_name("FILE");
  app.add_option("--rig", rig_path, "the rig's transforms, JSON (see below)")->type_name("FILE")->required();
  // Every perception setting, from its one description (asee/pipeline/perception_settings.hpp).
  cli::add_settings(app, settings, "Stage options");
  app.footer(
      "The rig JSON holds cam1_T_cam2 and cam1_T_probe (4x4 row-major nested lists) [m], optionally\n"
      "flange_T_probe, and probe_box_min / probe_box_max (3-vectors, probe frame) [m].\n"
      "Output: progress lines, then one JSON line:\n"
      "  {\"status\": \"ok\", \"normal_probe\": [x, y, z], \"normal_cam1\": [x, y, z], \"points_in_roi\": N,\n"
      "   \"stage_counts\": {...}}   (normals are null when the status is not ok)\n"
      "Exit: 0 valid estimate, 2 invalid estimate, 1 bad input (one line on stderr).");
  cli::parse(app, argc, argv);

  io::RigConfig rig;
  if (const io::ReadResult r = io::read_rig_json_file(rig_path, rig); !r.ok) cli::fail(kTool, r.error);  // it names the file
  if (p.set_rig(rig.cam1_T_cam2, rig.cam1_T_probe) != Status::kOk) cli::fail(kTool, rig_path + ": the transforms are not rigid motions");
  // The rig file's probe box, unless the command line gives one: the settings of those keys.
  if (rig.probe_box_min && rig.probe_box_max && app.count("--box-min") + app.count("--box-max") == 0) {
    for (const auto& [key, corner] : {std::pair{"probe_exclusion/box_min_probe", *rig.probe_box_min},
                                      std::pair{"probe_exclusion/box_max_probe", *rig.probe_box_max}}) {
      const bool found = with_setting(settings, key, [&corner](auto&& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, Eigen::Vector3f>) field = corner;
      });
      if (!found) std::printf("  the rig's %s is not a setting of this pipeline: ignored\n", key);
    }
  }
  if (const std::string why = validate_perception(p); !why.empty()) cli::fail(kTool, why + " (see --help)");
  io::CloudData c1, c2;
  if (const io::ReadResult r = io::read_cloud_file(cam1_path, c1); !r.ok) cli::fail(kTool, r.error);
  if (!cam2_path.empty()) {
    if (const io::ReadResult r = io::read_cloud_file(cam2_path, c2); !r.ok) cli::fail(kTool, r.error);
  }
  std::string method = "-";  // the estimator/method setting's name, when the estimator has one
  with_setting(settings, "estimator/method", [&method](auto&& field) {
    if constexpr (is_choice<decltype(field)>) method = field.name(field.value);
  });
  std::printf("asee_normal %s: cam1 %s (%zu x %zu), cam2 %s (%zu x %zu), estimator '%s'\n", ASEE_VERSION_STRING,
              cam1_path.c_str(), c1.width, c1.height, cam2_path.empty() ? "-" : cam2_path.c_str(), c2.width, c2.height,
              method.c_str());
  const PerceptionResult& r = p.process(c1.points, c2.points);
  const StageCounts& s = r.counts;
  std::printf("  z-crop: %zu -> %zu (cam1), %zu -> %zu (cam2); downsample: %zu, %zu; fused %zu; probe excluded -> %zu;"
              " voxels %zu; after outlier removal %zu\n",
              s.cam1_in, s.cam1_cropped, s.cam2_in, s.cam2_cropped, s.cam1_sampled, s.cam2_sampled, s.fused,
              s.after_probe_exclusion, s.after_voxel_grid, s.after_outlier_removal);
  const NormalEstimate& e = r.estimate;
  std::printf("  estimate: %s, %zu points in the ROI, %zu used, spread %.2f deg, %.2f ms\n", to_string(e.status),
              e.points_in_roi, e.points_used, e.spread_deg, r.timings.total * 1e3);

  asee::tool::Json out;
  out["status"] = to_string(e.status);
  out["normal_probe"] = vec(e.normal_probe, e.valid());
  out["normal_cam1"] = vec(e.normal_cam1, e.valid());
  out["points_in_roi"] = e.points_in_roi;
  out["stage_counts"] = asee::tool::Json::object();
  visit_counts(s, [&out](const char* name, std::size_t n) { out["stage_counts"][name] = n; });
  std::printf("%s\n", out.dump(-1, ' ', false, asee::tool::Json::error_handler_t::replace).c_str());
  return e.valid() ? 0 : 2;
}
