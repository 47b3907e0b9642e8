// SPDX-License-Identifier: MIT
// read_file_bytes and read_cloud_file: dispatch on the extension (case-insensitive) and one-line
// errors for unknown extensions, missing, empty and over-cap files, directories.
#include <asee/io/cloud_file.hpp>
#include <asee/io/rig_json.hpp>

#include "io/io_test_util.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace asee::io::test::cloud_file {  // one namespace a file: the test binary is one unity TU
namespace {

class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() / ("asee_io_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const Bytes& b) const {
    const std::string p = (path_ / name).string();
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    return p;
  }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

TEST(ReadFileBytes, ReadsWholeFileAndEnforcesCap) {
  TempDir dir;
  Bytes big(3 << 20);  // spans several read chunks
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>(i * 7);
  const std::string p = dir.write("big.bin", big);
  Bytes got;
  ReadResult r = read_file_bytes(p, got);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(got, big);
  r = read_file_bytes(p, got, big.size());
  EXPECT_TRUE(r.ok) << r.error;
  r = read_file_bytes(p, got, big.size() - 1);
  expect_one_line_error(r, "cap");
  EXPECT_TRUE(got.empty());
  const std::string e = dir.write("empty.bin", {});
  r = read_file_bytes(e, got);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(got.empty());
  r = read_file_bytes(dir.path() + "/missing.bin", got);
  expect_one_line_error(r, "missing");
  EXPECT_NE(r.error.find("No such file"), std::string::npos) << r.error;
  expect_one_line_error(read_file_bytes(dir.path(), got), "directory");
}

TEST(CloudFile, DispatchesOnExtensionCaseInsensitively) {
  TempDir dir;
  const auto pts = random_points(9, 30);
  const std::vector<std::pair<std::string, Bytes>> files = {
      {"a.pcd", make_pcd(pts, 9, 1, PcdKind::kBinary)},
      {"b.PCD", make_pcd(pts, 9, 1, PcdKind::kCompressed)},
      {"c.Ply", make_ply(pts, PlyKind::kBinaryLe)},
      {"d.npy", make_npy(npy_dict("<f4", false, "(9, 3)"), npy_payload(pts, 4))},
      {"dir.v2/e.NPY", make_npy(npy_dict("<f8", false, "(9, 3)"), npy_payload(pts, 8), 2)},
  };
  std::filesystem::create_directories(dir.path() + "/dir.v2");
  for (const auto& [name, b] : files) {
    const std::string p = dir.write(name, b);
    CloudData c;
    const ReadResult r = read_cloud_file(p, c);
    ASSERT_TRUE(r.ok) << name << ": " << r.error;
    EXPECT_TRUE(same_points(c.points, pts)) << name;
  }
  CloudData c;
  EXPECT_TRUE(read_pcd_file(dir.path() + "/a.pcd", c).ok);
  EXPECT_TRUE(read_ply_file(dir.path() + "/c.Ply", c).ok);
  EXPECT_TRUE(read_npy_file(dir.path() + "/d.npy", c).ok);
}

TEST(CloudFile, ClearErrors) {
  TempDir dir;
  CloudData c;
  ReadResult r = read_cloud_file(dir.write("x.xyz", bytes("1 2 3\n")), c);
  expect_one_line_error(r, "xyz");
  EXPECT_NE(r.error.find("unknown extension"), std::string::npos) << r.error;
  expect_one_line_error(read_cloud_file(dir.path() + "/noext", c), "noext");
  expect_one_line_error(read_cloud_file(dir.path() + "/dir.d/noext", c), "dot in dir");
  r = read_cloud_file(dir.path() + "/missing.pcd", c);
  expect_one_line_error(r, "missing");
  EXPECT_NE(r.error.find("missing.pcd"), std::string::npos) << r.error;
  r = read_cloud_file(dir.write("empty.npy", {}), c);
  expect_one_line_error(r, "empty");
  EXPECT_NE(r.error.find("empty"), std::string::npos) << r.error;
  r = read_cloud_file(dir.write("bad.ply", bytes("ply\nformat ascii 1.0\nend_header\n")), c);
  expect_one_line_error(r, "bad ply");
  EXPECT_NE(r.error.find("bad.ply"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("ply:"), std::string::npos) << r.error;
  RigConfig cfg;
  expect_one_line_error(read_rig_json_file(dir.path() + "/nope.json", cfg), "rig missing");
  expect_one_line_error(read_rig_json_file(dir.write("r.json", bytes("{")), cfg), "rig bad");
  const std::string nl = dir.write("new\nline.pcd", bytes("junk"));  // a path with a newline stays one line
  expect_one_line_error(read_cloud_file(nl, c), "newline path");
}

}  // namespace
}  // namespace asee::io::test::cloud_file
