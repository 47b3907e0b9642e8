// SPDX-License-Identifier: MIT
// asee_handeye FILE: Park–Martin eye-in-hand calibration (paper Sec. II-B) from a text file.
// Each non-comment line: 16 numbers of base_T_flange (row-major, [m]) then 16 numbers of
// cam_T_target (row-major, [m]), whitespace-separated; lines starting with # and blank lines are
// skipped. The last output line is a JSON object:
//   {"flange_T_cam": [16 numbers, row-major], "rotation_residual_rad": x, "translation_residual_m": y, "pairs": n}
// Bad input prints one line "asee_handeye: <what> (line N)" on stderr and exits 1.
#include "tool_cli.hpp"
#include "tool_json.hpp"

#include <asee/calib/hand_eye.hpp>


#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr const char* kTool = "asee_handeye";

[[noreturn]] void die(const std::string& what, std::size_t line = 0) {
  asee::tool::fail(kTool, line > 0 ? what + " (line " + std::to_string(line) + ")" : what);
}

bool parse_double(const std::string& tok, double& out) {
  errno = 0;
  char* end = nullptr;
  out = std::strtod(tok.c_str(), &end);
  return end != tok.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(out);
}

Eigen::Isometry3d to_isometry(const double* v, const char* name, std::size_t line) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[4 * r + c];
  std::string what;
  if (!asee::ok(asee::check_rigid_transform(M, 1e-6, &what))) die(std::string(name) + ": " + what, line);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = M;
  T.matrix().row(3) << 0, 0, 0, 1;
  return T;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  CLI::App app{"asee_handeye: Park-Martin eye-in-hand calibration AX = XB (all pose pairs i < j)", kTool};
  asee::tool::configure(app);
  app.add_option("FILE", path, "the pose pairs, one per line (see below)")->required();
  app.footer(
      "FILE: one pose pair per line: 16 numbers of base_T_flange (row-major) then 16 numbers of\n"
      "  cam_T_target (row-major), separated by whitespace; translations [m]. Lines starting with #\n"
      "  are comments. At least 3 pairs, rotating about at least two non-parallel axes.\n"
      "Output (last line): {\"flange_T_cam\": [16 numbers, row-major], \"rotation_residual_rad\": x,\n"
      "  \"translation_residual_m\": y, \"pairs\": n}\n"
      "Exit status 1 with one line on stderr on bad input.");
  asee::tool::parse(app, argc, argv);

  std::ifstream in(path);
  if (!in) die("cannot open '" + path + "'");

  std::vector<Eigen::Isometry3d> base_T_flange, cam_T_target;
  std::vector<std::size_t> line_of_pair;
  std::string text;
  std::size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::size_t first = text.find_first_not_of(" \t\r\f\v");
    if (first == std::string::npos || text[first] == '#') continue;
    std::istringstream ss(text);
    std::vector<double> v;
    std::string tok;
    while (ss >> tok) {
      double x = 0.0;
      if (!parse_double(tok, x)) die("non-numeric token '" + tok + "'", line);
      v.push_back(x);
    }
    if (v.size() != 32) die("expected 32 numbers, got " + std::to_string(v.size()), line);
    base_T_flange.push_back(to_isometry(v.data(), "base_T_flange", line));
    cam_T_target.push_back(to_isometry(v.data() + 16, "cam_T_target", line));
    line_of_pair.push_back(line);
  }
  if (in.bad()) die("read error on '" + path + "'");
  if (base_T_flange.size() < 3) {
    die("fewer than 3 pose pairs (" + std::to_string(base_T_flange.size()) + " read)");
  }

  const asee::HandEyeResult r = asee::solve_hand_eye_park_martin(base_T_flange, cam_T_target);
  if (!asee::ok(r.status)) die(std::string(asee::to_string(r.status)) + ": " + r.message);

  std::printf("asee_handeye: %zu pose pairs, %zu relative motions, axis spread %.2f deg\n", r.poses, r.motions,
              r.axis_spread_rad * asee::kDegPerRad<double>);
  asee::tool::Json out;
  out["flange_T_cam"] = asee::tool::Json::array();
  for (int i = 0; i < 16; ++i) out["flange_T_cam"].push_back(r.flange_T_cam.matrix()(i / 4, i % 4));
  out["rotation_residual_rad"] = r.rotation_residual_rad;
  out["translation_residual_m"] = r.translation_residual_m;
  out["pairs"] = r.poses;
  std::printf("%s\n", out.dump().c_str());  // doubles round-trip exactly
  return 0;
}
