// SPDX-License-Identifier: MIT
// Oracle tests against PCL's own PCD reader and writer (built only when PCL's io library is found):
// every real PCD in ASEE_DATA_DIR reads point for point as pcl::io::loadPCDFile reads it, and files
// written by pcl::PCDWriter in ascii, binary and binary_compressed read back exactly.
#include <asee/io/pcd.hpp>

#include "io/io_test_util.hpp"
#include "support/data_dir.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <unistd.h>

namespace asee::io::test::pcd_pcl_oracle {  // one namespace a file: the test binary is one unity TU
namespace {

std::vector<Eigen::Vector3f> pcl_points(const pcl::PointCloud<pcl::PointXYZ>& c) {
  std::vector<Eigen::Vector3f> p;
  p.reserve(c.size());
  for (const auto& q : c.points) p.emplace_back(q.x, q.y, q.z);
  return p;
}

class PclOracle : public ::testing::TestWithParam<const char*> {};

TEST_P(PclOracle, RealPcdMatchesPclPointForPoint) {
  const auto path = asee_data_path(GetParam());
  if (!path) GTEST_SKIP() << asee_data_skip_reason(GetParam());
  pcl::PointCloud<pcl::PointXYZ> ref;
  ASSERT_EQ(pcl::io::loadPCDFile(*path, ref), 0);
  CloudData c;
  const ReadResult r = read_pcd_file(*path, c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.width, ref.width);
  EXPECT_EQ(c.height, ref.height);
  EXPECT_TRUE(same_points(c.points, pcl_points(ref)));
}

INSTANTIATE_TEST_SUITE_P(Data, PclOracle,
                         ::testing::Values("pcl/bun0.pcd", "pcl/sac_plane_test.pcd",
                                           "pcl/table_scene_mug_stereo_textured.pcd",
                                           "pcl/milk_cartoon_all_small_clorox.pcd", "pcl/person.pcd",
                                           "pcl/grabber_sequences/pcd/frame_20121214T142255.814212.pcd",
                                           "pcl/grabber_sequences/pcd/frame_20121214T142256.068683.pcd",
                                           "pcl/grabber_sequences/pcd/frame_20121214T142256.332395.pcd"));

TEST(PclOracle, FilesWrittenByPclReadBackExactly) {
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  cloud.width = 31;
  cloud.height = 7;
  const auto pts = random_points(cloud.width * cloud.height, 50);
  cloud.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto& q = cloud.points[i];
    q.x = (i % 5 == 0) ? std::numeric_limits<float>::quiet_NaN() : pts[i].x();
    q.y = (i % 5 == 0) ? std::numeric_limits<float>::quiet_NaN() : pts[i].y();
    q.z = (i % 5 == 0) ? std::numeric_limits<float>::quiet_NaN() : pts[i].z();
    q.r = static_cast<std::uint8_t>(i);
    q.normal_x = 0.5f;
    q.curvature = 0.25f;
  }
  cloud.width = 31;  // resize() made it unorganized
  cloud.height = 7;
  const std::string dir = std::filesystem::temp_directory_path() / ("asee_pcl_oracle_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  pcl::PCDWriter w;
  for (int kind = 0; kind < 3; ++kind) {
    const std::string p = dir + "/c" + std::to_string(kind) + ".pcd";
    const int rc = kind == 0 ? w.writeASCII(p, cloud, 9) : kind == 1 ? w.writeBinary(p, cloud) : w.writeBinaryCompressed(p, cloud);
    ASSERT_EQ(rc, 0);
    CloudData c;
    const ReadResult r = read_pcd_file(p, c);
    ASSERT_TRUE(r.ok) << "kind " << kind << ": " << r.error;
    EXPECT_EQ(c.width, 31u);
    EXPECT_EQ(c.height, 7u);
    std::vector<Eigen::Vector3f> ref;
    for (const auto& q : cloud.points) ref.emplace_back(q.x, q.y, q.z);
    EXPECT_TRUE(same_points(c.points, ref)) << "kind " << kind;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

}  // namespace
}  // namespace asee::io::test::pcd_pcl_oracle
