// SPDX-License-Identifier: MIT
// The PCL adapter's pointer traits: a cloud handed over as PCL's Ptr or ConstPtr of either
// release line (boost::shared_ptr up to PCL 1.10, as on ROS Noetic; std::shared_ptr from 1.11)
// goes through the perception pipeline exactly as the cloud itself, read in place; a null
// pointer is a dropped camera, as an empty cloud is.
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include "support/rig_scenes.hpp"

#include <cmath>
#include <memory>
#include <string>

namespace asee::test::pcl_adapter {  // one namespace a file: the test binary is one unity TU
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud to_pcl(const OrganizedCloud& c) {
  Cloud out(static_cast<std::uint32_t>(c.width), static_cast<std::uint32_t>(c.height));
  for (std::size_t i = 0; i < c.points.size(); ++i) out[i].getVector3fMap() = c.points[i];
  out.is_dense = false;
  return out;
}

// Both cameras' organized 424x240 clouds (with holes) of a sphere over a tilted plane.
void render(Cloud& cam1, Cloud& cam2) {
  sim::Scene scene;
  const Eigen::Vector3d tip = RigFrames().cam1_T_probe.translation().cast<double>();
  scene.add<sim::Sphere>(tip + Eigen::Vector3d(0.01, -0.02, 0.08), 0.08);
  scene.add<sim::Plane>(tip + Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.2, 0.1, -1.0));
  OrganizedCloud c1, c2;
  render_pair(scene, c1, c2, 11, 424, 240);
  cam1 = to_pcl(c1);
  cam2 = to_pcl(c2);
}

/// Every count, the estimate and near_dz, exactly (the same points in the same order give the
/// same floats).
void expect_same(const PerceptionResult& got, const PerceptionResult& ref, const std::string& what) {
  EXPECT_EQ(got.estimate.status, ref.estimate.status) << what;
  EXPECT_EQ(got.estimate.normal_probe, ref.estimate.normal_probe) << what;
  EXPECT_EQ(got.estimate.normal_cam1, ref.estimate.normal_cam1) << what;
  EXPECT_EQ(got.estimate.points_in_roi, ref.estimate.points_in_roi) << what;
  EXPECT_EQ(got.estimate.points_used, ref.estimate.points_used) << what;
  EXPECT_EQ(got.estimate.spread_deg, ref.estimate.spread_deg) << what;
  visit_counts(ref.counts, [&](const char* name, std::size_t n) {
    std::size_t g = 0;
    visit_counts(got.counts, [&](const char* other, std::size_t m) {
      if (std::string(other) == name) g = m;
    });
    EXPECT_EQ(g, n) << what << ": " << name;
  });
  EXPECT_TRUE(got.near_dz == ref.near_dz || (std::isnan(got.near_dz) && std::isnan(ref.near_dz)))
      << what << ": near_dz " << got.near_dz << " vs " << ref.near_dz;
}

template <class Ptr1, class Ptr2>
void expect_pipeline_same(const Ptr1& cam1, const Ptr2& cam2, const PerceptionResult& ref, const std::string& what) {
  PerceptionPipeline<> pipeline;
  expect_same(pipeline.process(cam1, cam2), ref, what);
}

}  // namespace

TEST(PclAdapter, SharedPointerCloudsGiveTheCloudsOwnResult) {
  auto cam1 = std::make_shared<Cloud>(), cam2 = std::make_shared<Cloud>();
  render(*cam1, *cam2);
  PerceptionPipeline<> by_reference;
  const PerceptionResult ref = by_reference.process(*cam1, *cam2);
  ASSERT_TRUE(ref.estimate.valid()) << to_string(ref.estimate.status);
  ASSERT_GT(ref.counts.cam2_cropped, 1000u);  // both cameras see the scene

  expect_pipeline_same(cam1, cam2, ref, "std::shared_ptr");
  expect_pipeline_same(std::shared_ptr<const Cloud>(cam1), std::shared_ptr<const Cloud>(cam2), ref,
                       "std::shared_ptr<const>");
  expect_pipeline_same(Cloud::Ptr(cam1), Cloud::ConstPtr(cam2), ref, "Cloud::Ptr, Cloud::ConstPtr");
#ifdef ASEE_PCL_BOOST_SHARED_PTR
  // PCL 1.10's Ptr and ConstPtr, sharing the same clouds (the std pointers keep them alive).
  const boost::shared_ptr<Cloud> b1(cam1.get(), [cam1](Cloud*) {}), b2(cam2.get(), [cam2](Cloud*) {});
  expect_pipeline_same(b1, b2, ref, "boost::shared_ptr");
  expect_pipeline_same(boost::shared_ptr<const Cloud>(b1), boost::shared_ptr<const Cloud>(b2), ref,
                       "boost::shared_ptr<const>");
  expect_pipeline_same(b1, std::shared_ptr<const Cloud>(cam2), ref, "boost cam1, std cam2");
  // Read in place, through the same float layout as the cloud itself.
  EXPECT_EQ(cloud_xyz(b1).data, cloud_xyz(*cam1).data);
  EXPECT_EQ(cloud_xyz(b1).stride, cloud_xyz(*cam1).stride);
  EXPECT_EQ(cloud_width(b2), 424u);
  EXPECT_EQ(cloud_height(b2), 240u);
  EXPECT_TRUE(is_organized(b2));
#else
  GTEST_SKIP() << "no <boost/shared_ptr.hpp>: the boost::shared_ptr traits are not defined";
#endif
}

TEST(PclAdapter, NullPointerIsADroppedCamera) {
  auto cam1 = std::make_shared<Cloud>(), cam2 = std::make_shared<Cloud>();
  render(*cam1, *cam2);
  PerceptionPipeline<> by_reference;
  const PerceptionResult ref = by_reference.process(*cam1, Cloud());
  ASSERT_TRUE(ref.estimate.valid()) << to_string(ref.estimate.status);  // camera 1 alone suffices here
  EXPECT_EQ(ref.counts.cam2_in, 0u);
  expect_pipeline_same(cam1, std::shared_ptr<Cloud>(), ref, "null std::shared_ptr");
#ifdef ASEE_PCL_BOOST_SHARED_PTR
  const boost::shared_ptr<Cloud> b1(cam1.get(), [cam1](Cloud*) {});
  expect_pipeline_same(b1, boost::shared_ptr<Cloud>(), ref, "null boost::shared_ptr");
  expect_pipeline_same(b1, boost::shared_ptr<const Cloud>(), ref, "null boost::shared_ptr<const>");
  const boost::shared_ptr<const Cloud> null;
  EXPECT_EQ(cloud_size(null), 0u);
  EXPECT_EQ(cloud_width(null), 0u);
  EXPECT_EQ(cloud_height(null), 0u);
  EXPECT_EQ(cloud_xyz(null).data, nullptr);
#else
  GTEST_SKIP() << "no <boost/shared_ptr.hpp>: the boost::shared_ptr traits are not defined";
#endif
}

}  // namespace asee::test::pcl_adapter
