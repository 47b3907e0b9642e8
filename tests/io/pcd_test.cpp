// SPDX-License-Identifier: MIT
// read_pcd on hand-made buffers: ascii, binary and binary_compressed (LZF), F4 and F8 coordinates,
// extra fields skipped by SIZE * COUNT, organized grids, old headers, and every rejection.
#include <asee/io/detail/lzf.hpp>
#include <asee/io/pcd.hpp>

#include "io/io_test_util.hpp"

#include <limits>

namespace asee::io::test::pcd {  // one namespace a file: the test binary is one unity TU
namespace {

ReadResult read(const Bytes& b, CloudData& out) { return read_pcd(b.data(), b.size(), out); }
ReadResult read(const std::string& s, CloudData& out) { return read(bytes(s), out); }

const char* kHead0 = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

std::vector<Eigen::Vector3f> grid_points(std::size_t n, std::uint32_t seed) {
  auto p = random_points(n, seed);
  for (std::size_t i = 0; i < n; i += 3) p[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return p;
}

TEST(Pcd, RoundTripEveryKindAndLayout) {
  for (PcdKind kind : {PcdKind::kAscii, PcdKind::kBinary, PcdKind::kCompressed})
    for (bool extras : {false, true})
      for (bool doubles : {false, true})
        for (bool organized : {false, true}) {
          const std::size_t w = organized ? 7 : 42, h = organized ? 6 : 1;
          const auto pts = grid_points(w * h, 10);
          CloudData c;
          const ReadResult r = read(make_pcd(pts, w, h, kind, extras, doubles), c);
          const std::string what = "kind " + std::to_string(static_cast<int>(kind)) + " extras " +
                                   std::to_string(extras) + " doubles " + std::to_string(doubles);
          ASSERT_TRUE(r.ok) << what << ": " << r.error;
          EXPECT_EQ(c.width, w) << what;
          EXPECT_EQ(c.height, h) << what;
          EXPECT_EQ(c.organized(), organized) << what;
          EXPECT_TRUE(same_points(c.points, pts)) << what;
        }
}

TEST(Pcd, AsciiNanVariantsCommentsAndCrLf) {
  const std::string s =
      "# comment\r\nVERSION .7\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\nCOUNT 1 1 1\r\nWIDTH 3\r\nHEIGHT 1\r\n"
      "VIEWPOINT 0 0 0 1 0 0 0\r\nPOINTS 3\r\nDATA ascii\r\n1 2 3\r\n\r\nnan NaN -nan\r\n+1e-2 -inf 4.5";
  CloudData c;
  const ReadResult r = read(s, c);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_TRUE(c.points[1].array().isNaN().all());
  EXPECT_FLOAT_EQ(c.points[2].x(), 0.01f);
  EXPECT_TRUE(std::isinf(c.points[2].y()));
  EXPECT_FLOAT_EQ(c.points[2].z(), 4.5f);
}

TEST(Pcd, OrganizedPartialNonFiniteBecomesNaN) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {inf, 0, 0}, {4, 5, 6}, {0, 1e38f, inf}};
  CloudData c;
  ASSERT_TRUE(read(make_pcd(pts, 2, 2, PcdKind::kBinary), c).ok);
  EXPECT_TRUE(c.points[1].array().isNaN().all());
  EXPECT_TRUE(c.points[3].array().isNaN().all());
  ASSERT_TRUE(read(make_pcd(pts, 4, 1, PcdKind::kBinary), c).ok);
  EXPECT_TRUE(same_points(c.points, pts));  // unorganized: as stored
  ASSERT_TRUE(read(std::string(kHead0) + "WIDTH 1\nPOINTS 1\nDATA ascii\n1e300 -1e300 1\n", c).ok);
  EXPECT_EQ(c.points[0].x(), inf);
  EXPECT_EQ(c.points[0].y(), -inf);
}

TEST(Pcd, OldHeadersWithoutSizeTypeCountWidth) {
  // v0.5-style: COLUMNS, no SIZE/TYPE/COUNT (F4 count 1 assumed), no WIDTH/HEIGHT.
  CloudData c;
  ReadResult r = read(std::string("VERSION .5\nCOLUMNS x y z\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.width, 2u);
  EXPECT_EQ(c.height, 1u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
  // Only WIDTH and HEIGHT, no POINTS.
  r = read(std::string("FIELDS x y z\nWIDTH 2\nHEIGHT 1\nDATA ascii\n1 2 3\n4 5 6\n"), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.points.size(), 2u);
}

TEST(Pcd, EmptyClouds) {
  for (PcdKind kind : {PcdKind::kAscii, PcdKind::kBinary}) {
    CloudData c;
    const ReadResult r = read(make_pcd({}, 0, 1, kind), c);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_TRUE(c.points.empty());
  }
  // No points, whatever the other side: one empty form, never a huge dimension.
  for (const char* wh : {"WIDTH 0\nHEIGHT 4000000000\n", "WIDTH 5\nHEIGHT 0\n", "WIDTH 0\nHEIGHT 0\n"}) {
    for (const char* data : {"ascii", "binary"}) {
      CloudData c;
      const ReadResult r = read(bytes(std::string("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n") + wh +
                                      "POINTS 0\nDATA " + data + "\n"),
                                c);
      ASSERT_TRUE(r.ok) << wh << data << ": " << r.error;
      EXPECT_TRUE(c.points.empty());
      EXPECT_EQ(c.width, 0u) << wh;
      EXPECT_EQ(c.height, 1u) << wh;
    }
  }
  // PCL writes "0 0" size words for an empty compressed cloud.
  Bytes b = bytes("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary_compressed\n");
  append_le<std::uint32_t>(b, 0);
  append_le<std::uint32_t>(b, 0);
  CloudData c;
  const ReadResult r = read(b, c);
  EXPECT_TRUE(r.ok) << r.error;
}

TEST(Lzf, HandCraftedStreamWithOverlappingReference) {
  // literal "ab" then a back reference of length 6 at distance 2: "abababab".
  const std::uint8_t in[] = {0x01, 'a', 'b', (4 << 5) | 0, 0x01};
  std::uint8_t out[8];
  ASSERT_TRUE(detail::lzf_decompress(in, sizeof in, out, sizeof out));
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), 8), "abababab");
  // long form: 7 + extra byte; "a" then length 7+3+2 = 12 at distance 1.
  const std::uint8_t in2[] = {0x00, 'a', (7 << 5) | 0, 3, 0x00};
  std::uint8_t out2[13];
  ASSERT_TRUE(detail::lzf_decompress(in2, sizeof in2, out2, sizeof out2));
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out2), 13), std::string(13, 'a'));
}

