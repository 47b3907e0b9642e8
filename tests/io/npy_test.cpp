// SPDX-License-Identifier: MIT
// read_npy on hand-made buffers: f4/f8, format v1/v2/v3, (N, 3) and (H, W, 3), C and Fortran
// order, and every rejection (dtype, endianness, shape, truncation, bad header).
#include <asee/io/npy.hpp>

#include "io/io_test_util.hpp"

#include <limits>

namespace asee::io::test::npy {  // one namespace a file: the test binary is one unity TU
namespace {

ReadResult read(const Bytes& b, CloudData& out) { return read_npy(b.data(), b.size(), out); }

TEST(Npy, RoundTripFloatAndDoubleAllVersions) {
  const auto pts = random_points(37, 1);
  for (int item : {4, 8})
    for (int major : {1, 2, 3}) {
      const Bytes b = make_npy(npy_dict(item == 4 ? "<f4" : "<f8", false, "(37, 3)"), npy_payload(pts, item), major);
      CloudData c;
      const ReadResult r = read(b, c);
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_EQ(c.width, 37u);
      EXPECT_EQ(c.height, 1u);
      EXPECT_FALSE(c.organized());
      EXPECT_TRUE(same_points(c.points, pts)) << "item " << item << " v" << major;  // floats survive f8 exactly
    }
}

TEST(Npy, GridIsOrganizedWidthByHeightWithNaN) {
  auto pts = random_points(4 * 5, 2);  // H = 4 rows, W = 5 columns
  pts[7] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  CloudData c;
  const ReadResult r = read(make_npy(npy_dict("<f4", false, "(4, 5, 3)"), npy_payload(pts, 4)), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.width, 5u);
  EXPECT_EQ(c.height, 4u);
  EXPECT_TRUE(c.organized());
  EXPECT_TRUE(same_points(c.points, pts));
  EXPECT_TRUE(std::isnan(c.points[7].x()));
}

TEST(Npy, NonFinitePointsMarkedInGridsKeptInLists) {
  // (inf, 0, 0) is how some writers store "no depth" (open3d/vertex_map.npy does).
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> pts = {{1, 2, 3}, {inf, 0, 0}, {4, 5, 6}, {7, 8, inf}};
  CloudData c;
  ASSERT_TRUE(read(make_npy(npy_dict("<f4", false, "(2, 2, 3)"), npy_payload(pts, 4)), c).ok);
  EXPECT_TRUE(c.points[1].array().isNaN().all());
  EXPECT_TRUE(c.points[3].array().isNaN().all());
  EXPECT_EQ(c.points[2], pts[2]);
  ASSERT_TRUE(read(make_npy(npy_dict("<f4", false, "(4, 3)"), npy_payload(pts, 4)), c).ok);
  EXPECT_TRUE(same_points(c.points, pts));  // unorganized: as stored
  // f8 beyond float's range becomes inf (no undefined conversion).
  Bytes big;
  for (double v : {1e300, -1e300, 0.5}) append_le<double>(big, v);
  ASSERT_TRUE(read(make_npy(npy_dict("<f8", false, "(1, 3)"), big), c).ok);
  EXPECT_EQ(c.points[0].x(), inf);
  EXPECT_EQ(c.points[0].y(), -inf);
}

TEST(Npy, FortranOrderFlatAndGrid) {
  // (N, 3) Fortran: all x, then all y, then all z.
  const auto pts = random_points(6, 3);
  Bytes f;
  for (int c = 0; c < 3; ++c)
    for (const auto& q : pts) append_le<float>(f, q[c]);
  CloudData c;
  ReadResult r = read(make_npy(npy_dict("<f4", true, "(6, 3)"), f), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(same_points(c.points, pts));
  // (H, W, 3) Fortran: element (h, w, k) at h + H*w + H*W*k.
  const std::size_t H = 2, W = 3;
  const auto g = random_points(H * W, 4);  // g[h * W + w]
  Bytes gf;
  for (int k = 0; k < 3; ++k)
    for (std::size_t w = 0; w < W; ++w)
      for (std::size_t h = 0; h < H; ++h) append_le<double>(gf, static_cast<double>(g[h * W + w][k]));
  r = read(make_npy(npy_dict("<f8", true, "(2, 3, 3)"), gf), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.width, W);
  EXPECT_EQ(c.height, H);
  EXPECT_TRUE(same_points(c.points, g));
}

TEST(Npy, DoubleQuotesKeyOrderAndEmptyArray) {
  CloudData c;
  ReadResult r = read(make_npy("{\"shape\": (0, 3), \"fortran_order\": False, \"descr\": \"<f8\"}", {}), c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(c.points.empty());
  r = read(make_npy("{'descr': '<f4', 'fortran_order': False, 'shape': (1L, 3L)}", npy_payload(random_points(1, 5), 4)), c);
  EXPECT_TRUE(r.ok) << r.error;
}

// A shape with no points is an empty cloud, width 0 and height 1, read at once: a huge other
// side (found by fuzz_readers: (34444444444, 0, 3) looped 3.4e10 empty rows and was returned
// 0 wide and 3.4e10 tall) must reach neither the reader's loops nor the caller's.
TEST(Npy, ShapesWithNoPointsGiveOneEmptyForm) {
  for (const char* shape : {"(0, 3)", "(0, 0, 3)", "(1, 0, 3)", "(34444444444, 0, 3)", "(0, 18446744073709551615, 3)"}) {
    for (bool fortran : {false, true}) {
      CloudData c;
      c.points.resize(4);  // stale content must go
      const ReadResult r = read(make_npy(npy_dict("<f8", fortran, shape), {}), c);
      ASSERT_TRUE(r.ok) << shape << ": " << r.error;
      EXPECT_TRUE(c.points.empty()) << shape;
      EXPECT_EQ(c.width, 0u) << shape;
      EXPECT_EQ(c.height, 1u) << shape;
      EXPECT_FALSE(c.organized()) << shape;
    }
  }
}

TEST(Npy, RejectsWrongShapes) {
  const Bytes payload(4 * 4 * 5, 0);
  for (const char* shape : {"(5, 4)", "(20,)", "()", "(5, 4, 1)", "(1, 1, 5, 3)", "(3, 5)"}) {
    CloudData c;
    const ReadResult r = read(make_npy(npy_dict("<f4", false, shape), payload), c);
    expect_one_line_error(r, shape);
    EXPECT_NE(r.error.find("shape"), std::string::npos) << r.error;
  }
  CloudData c;
  const ReadResult r = read(make_npy(npy_dict("<f4", false, "(5, 4)"), payload), c);
  EXPECT_EQ(r.error, "npy: shape (5, 4) is not N x 3 or H x W x 3");
}

TEST(Npy, RejectsDtypes) {
  const Bytes payload(8 * 6, 0);
  for (const char* d : {">f4", ">f8", "<i4", "|u1", "<f2", "|f4", "<c8", "O"}) {
    CloudData c;
    const ReadResult r = read(make_npy(npy_dict(d, false, "(2, 3)"), payload), c);
    expect_one_line_error(r, d);
  }
  CloudData c;
  ReadResult r = read(make_npy(npy_dict(">f4", false, "(2, 3)"), payload), c);
  EXPECT_NE(r.error.find("big-endian"), std::string::npos) << r.error;
  r = read(make_npy("{'descr': [('x', '<f4'), ('y', '<f4'), ('z', '<f4')], 'fortran_order': False, 'shape': (2,)}",
                    payload),
           c);
  expect_one_line_error(r, "structured");
}

TEST(Npy, RejectsTruncatedAndHugeShapes) {
  const auto pts = random_points(10, 6);
  Bytes b = make_npy(npy_dict("<f4", false, "(10, 3)"), npy_payload(pts, 4));
  b.resize(b.size() - 1);
  CloudData c;
  ReadResult r = read(b, c);
  expect_one_line_error(r, "truncated");
  EXPECT_NE(r.error.find("truncated"), std::string::npos) << r.error;
  EXPECT_TRUE(c.points.empty());
  for (const char* shape : {"(18446744073709551615, 3)", "(4294967296, 4294967296, 3)", "(99999999999999999999, 3)",
                            "(1000000000, 3)", "(-1, 3)"}) {
    r = read(make_npy(npy_dict("<f8", false, shape), Bytes(16, 0)), c);
    expect_one_line_error(r, shape);
  }
}

TEST(Npy, RejectsBadHeaders) {
  CloudData c;
  const Bytes good = make_npy(npy_dict("<f4", false, "(1, 3)"), Bytes(12, 0));
  ASSERT_TRUE(read(good, c).ok);
  expect_one_line_error(read(Bytes{}, c), "empty");
  expect_one_line_error(read(bytes("NUMPY garbage that is long enough"), c), "magic");
  Bytes v9 = good;
  v9[6] = 9;
  expect_one_line_error(read(v9, c), "version 9");
  Bytes long_header = good;
  long_header[8] = 0xff;
  long_header[9] = 0xff;
  expect_one_line_error(read(long_header, c), "header length");
  for (const char* dict : {"", "{", "{'descr': '<f4'}", "{'descr': '<f4', 'fortran_order': Maybe, 'shape': (1, 3)}",
                           "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3), 'extra': 1}",
                           "{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (1, 3)}",
                           "{'descr': '<f4' 'fortran_order': False, 'shape': (1, 3)}",
                           "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3}", "['descr']",
                           "{'descr': '<f4\n', 'fortran_order': False, 'shape': (1, 3)}"}) {
    expect_one_line_error(read(make_npy(dict, Bytes(12, 0)), c), dict);
  }
  EXPECT_FALSE(read_npy(nullptr, 0, c).ok);
}

}  // namespace
}  // namespace asee::io::test::npy
