// SPDX-License-Identifier: MIT
// PointCloud2View: the traits contract on hand-made buffers (padding, row padding, unaligned and
// reordered fields, organized and not), the rejections, and the law "same points, same result":
// the pipeline gives bit-identical estimates from the OrganizedCloud and from its PointCloud2.
#include "asee_ros/organized_to_msg.hpp"
#include "asee_ros/point_cloud2_view.hpp"
#include "support/rig_scenes.hpp"

#include <asee/pipeline/perception_pipeline.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {

sensor_msgs::PointField field(const char* name, std::uint32_t offset,
                              std::uint8_t type = sensor_msgs::PointField::FLOAT32) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

// w x h points with z, x, y at byte offsets 1, 7, 13 of a 19-byte point (unaligned, reordered) and
// 5 bytes of padding at the end of each row; point i = (i, 10 i, 100 i) [m].
sensor_msgs::PointCloud2 odd_layout(std::uint32_t w, std::uint32_t h) {
  sensor_msgs::PointCloud2 m;
  m.width = w;
  m.height = h;
  m.fields = {field("z", 1), field("rgb", 4, sensor_msgs::PointField::UINT8), field("x", 7), field("y", 13)};
  m.point_step = 19;
  m.row_step = 19 * w + 5;
  m.data.assign(static_cast<std::size_t>(m.row_step) * h, 0xab);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const float i = static_cast<float>(v * w + u);
      const float x = i, y = 10 * i, z = 100 * i;
      std::uint8_t* p = &m.data[v * m.row_step + u * m.point_step];
      std::memcpy(p + 7, &x, 4);
      std::memcpy(p + 13, &y, 4);
      std::memcpy(p + 1, &z, 4);
    }
  }
  return m;
}

TEST(PointCloud2View, ReadsAnyLayoutInPlace) {
  for (std::uint32_t h : {1u, 3u}) {
    const sensor_msgs::PointCloud2 m = odd_layout(4, h);
    asee_ros::PointCloud2View v;
    std::string why;
    ASSERT_TRUE(asee_ros::make_view(m, v, &why)) << why;
    ASSERT_EQ(asee::cloud_size(v), 4u * h);
    EXPECT_EQ(asee::cloud_width(v), 4u);
    EXPECT_EQ(asee::cloud_height(v), h);
    for (std::size_t i = 0; i < asee::cloud_size(v); ++i) {
      const float f = static_cast<float>(i);
      EXPECT_EQ(asee::cloud_point(v, i), Eigen::Vector3f(f, 10 * f, 100 * f)) << "point " << i;
    }
  }
}

TEST(PointCloud2View, EmptyCloudIsAValidDroppedFrame) {
  sensor_msgs::PointCloud2 m = odd_layout(0, 0);
  asee_ros::PointCloud2View v;
  EXPECT_TRUE(asee_ros::make_view(m, v));
  EXPECT_EQ(asee::cloud_size(v), 0u);
}

TEST(PointCloud2View, RejectsWhatItCannotRead) {
  auto rejected = [](const sensor_msgs::PointCloud2& m, const std::string& expect) {
    asee_ros::PointCloud2View v;
    std::string why;
    const bool ok = asee_ros::make_view(m, v, &why);
    EXPECT_FALSE(ok);
    EXPECT_EQ(why, expect);
    EXPECT_EQ(asee::cloud_size(v), 0u);
  };
  sensor_msgs::PointCloud2 m = odd_layout(4, 2);
  m.fields.pop_back();
  rejected(m, "no field 'y'");
  m = odd_layout(4, 2);
  m.fields[0].datatype = sensor_msgs::PointField::FLOAT64;
  rejected(m, "field 'z' is not one FLOAT32");
  m = odd_layout(4, 2);
  m.is_bigendian = true;
  rejected(m, "big-endian clouds are not supported");
  m = odd_layout(4, 2);
  m.data.resize(m.data.size() - 6);  // row padding of the last row is not needed; 1 byte of a point is
  rejected(m, "data shorter than height * row_step");
  m = odd_layout(4, 2);
  m.row_step = 19 * 4 - 1;
  rejected(m, "row_step < width * point_step");
  m = odd_layout(4, 2);
  m.point_step = 16;
  m.row_step = 16 * 4;
  rejected(m, "point_step shorter than the x/y/z fields");
}

TEST(PointCloud2View, PipelineGivesTheSameEstimateAsTheOrganizedCloud) {
  asee::sim::Scene scene;
  const Eigen::Vector3d truth = asee::test::tilted_normal_probe(15, {-1, 2, 0});
  asee::test::add_plane_under_tip(scene, truth);
  asee::OrganizedCloud c1, c2;
  asee::test::render_pair(scene, c1, c2, 100, 424, 240);
  const sensor_msgs::PointCloud2 m1 = asee_ros::to_point_cloud2(c1, "cam1"), m2 = asee_ros::to_point_cloud2(c2, "cam2");
  asee_ros::PointCloud2View v1, v2;
  ASSERT_TRUE(asee_ros::make_view(m1, v1));
  ASSERT_TRUE(asee_ros::make_view(m2, v2));
  asee::PerceptionPipeline<> a, b;
  const asee::PerceptionResult ra = a.process(c1, c2);
  const asee::PerceptionResult rb = b.process(v1, v2);
  ASSERT_EQ(ra.estimate.status, asee::Status::kOk);
  EXPECT_EQ(rb.estimate.status, ra.estimate.status);
  EXPECT_EQ(rb.estimate.normal_probe, ra.estimate.normal_probe);
  EXPECT_EQ(rb.counts.after_outlier_removal, ra.counts.after_outlier_removal);
  EXPECT_EQ(rb.near_dz, ra.near_dz);
  EXPECT_LT(asee::test::angle_deg(rb.estimate.normal_probe.cast<double>(), truth), 2.0);
}

}  // namespace