TEST(Lzf, RejectsMalformedStreams) {
  std::uint8_t out[16];
  const std::uint8_t ref_before_start[] = {0x00, 'a', (1 << 5) | 0, 0x05};
  EXPECT_FALSE(detail::lzf_decompress(ref_before_start, sizeof ref_before_start, out, sizeof out));
  const std::uint8_t literal_past_input[] = {0x05, 'a'};
  EXPECT_FALSE(detail::lzf_decompress(literal_past_input, sizeof literal_past_input, out, sizeof out));
  const std::uint8_t overruns_output[] = {0x00, 'a', (7 << 5) | 0, 200, 0x00};
  EXPECT_FALSE(detail::lzf_decompress(overruns_output, sizeof overruns_output, out, sizeof out));
  const std::uint8_t missing_offset[] = {0x00, 'a', (1 << 5)};
  EXPECT_FALSE(detail::lzf_decompress(missing_offset, sizeof missing_offset, out, sizeof out));
  const std::uint8_t short_output[] = {0x01, 'a', 'b'};
  EXPECT_FALSE(detail::lzf_decompress(short_output, sizeof short_output, out, sizeof out));  // 2 of 16 bytes
  const Bytes raw = bytes(std::string(300, 'x') + "abcabcabc" + std::string(100, 'y'));
  const Bytes comp = lzf_compress(raw);
  Bytes back(raw.size());
  ASSERT_TRUE(detail::lzf_decompress(comp.data(), comp.size(), back.data(), back.size()));
  EXPECT_EQ(back, raw);
  EXPECT_LT(comp.size(), raw.size() / 4);
}

