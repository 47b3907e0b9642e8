// SPDX-License-Identifier: MIT
// read_ply on hand-made buffers: ascii, binary little- and big-endian, float/double/integer
// coordinates, elements before the vertices skipped, list properties skipped, and rejections.
#include <asee/io/ply.hpp>

#include "io/io_test_util.hpp"

namespace asee::io::test::ply {  // one namespace a file: the test binary is one unity TU
namespace {

ReadResult read(const Bytes& b, CloudData& out) { return read_ply(b.data(), b.size(), out); }
ReadResult read(const std::string& s, CloudData& out) { return read(bytes(s), out); }

TEST(Ply, RoundTripEveryFormat) {
  const auto pts = random_points(25, 20);
  for (PlyKind kind : {PlyKind::kAscii, PlyKind::kBinaryLe, PlyKind::kBinaryBe})
    for (bool extras : {false, true})
      for (bool doubles : {false, true}) {
        CloudData c;
        const ReadResult r = read(make_ply(pts, kind, extras, doubles), c);
        const std::string what = "kind " + std::to_string(static_cast<int>(kind)) + " extras " + std::to_string(extras) +
                                 " doubles " + std::to_string(doubles);
        ASSERT_TRUE(r.ok) << what << ": " << r.error;
        EXPECT_EQ(c.width, 25u);
        EXPECT_EQ(c.height, 1u);
        EXPECT_TRUE(same_points(c.points, pts)) << what;
      }
}

TEST(Ply, IntegerCoordinatesCrLfAndTypeAliases) {
  Bytes b = bytes("ply\r\nformat binary_little_endian 1.0\r\nobj_info x\r\nelement vertex 2\r\nproperty int16 x\r\n"
                  "property uint y\r\nproperty char z\r\nend_header\r\n");
  for (int i = 0; i < 2; ++i) {
    append_le<std::int16_t>(b, static_cast<std::int16_t>(-300 + i));
    append_le<std::uint32_t>(b, 70000u + static_cast<std::uint32_t>(i));
    b.push_back(static_cast<std::uint8_t>(-5 + i));
  }
  CloudData c;
  ReadResult r = read(b, c);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(-300, 70000, -5));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(-299, 70001, -4));
  r = read(std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float z\nproperty float y\nproperty float x\n"
                       "end_header\n1 2 nan\n"),
           c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.points[0].z(), 1.0f);
  EXPECT_TRUE(std::isnan(c.points[0].x()));
}

TEST(Ply, RejectsMalformed) {
  const std::string v = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
  const std::vector<std::string> bad = {
      "",
      "plyx\nformat ascii 1.0\n" + v + "end_header\n1 2 3\n4 5 6\n",
      "ply\n" + v + "end_header\n1 2 3\n4 5 6\n",                                   // no format
      "ply\nformat ascii 2.0\n" + v + "end_header\n1 2 3\n4 5 6\n",                 // version
      "ply\nformat utf8 1.0\n" + v + "end_header\n1 2 3\n4 5 6\n",                  // unknown format
      "ply\nformat ascii 1.0\n" + v,                                                // no end_header
      "ply\nformat ascii 1.0\n" + v + "end_header\n1 2 3\n4 5\n",                   // truncated
      "ply\nformat ascii 1.0\n" + v + "end_header\n1 2 3\n4 5 six\n",               // not a number
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",  // no z
      "ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nend_header\n",   // negative count
      "ply\nformat ascii 1.0\nelement vertex many\nproperty float x\nend_header\n", // non-numeric
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\n"
      "end_header\n1 1 2 3\n",                                                      // x is a list
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
      "ply\nformat ascii 1.0\nproperty float x\n" + v + "end_header\n",             // property before element
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\nend_header\n3 0 1 2\n",  // no vertex
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\n" + v + "end_header\n-3 0 1 2\n1 2 3\n4 5 6\n",
      "ply\nformat ascii 1.0\nelement face 1\nproperty list float int i\n" + v + "end_header\n",  // float count type
      "ply\nformat ascii 1.0\nwhatever\n" + v + "end_header\n",                     // unknown keyword
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n\x01\x02\x03",                               // huge count, tiny body
      "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uint int i\n" + v + "end_header\n\xff\xff\xff\xff",
  };
  for (const std::string& s : bad) {
    CloudData c;
    const ReadResult r = read(s, c);
    expect_one_line_error(r, s);
    EXPECT_TRUE(c.points.empty()) << s;
  }
}

TEST(Ply, TruncatedBinaryAtEveryLength) {
  const Bytes good = make_ply(random_points(5, 21), PlyKind::kBinaryLe, true);
  const std::string s(good.begin(), good.end());
  const std::size_t body = s.find("end_header\n") + 11;
  // Cut inside the vertex records (the trailing face element is never read).
  const std::size_t face_bytes = 1 + 3 * 4;
  for (std::size_t n = body; n + face_bytes < good.size(); ++n) {
    const Bytes cut(good.begin(), good.begin() + static_cast<long>(n));
    CloudData c;
    const ReadResult r = read(cut, c);
    expect_one_line_error(r, "cut at " + std::to_string(n));
  }
}

}  // namespace
}  // namespace asee::io::test::ply
