// SPDX-License-Identifier: MIT
// asee_normal as a user runs it: captures written in every supported format from the simulated
// rig (a plane of known tilt), real captures of the A-SEE 2.0 device, and bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <asee/pipeline/perception_settings.hpp>

#include "io/io_test_util.hpp"
#include "support/data_dir.hpp"
#include "support/rig_scenes.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

using namespace asee;
namespace iot = asee::io::test;
namespace fs = std::filesystem;

namespace {

struct ToolRun {
  int rc = -1;
  std::string out, err_first_line;
  nlohmann::json json;  ///< the last stdout line, parsed
  bool json_ok = false;
};

fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() / ("asee_normal_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

ToolRun run(const std::string& args) {
  const fs::path err = work_dir() / "stderr.txt";
  const std::string cmd = std::string(ASEE_NORMAL_BIN) + " " + args + " 2>" + err.string();
  ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err);
  std::getline(e, r.err_first_line);
  std::string more;
  EXPECT_FALSE(std::getline(e, more)) << "stderr has more than one line: " << more;
  const auto last_nl = r.out.find_last_of('\n', r.out.size() >= 2 ? r.out.size() - 2 : 0);
  const std::string last = r.out.substr(last_nl == std::string::npos ? 0 : last_nl + 1);
  r.json = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  r.json_ok = r.json.is_object();
  return r;
}

Eigen::Vector3d vec3(const nlohmann::json& v) {
  return Eigen::Vector3d(v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>());
}

void write(const fs::path& p, const iot::Bytes& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::string rig_json() {
  const test::RigFrames rig;
  auto m = [](const Eigen::Isometry3f& T) {
    std::string s = "[";
    for (int r = 0; r < 4; ++r) {
      s += r ? ", [" : "[";
      for (int c = 0; c < 4; ++c) s += (c ? ", " : "") + std::to_string(T.matrix()(r, c));
      s += "]";
    }
    return s + "]";
  };
  return "{\"cam1_T_cam2\": " + m(rig.cam1_T_cam2) + ", \"cam1_T_probe\": " + m(rig.cam1_T_probe) + "}";
}

// A plane tilted 20 deg under the probe, rendered by both simulated D405s.
struct Capture {
  OrganizedCloud c1, c2;
  Eigen::Vector3d truth;
  Capture() {
    sim::Scene scene;
    truth = test::tilted_normal_probe(20.0, {1, 2, 0});
    test::add_plane_under_tip(scene, truth);
    test::render_pair(scene, c1, c2, 9, 424, 240);
  }
};

std::vector<Eigen::Vector3f> finite(const OrganizedCloud& c) {
  std::vector<Eigen::Vector3f> v;
  for (const auto& p : c.points)
    if (p.allFinite()) v.push_back(p);
  return v;
}

}  // namespace

TEST(AseeNormal, EveryFormatGivesTheTrueNormal) {
  static const Capture cap;
  const fs::path d = work_dir();
  std::ofstream(d / "rig.json") << rig_json();
  write(d / "cam1_org_bin.pcd", iot::make_pcd(cap.c1.points, cap.c1.width, cap.c1.height, iot::PcdKind::kBinary));
  write(d / "cam1_org_lzf.pcd", iot::make_pcd(cap.c1.points, cap.c1.width, cap.c1.height, iot::PcdKind::kCompressed));
  const auto f1 = finite(cap.c1), f2 = finite(cap.c2);
  write(d / "cam1_ascii.pcd", iot::make_pcd(f1, f1.size(), 1, iot::PcdKind::kAscii));
  write(d / "cam2_bin.ply", iot::make_ply(f2, iot::PlyKind::kBinaryLe));
  write(d / "cam2_ascii.ply", iot::make_ply(f2, iot::PlyKind::kAscii));
  write(d / "cam2_f4.npy", iot::make_npy(iot::npy_dict("<f4", false, "(" + std::to_string(f2.size()) + ", 3)"),
                                            iot::npy_payload(f2, 4)));
  write(d / "cam2_f8.npy", iot::make_npy(iot::npy_dict("<f8", false, "(" + std::to_string(f2.size()) + ", 3)"),
                                            iot::npy_payload(f2, 8)));
  const std::string rig = " --rig " + (d / "rig.json").string();
  for (const char* c1 : {"cam1_org_bin.pcd", "cam1_org_lzf.pcd", "cam1_ascii.pcd"}) {
    for (const char* c2 : {"cam2_bin.ply", "cam2_ascii.ply", "cam2_f4.npy", "cam2_f8.npy"}) {
      for (const char* est : {"tip", "paper"}) {
        const ToolRun r = run("--cam1 " + (d / c1).string() + " --cam2 " + (d / c2).string() + rig + " --estimator " + est);
        ASSERT_EQ(r.rc, 0) << c1 << " " << c2 << " " << r.err_first_line << "\n" << r.out;
        ASSERT_TRUE(r.json_ok) << r.out;
        EXPECT_EQ(r.json.at("status"), "ok");
        const Eigen::Vector3d n = vec3(r.json.at("normal_probe"));
        EXPECT_LT(test::angle_deg(n, cap.truth), 0.5) << c1 << " " << c2 << " " << est;
        EXPECT_GT(r.json.at("points_in_roi").get<double>(), 300);
        EXPECT_EQ(r.json.at("stage_counts").at("cam1_in").get<std::size_t>(),
                  std::string(c1).find("org") != std::string::npos ? cap.c1.points.size() : f1.size());
      }
    }
  }
  // One camera only.
  const ToolRun one = run("--cam1 " + (d / "cam1_org_bin.pcd").string() + rig);
  EXPECT_EQ(one.rc, 0) << one.err_first_line;
}

TEST(AseeNormal, InvalidEstimateExitsTwoWithTheReason) {
  const fs::path d = work_dir();
  std::ofstream(d / "rig.json") << rig_json();
  // Points far from the probe axis: the ROI is empty.
  std::vector<Eigen::Vector3f> far;
  for (int i = 0; i < 500; ++i) far.emplace_back(0.5f + 0.001f * static_cast<float>(i % 20), 0.5f + 0.001f * static_cast<float>(i / 20), 0.2f);
  write(d / "far.ply", iot::make_ply(far, iot::PlyKind::kAscii));
  const ToolRun r = run("--cam1 " + (d / "far.ply").string() + " --rig " + (d / "rig.json").string());
  EXPECT_EQ(r.rc, 2) << r.out;
  ASSERT_TRUE(r.json_ok);
  EXPECT_EQ(r.json.at("status"), "empty_roi");
  EXPECT_TRUE(r.json.at("normal_probe").is_null());  // never an invented normal
  EXPECT_TRUE(r.json.at("normal_cam1").is_null());
}

TEST(AseeNormal, BadInputIsOneLineAndExitOne) {
  const fs::path d = work_dir();
  std::ofstream(d / "rig.json") << rig_json();
  std::ofstream(d / "garbled.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nthis is not a pcd";
  std::ofstream(d / "bad_rig.json") << "{\"cam1_T_cam2\": [[1, 0, 0]]}";
  std::ofstream(d / "points.xyz") << "0 0 0\n";
  const std::string rig = " --rig " + (d / "rig.json").string();
  struct Case {
    std::string args, stderr_contains;
  };
  const Case cases[] = {
      {"--cam1 " + (d / "missing.pcd").string() + rig, "missing.pcd"},
      {"--cam1 " + (d / "garbled.pcd").string() + rig, "garbled.pcd"},
      {"--cam1 " + (d / "points.xyz").string() + rig, "points.xyz"},
      {"--cam1 " + (d / "garbled.pcd").string() + " --rig " + (d / "bad_rig.json").string(), "bad_rig.json"},
      {"--cam1 x.pcd", "--rig"},
      {rig, "--cam1"},
      {"--cam1 a.pcd" + rig + " --leaf -1", "--leaf: expects a number in (0, 1], got '-1'"},
      {"--cam1 a.pcd" + rig + " --leaf nan", "--leaf: expects a number in (0, 1], got 'nan'"},
      {"--cam1 a.pcd" + rig + " --leaf 0.01m", "got '0.01m'"},
      {"--cam1 a.pcd" + rig + " --sor-k -3", "--sor-k: expects an integer in [1, 1000], got '-3'"},
      {"--cam1 a.pcd" + rig + " --sor-k 3.7", "--sor-k: expects an integer in [1, 1000], got '3.7'"},
      {"--cam1 a.pcd" + rig + " --z-min 0.3 --z-max 0.2", "z_crop/z_min must be below z_crop/z_max"},
      {"--cam1 a.pcd" + rig + " --estimator magic", "--estimator: must be 'tip' or 'paper', got 'magic'"},
      {"--cam1 a.pcd" + rig + " --bogus 1", "unknown option '--bogus'"},
      {"--cam a.pcd" + rig, "unknown option '--cam'"},  // the typo, not "--cam1 is required"
      {"--cam1 a.pcd" + rig + " b.pcd", "unexpected argument 'b.pcd'"},
      {"--cam1", "--cam1: 1 required FILE missing"},
      // The rules between settings (validate_perception), after the ranges.
      {"--cam1 a.pcd" + rig + " --connect-radius 0.006", "tip/connect_radius must be at least 2 voxel_grid/leaf"},
      {"--cam1 a.pcd" + rig + " --box-min 0.1 0 0", "probe_exclusion/box_min_probe must not exceed box_max_probe"},
      {"--cam1 a.pcd" + rig + " --box-min 0 0", "--box-min"},  // three numbers
      {"--cam1 a.pcd" + rig + " --roi-precrop maybe", "--roi-precrop"},
  };
  for (const Case& c : cases) {
    const ToolRun r = run(c.args);
    EXPECT_EQ(r.rc, 1) << c.args;
    EXPECT_EQ(r.err_first_line.rfind("asee_normal: ", 0), 0u) << r.err_first_line;
    EXPECT_NE(r.err_first_line.find(c.stderr_contains), std::string::npos) << c.args << " -> " << r.err_first_line;
  }
  for (const char* h : {"--help", "-h", "--cam1 a.pcd --help"}) {
    const ToolRun help = run(h);
    EXPECT_EQ(help.rc, 0) << h;
    for (const char* flag : {"--cam1", "--cam2", "--rig", "--z-min", "--leaf", "--sor-k", "--estimator", "[m]"})
      EXPECT_NE(help.out.find(flag), std::string::npos) << h << ": " << flag;
  }
  // The defaults shown are the library's.
  const ToolRun help = run("--help");
  EXPECT_NE(help.out.find("=0.004"), std::string::npos) << help.out;   // --leaf
  EXPECT_NE(help.out.find("=35000"), std::string::npos) << help.out;   // --max-points
  EXPECT_NE(help.out.find("=24301"), std::string::npos) << help.out;   // --seed
  // Every described setting with a flag is offered, with its unit and its default.
  asee::PerceptionPipeline<> defaults;
  asee::visit_perception_settings(defaults, [&help](const asee::SettingInfo& info, const auto&) {
    if (info.flag == nullptr) return;
    EXPECT_NE(help.out.find(std::string("--") + info.flag + " "), std::string::npos) << info.key;
    if (*info.unit) {
      EXPECT_NE(help.out.find(std::string("[") + info.unit + "]"), std::string::npos) << info.key;
    }
  });
  // A repeated option takes its last value, as before.
  const ToolRun twice = run("--cam1 " + (d / "missing.pcd").string() + " --cam1 " + (d / "garbled.pcd").string() + rig);
  EXPECT_EQ(twice.rc, 1);
  EXPECT_NE(twice.err_first_line.find("garbled.pcd"), std::string::npos) << twice.err_first_line;
}

TEST(AseeNormal, RealAsee2DeviceCapture) {
  const auto c1 = asee_data_path("asee2/example_cam1_pcd.npy"), c2 = asee_data_path("asee2/example_cam2_pcd.npy"),
             rig = asee_data_path("asee2/rig.json");
  if (!c1 || !c2 || !rig) GTEST_SKIP() << asee_data_skip_reason("asee2/example_cam1_pcd.npy");
  Eigen::Vector3d n[2];
  int i = 0;
  for (const char* est : {"tip", "paper"}) {
    const ToolRun r = run("--cam1 " + *c1 + " --cam2 " + *c2 + " --rig " + *rig + " --estimator " + est);
    ASSERT_EQ(r.rc, 0) << r.err_first_line << r.out;
    ASSERT_TRUE(r.json_ok);
    n[i] = vec3(r.json.at("normal_probe"));
    EXPECT_NEAR(n[i].norm(), 1.0, 1e-5);
    EXPECT_GE(n[i].z(), 0.0);  // eq. (1)
    EXPECT_EQ(r.json.at("stage_counts").at("cam1_in"), 58475);
    EXPECT_EQ(r.json.at("stage_counts").at("cam2_in"), 52624);
    ++i;
  }
  // The device looks at a gently curved surface: both estimators agree within a few degrees.
  EXPECT_LT(test::angle_deg(n[0], n[1]), 5.0);
}
