// SPDX-License-Identifier: MIT
// Fuzz-style robustness of every reader: each prefix of valid files, and seeded random mutations
// (byte flips, inserted digits, cut tails). A reader must return, never crash (run these under
// -fsanitize=address,undefined), give a one-line error on failure and a consistent cloud on success.
// ASEE_IO_MUTATIONS overrides the number of mutations per sample (default 1500).
#include <asee/io/npy.hpp>
#include <asee/io/pcd.hpp>
#include <asee/io/ply.hpp>
#include <asee/io/rig_json.hpp>

#include "io/io_test_util.hpp"

#include <cstdlib>
#include <functional>

namespace asee::io::test::robustness {  // one namespace a file: the test binary is one unity TU
namespace {

using Reader = std::function<ReadResult(const Bytes&, CloudData&)>;

struct Sample {
  std::string name;
  Bytes bytes;
  Reader read;
};

std::vector<Sample> samples() {
  const auto p = random_points(12, 40);
  const Reader pcd = [](const Bytes& b, CloudData& c) { return read_pcd(b.data(), b.size(), c); };
  const Reader ply = [](const Bytes& b, CloudData& c) { return read_ply(b.data(), b.size(), c); };
  const Reader npy = [](const Bytes& b, CloudData& c) { return read_npy(b.data(), b.size(), c); };
  const Reader rig = [](const Bytes& b, CloudData& c) {
    RigConfig cfg;
    c.clear();
    return read_rig_json(std::string(b.begin(), b.end()), cfg);
  };
  return {
      {"pcd ascii", make_pcd(p, 4, 3, PcdKind::kAscii, true), pcd},
      {"pcd binary", make_pcd(p, 4, 3, PcdKind::kBinary, true), pcd},
      {"pcd binary_compressed", make_pcd(p, 4, 3, PcdKind::kCompressed, true), pcd},
      {"pcd binary_compressed f8", make_pcd(p, 12, 1, PcdKind::kCompressed, false, true), pcd},
      {"ply ascii", make_ply(p, PlyKind::kAscii, true), ply},
      {"ply binary le", make_ply(p, PlyKind::kBinaryLe, true), ply},
      {"ply binary be", make_ply(p, PlyKind::kBinaryBe, true, true), ply},
      {"npy f4 grid", make_npy(npy_dict("<f4", false, "(3, 4, 3)"), npy_payload(p, 4)), npy},
      {"npy f8 v2 fortran", make_npy(npy_dict("<f8", true, "(12, 3)"), npy_payload(p, 8), 2), npy},
      {"rig json",
       bytes("{\"cam1_T_cam2\": [[1, 0, 0, 0], [0, 1, 0, 0.12544], [0, 0, 1, 0], [0, 0, 0, 1]], \"cam1_T_probe\": "
             "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.179], [0, 0, 0, 1]], \"probe_box_min\": [-1, -1, -1], "
             "\"probe_box_max\": [1, 1, 1.5e0], \"s\": \"a\\u00e9\\n\", \"x\": [true, false, null, {}]}"),
       rig},
  };
}

void check(const Sample& s, const Bytes& b, const std::string& what) {
  CloudData c;
  const ReadResult r = s.read(b, c);
  if (r.ok) {
    EXPECT_TRUE(r.error.empty()) << what;
    if (s.name != "rig json") {
      EXPECT_EQ(c.points.size(), c.width * c.height) << what;
    }
  } else {
    ASSERT_FALSE(r.error.empty()) << what;
    ASSERT_EQ(r.error.find('\n'), std::string::npos) << what << ": " << r.error;
    EXPECT_TRUE(c.points.empty()) << what;
  }
}

TEST(Robustness, ValidSamplesRead) {
  for (const Sample& s : samples()) {
    CloudData c;
    const ReadResult r = s.read(s.bytes, c);
    EXPECT_TRUE(r.ok) << s.name << ": " << r.error;
  }
}

TEST(Robustness, EveryPrefix) {
  for (const Sample& s : samples())
    for (std::size_t n = 0; n < s.bytes.size(); ++n)
      check(s, Bytes(s.bytes.begin(), s.bytes.begin() + static_cast<long>(n)), s.name + " prefix " + std::to_string(n));
}

TEST(Robustness, SeededMutations) {
  std::size_t count = 1500;
  if (const char* env = std::getenv("ASEE_IO_MUTATIONS")) count = static_cast<std::size_t>(std::strtoul(env, nullptr, 10));
  const char* inserts[] = {"9", "99999999999", "-1", "18446744073709551616", " ", "\n", "nan", "[", "{", "\"", ",",
                           "e999", "0", "\xff", "binary", "list uchar int q", "1e-400"};
  std::uint32_t seed = 1234;
  for (const Sample& s : samples()) {
    std::mt19937 rng(seed++);
    for (std::size_t k = 0; k < count; ++k) {
      Bytes b = s.bytes;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !b.empty(); ++e) {
        const std::size_t at = rng() % b.size();
        switch (rng() % 5) {
          case 0: b[at] = static_cast<std::uint8_t>(rng()); break;
          case 1: b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
          case 2: {
            const std::string ins = inserts[rng() % (sizeof inserts / sizeof inserts[0])];
            b.insert(b.begin() + static_cast<long>(at), ins.begin(), ins.end());
            break;
          }
          case 3: b.erase(b.begin() + static_cast<long>(at)); break;
          default: b.resize(at); break;
        }
      }
      check(s, b, s.name + " mutation " + std::to_string(k) + " (seed " + std::to_string(seed - 1) + ")");
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

}  // namespace
}  // namespace asee::io::test::robustness
