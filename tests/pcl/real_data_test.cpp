// SPDX-License-Identifier: MIT
// The stages on real captures from other people (../shared/data via ASEE_DATA_DIR), with PCL as
// the oracle: PCL's bunny (bun0), the A-SEE 2.0 authors' device clouds, and organized real
// RGB-D scans with NaN holes. Skipped, with a message, when ASEE_DATA_DIR is unset.
#include <asee/io/cloud_file.hpp>
#include <asee/io/rig_json.hpp>
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include "pcl/pcl_oracle.hpp"
#include "support/data_dir.hpp"

using namespace asee;
using asee::test::Cloud;
using namespace asee::test;

namespace {
// Reads a real file with asee's reader into a pcl::PointCloud (organized layout kept).
bool load(const std::string& rel, Cloud::Ptr& out, std::string& why) {
  const auto path = asee_data_path(rel);
  if (!path) {
    why = asee_data_skip_reason(rel);
    return false;
  }
  io::CloudData d;
  const io::ReadResult r = io::read_cloud_file(*path, d);
  EXPECT_TRUE(r.ok) << r.error;
  out.reset(new Cloud);
  out->resize(d.points.size());
  for (std::size_t i = 0; i < d.points.size(); ++i) (*out)[i].getVector3fMap() = d.points[i];
  out->width = static_cast<std::uint32_t>(d.width);
  out->height = static_cast<std::uint32_t>(d.height);
  out->is_dense = false;
  return r.ok;
}

}  // namespace

TEST(RealData, Bun0VoxelGridOutliersAndNormalsMatchPcl) {
  Cloud::Ptr bun;
  std::string why;
  if (!load("pcl/bun0.pcd", bun, why)) GTEST_SKIP() << why;
  ASSERT_EQ(bun->size(), 397u);
  expect_same_voxels(bun, 0.005f, "bun0");
  expect_same_sor(bun, 10, "bun0");
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(bun);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(0.01);
  pcl::PointCloud<pcl::Normal> ref;
  ne.compute(ref);
  LocalNormals ours;
  ours.settings.radius = 0.01f;
  ours.settings.min_neighbours = 3;
  std::vector<Eigen::Vector3f> got;
  ours.apply(as_vectors(*bun), got);
  std::size_t compared = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Eigen::Vector3f r = ref[i].getNormalVector3fMap();
    if (!r.allFinite() || !got[i].allFinite()) {
      EXPECT_EQ(r.allFinite(), got[i].allFinite()) << i;
      continue;
    }
    EXPECT_LT(std::min((got[i] - r).norm(), (got[i] + r).norm()), 2e-3f) << i;
    ++compared;
  }
  EXPECT_GT(compared, 300u);
}

TEST(RealData, Asee2DeviceCloudsThroughTheChain) {
  Cloud::Ptr c1, c2;
  std::string why;
  if (!load("asee2/example_cam1_pcd.npy", c1, why) || !load("asee2/example_cam2_pcd.npy", c2, why)) GTEST_SKIP() << why;
  const auto rig_path = asee_data_path("asee2/rig.json");
  ASSERT_TRUE(rig_path);
  io::RigConfig rig;
  ASSERT_TRUE(io::read_rig_json_file(*rig_path, rig).ok);
  ASSERT_EQ(c1->size(), 58475u);
  ASSERT_EQ(c2->size(), 52624u);
  // z-crop against PassThrough on the device's own clouds.
  expect_same_passthrough(c1, 0.02f, 0.25f, "asee2 cam1");
  expect_same_passthrough(c2, 0.02f, 0.25f, "asee2 cam2");
  PerceptionPipeline<> p;
  ASSERT_EQ(p.set_rig(rig.cam1_T_cam2, rig.cam1_T_probe), Status::kOk);
  const PerceptionResult& r = p.process(*c1, *c2);
  EXPECT_EQ(r.estimate.status, Status::kOk) << to_string(r.estimate.status);
  EXPECT_GE(r.estimate.normal_probe.z(), 0.0f);
  EXPECT_NEAR(r.estimate.normal_probe.norm(), 1.0f, 1e-5f);
  // Voxel grid and outlier removal on the fused real cloud, against PCL.
  Cloud::Ptr fused(new Cloud);
  for (const auto& q : p.fused_cloud().points) fused->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  expect_same_voxels(fused, 0.004f, "asee2 fused");
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(fused);
  vg.setLeafSize(0.004f, 0.004f, 0.004f);
  Cloud::Ptr vox(new Cloud);
  vg.filter(*vox);
  expect_same_sor(vox, 50, "asee2 voxels");
}

TEST(RealData, OrganizedRealScansWithNaNHoles) {
  for (const char* rel : {"pcl/table_scene_mug_stereo_textured.pcd", "pcl/person.pcd",
                          "pcl/grabber_sequences/pcd/frame_20121214T142255.814212.pcd"}) {
    Cloud::Ptr c;
    std::string why;
    if (!load(rel, c, why)) GTEST_SKIP() << why;
    ASSERT_TRUE(c->isOrganized()) << rel;
    EXPECT_TRUE(is_organized(*c));  // through the traits
    expect_same_passthrough(c, 0.5f, 1.2f, rel);
    // ~1 m away: a 5 mm voxel holds a handful of points, so float summation stays well below 1e-6 m.
    expect_same_voxels(c, 0.005f, rel);
  }
}
