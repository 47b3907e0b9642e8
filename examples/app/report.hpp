// SPDX-License-Identifier: MIT
// The reference app's outputs: the side-by-side table (paper vs this run vs goal) and the JSON
// summary. Every JSON value is a number; a metric that could not be measured fails the run
// instead of being written.
#pragma once

#include "app/progress.hpp"

#include <asee/metrics/stats.hpp>

#include <cmath>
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

/// Minimal JSON object writer for nested objects of numbers.
class JsonWriter {
 public:
  void begin(const std::string& key) {
    sep();
    s_ += "\"" + key + "\": {";
    first_ = true;
  }
  void end() {
    s_ += "}";
    first_ = false;
  }
  bool number(const std::string& key, double v) {
    if (!std::isfinite(v)) return false;
    sep();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    s_ += "\"" + key + "\": " + buf;
    return true;
  }
  void integer(const std::string& key, long long v) {
    sep();
    s_ += "\"" + key + "\": " + std::to_string(v);
  }
  std::string str() const { return "{" + s_ + "}"; }

 private:
  void sep() {
    if (!first_) s_ += ", ";
    first_ = false;
  }
  std::string s_;
  bool first_ = true;
};

}  // namespace asee::app
