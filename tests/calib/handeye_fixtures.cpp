// SPDX-License-Identifier: MIT
// asee_handeye_fixtures: test helper for the asee_handeye tool tests.
//   asee_handeye_fixtures gen DIR            writes good.txt (20 noise-free pairs from the known X),
//                                            good_expected.txt (X, 16 numbers) and the bad files
//   asee_handeye_fixtures check EXPECTED OUT checks OUT's last line (JSON, read with nlohmann_json):
//                                            flange_T_cam within 1e-9 of EXPECTED, "pairs": 20,
//                                            residuals below 1e-9
#include "calib/hand_eye_fixture.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

int gen(const std::string& dir) {
  using asee_test::HandEyeCase;
  const HandEyeCase good = asee_test::make_hand_eye_case(2024, 20);
  bool ok = asee_test::write_hand_eye_file(dir + "/good.txt", good, "20 noise-free pairs from known_flange_T_cam()");
  {
    std::FILE* f = std::fopen((dir + "/good_expected.txt").c_str(), "w");
    if (f == nullptr) return 1;
    asee_test::write_matrix(f, good.flange_T_cam.matrix());
    std::fprintf(f, "\n");
    ok = std::fclose(f) == 0 && ok;
  }
  HandEyeCase three = good;  // two pairs only
  three.base_T_flange.resize(2);
  three.cam_T_target.resize(2);
  ok = asee_test::write_hand_eye_file(dir + "/two_pairs.txt", three) && ok;
  ok = asee_test::write_hand_eye_file(dir + "/parallel_axes.txt", asee_test::make_parallel_axes_case(7, 10)) && ok;
  HandEyeCase bad = good;
  bad.base_T_flange[4].linear() *= 1.001;  // scaled rotation: pair 5: file line 6 (1 header line)
  ok = asee_test::write_hand_eye_file(dir + "/nonrigid_rotation.txt", bad) && ok;
  bad = good;
  bad.cam_T_target[2].matrix()(3, 2) = 0.25;  // pair 3: line 4
  ok = asee_test::write_hand_eye_file(dir + "/nonrigid_last_row.txt", bad) && ok;
  // Text edits of good.txt: a non-numeric token on line 4, a short line 6.
  std::ifstream in(dir + "/good.txt");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  if (lines.size() < 8) return 1;
  auto write_lines = [&dir](const std::string& name, const std::vector<std::string>& ls) {
    std::ofstream out(dir + "/" + name);
    for (const auto& l : ls) out << l << "\n";
    return static_cast<bool>(out);
  };
  std::vector<std::string> l2 = lines;
  l2[3] += " 1.0abc";
  ok = write_lines("non_numeric.txt", l2) && ok;
  l2 = lines;
  l2[5] = l2[5].substr(0, l2[5].rfind(' '));
  ok = write_lines("wrong_count.txt", l2) && ok;
  return ok ? 0 : 1;
}

std::vector<double> numbers_in(const std::string& s) {
  std::vector<double> v;
  std::string clean = s;
  for (char& ch : clean) {
    if (ch == '[' || ch == ']' || ch == ',' || ch == '{' || ch == '}' || ch == ':') ch = ' ';
  }
  std::istringstream ss(clean);
  for (std::string tok; ss >> tok;) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end != tok.c_str() && *end == '\0') v.push_back(x);
  }
  return v;
}

int check(const std::string& expected_path, const std::string& out_path) {
  std::ifstream e(expected_path), o(out_path);
  std::string exp_line, last, l;
  std::getline(e, exp_line);
  while (std::getline(o, l)) {
    if (!l.empty()) last = l;
  }
  const std::vector<double> X = numbers_in(exp_line);
  const nlohmann::json j = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  auto number = [&j](const char* key) { return j.contains(key) && j[key].is_number(); };
  if (X.size() != 16 || !j.is_object() || !number("rotation_residual_rad") || !number("translation_residual_m") ||
      !number("pairs") || !j.contains("flange_T_cam") || !j["flange_T_cam"].is_array() ||
      j["flange_T_cam"].size() != 16) {
    std::fprintf(stderr, "check: last line is not the expected JSON: %s\n", last.c_str());
    return 1;
  }
  for (int i = 0; i < 16; ++i) {
    const nlohmann::json& m = j["flange_T_cam"][static_cast<std::size_t>(i)];
    const double M = m.is_number() ? m.get<double>() : std::nan("");
    if (!(std::abs(M - X[i]) <= 1e-9)) {
      std::fprintf(stderr, "check: flange_T_cam[%d] = %.17g, expected %.17g\n", i, M, X[i]);
      return 1;
    }
  }
  const double rr = j["rotation_residual_rad"], tr = j["translation_residual_m"];
  if (!(rr < 1e-9 && tr < 1e-9 && j["pairs"] == 20)) {
    std::fprintf(stderr, "check: residuals %g %g or pairs %s wrong\n", rr, tr, j["pairs"].dump().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "gen") return gen(argv[2]);
  if (argc == 4 && std::string(argv[1]) == "check") return check(argv[2], argv[3]);
  std::fprintf(stderr, "usage: asee_handeye_fixtures gen DIR | check EXPECTED OUTPUT\n");
  return 2;
}
