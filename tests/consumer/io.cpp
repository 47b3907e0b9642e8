// SPDX-License-Identifier: MIT
// Downstream smoke test of asee::io: reads a rig file from text, and refuses one with a key twice.
#include <asee/io/rig_json.hpp>

#include <cstdio>
#include <string>

int main() {
  const std::string I = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  const std::string T = "[[1, 0, 0, 0], [0, 1, 0, 0.12544], [0, 0, 1, 0], [0, 0, 0, 1]]";
  asee::io::RigConfig rig;
  const asee::io::ReadResult r = asee::io::read_rig_json("{\"cam1_T_cam2\": " + T + ", \"cam1_T_probe\": " + I + "}", rig);
  if (!r.ok || rig.cam1_T_cam2.translation().y() != 0.12544f) {
    std::fprintf(stderr, "consumer_io: %s\n", r.ok ? "wrong cam1_T_cam2" : r.error.c_str());
    return 1;
  }
  const asee::io::ReadResult twice =
      asee::io::read_rig_json("{\"cam1_T_cam2\": " + T + ", \"cam1_T_probe\": " + I + ", \"cam1_T_probe\": " + T + "}", rig);
  if (twice.ok) {
    std::fprintf(stderr, "consumer_io: a duplicate key was accepted\n");
    return 1;
  }
  std::printf("consumer_io: rig read; %s\n", twice.error.c_str());
  return 0;
}
