// SPDX-License-Identifier: MIT
// The reference app's side-by-side table (paper vs this run vs goal), printed and as Markdown.
// (Its JSON summary is written with nlohmann_json in asee_reference_app.cpp.)
#pragma once

#include "app/progress.hpp"

#include <asee/metrics/stats.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace asee::app {

struct Row {
  std::string what, paper, ours, goal;
  bool met = true;
};

/// Pads to `width` characters, counting UTF-8 code points (the table uses "±").
inline std::string pad(const std::string& s, std::size_t width) {
  std::size_t chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;
  return chars >= width ? s + " " : s + std::string(width - chars, ' ');
}

inline void print_table(const std::vector<Row>& rows) {
  std::printf("\n%s%s%s%s\n", pad("experiment", 36).c_str(), pad("paper", 16).c_str(), pad("asee (simulated)", 20).c_str(),
              "goal");
  std::printf("%s\n", std::string(104, '-').c_str());
  for (const Row& r : rows)
    std::printf("%s%s%s%s%s\n", pad(r.what, 36).c_str(), pad(r.paper, 16).c_str(), pad(r.ours, 20).c_str(),
                pad(r.goal, 30).c_str(), r.goal.empty() ? "" : (r.met ? "met" : "NOT MET"));
  std::printf("\n");
}

/// The same table as Markdown (the README shows it, pasted by examples/update_readme_results.py).
inline void write_markdown(const std::vector<Row>& rows, const std::string& path, const std::string& caption) {
  std::ofstream f(path);
  f << caption << "\n\n| experiment | paper | asee (simulated) | goal | |\n|---|---|---|---|---|\n";
  for (const Row& r : rows)
    f << "| " << r.what << " | " << r.paper << " | " << r.ours << " | " << r.goal << " | "
      << (r.goal.empty() ? "" : (r.met ? "met" : "NOT MET")) << " |\n";
}

}  // namespace asee::app
