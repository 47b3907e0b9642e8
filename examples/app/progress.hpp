// SPDX-License-Identifier: MIT
// Terminal progress of the reference app: one line per event, prefixed with the experiment.
#pragma once

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>

namespace asee::app {

inline std::string fmt(double v, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v;
  return s.str();
}

class Progress {
 public:
  bool quiet = false;
  void line(const std::string& tag, const std::string& what) const {
    if (quiet) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::printf("[%6.1f s] %-5s %s\n", wall, tag.c_str(), what.c_str());
    std::fflush(stdout);
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace asee::app