const char* kHead = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST(Pcd, RejectsBadHeaders) {
  const std::vector<std::string> bad = {
      "",
      "garbage\n\x01\x02\xff",
      "VERSION 0.7\nFIELDS x y z\n",                                             // no DATA
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",                        // no FIELDS
      "FIELDS x y\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n",                        // no z
      "FIELDS x y z\nSIZE 4 4\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",           // SIZE length
      "FIELDS x y z\nSIZE 4 4 3\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",         // SIZE 3
      "FIELDS x y z\nTYPE F F Q\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",         // TYPE Q
      "FIELDS x y z\nTYPE F F I\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",         // z not float
      "FIELDS x y z\nSIZE 4 4 2\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",         // F2
      "FIELDS x y z\nCOUNT 1 1 2\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n",      // z count 2
      "FIELDS x y z\nCOUNT 1 1 0\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",        // count 0
      "FIELDS x y z\nCOUNT 1 1 -1\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",       // negative count
      "FIELDS x y z x\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n",                 // x twice
      "FIELDS x y z\nWIDTH -1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",          // negative width
      "FIELDS x y z\nWIDTH abc\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",         // non-numeric
      "FIELDS x y z\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n1 2 3\n",           // mismatch
      "FIELDS x y z\nWIDTH 4294967295\nHEIGHT 4294967295\nDATA binary\n",          // huge grid, no body
      "FIELDS x y z\nWIDTH 1\nPOINTS 1\nDATA lzma\n",                              // unknown DATA
      "FIELDS x y z\nWIDTH 1\nPOINTS 1\nDATA\n",                                   // DATA without kind
      "FIELDS x y z\nFIELDS x y z\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",       // repeated
      "FIELDS x y z\nBOGUS 1\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",            // unknown keyword
      "FIELDS x y z\nHEIGHT 2\nDATA ascii\n1 2 3\n",                               // neither WIDTH nor POINTS
      "FIELDS\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",                            // empty FIELDS
  };
  for (const std::string& s : bad) {
    CloudData c;
    expect_one_line_error(read(s, c), s);
  }
  CloudData c;
  const ReadResult r = read(std::string("FIELDS x y\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n"), c);
  EXPECT_EQ(r.error, "pcd: no 'z' field");
}

TEST(Pcd, RejectsBadAsciiBodies) {
  const std::string h = std::string(kHead) + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  for (const std::string& body : {std::string("1 2 3\n"), std::string("1 2 3\n4 5\n"), std::string("1 2 3\n4 5 6 7\n"),
                                  std::string("1 2 3\n4 five 6\n"), std::string("1 2 3\n4 0x5 6\n"), std::string("")}) {
    CloudData c;
    const ReadResult r = read(h + body, c);
    expect_one_line_error(r, body);
    EXPECT_TRUE(c.points.empty());
  }
}

TEST(Pcd, RejectsTruncatedAndHugeBinary) {
  const auto pts = random_points(20, 11);
  for (PcdKind kind : {PcdKind::kBinary, PcdKind::kCompressed}) {
    Bytes b = make_pcd(pts, 20, 1, kind, true);
    b.resize(b.size() - 3);
    CloudData c;
    const ReadResult r = read(b, c);
    expect_one_line_error(r, "truncated");
    EXPECT_NE(r.error.find("truncated"), std::string::npos) << r.error;
  }
  // Huge declared sizes with a tiny body.
  CloudData c;
  std::string h = std::string(kHead) + "WIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\nDATA binary\n";
  expect_one_line_error(read(h + "abcdefghijkl", c), "huge binary");
  Bytes b = bytes(std::string(kHead) + "WIDTH 4000000\nHEIGHT 1000\nDATA binary_compressed\n");
  append_le<std::uint32_t>(b, 4);
  append_le<std::uint32_t>(b, 0xffffffffu);
  append(b, "abcd");
  expect_one_line_error(read(b, c), "huge compressed");
}

TEST(Pcd, RejectsInconsistentCompressedSizes) {
  const auto pts = random_points(50, 12);
  const Bytes good = make_pcd(pts, 50, 1, PcdKind::kCompressed);
  CloudData c;
  ASSERT_TRUE(read(good, c).ok);
  // Locate the size words: right after "DATA binary_compressed\n".
  const std::string s(good.begin(), good.end());
  const std::size_t at = s.find("binary_compressed\n") + 18;
  Bytes b = good;
  b[at + 4] ^= 0x01;  // uncompressed size off by one
  expect_one_line_error(read(b, c), "raw size");
  b = good;
  b[at] = 0xff;
  b[at + 1] = 0xff;
  b[at + 2] = 0xff;  // compressed size beyond the data
  expect_one_line_error(read(b, c), "comp size");
  b = good;
  b[at + 8 + 1] ^= 0xff;  // corrupt the stream
  const ReadResult r = read(b, c);
  if (!r.ok) expect_one_line_error(r, "corrupt");  // may still decode to other (valid) bytes
}

}  // namespace
}  // namespace asee::io::test::pcd
