// SPDX-License-Identifier: MIT
// PCL as an oracle: each stage against its PCL counterpart on the same input, through the PCL
// adapter (asee's stages read pcl::PointCloud directly). Exact wherever PCL is deterministic.
#include <asee/pcl/point_traits.hpp>
#include <asee/perception/downsample.hpp>
#include <asee/perception/local_normals.hpp>
#include <asee/perception/probe_exclusion.hpp>
#include <asee/perception/statistical_outlier_removal.hpp>
#include <asee/perception/voxel_grid.hpp>
#include <asee/perception/z_crop.hpp>
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/random_sample.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include "pcl/pcl_oracle.hpp"
#include "support/rig_scenes.hpp"

using namespace asee;
using namespace asee::test;

namespace {
// Organized 424x240 clouds of a sphere over a tilted plane from the simulated rig.
Cloud::Ptr rig_cloud(std::uint64_t seed) {
  sim::Scene scene;
  const Eigen::Vector3d tip = test::RigFrames().cam1_T_probe.translation().cast<double>();
  scene.add<sim::Sphere>(tip + Eigen::Vector3d(0.01, -0.02, 0.08), 0.08);
  scene.add<sim::Plane>(tip + Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.2, 0.1, -1.0));
  OrganizedCloud c1, c2;
  test::render_pair(scene, c1, c2, seed, 424, 240);
  Cloud::Ptr out(new Cloud);
  out->resize(c1.points.size());
  for (std::size_t i = 0; i < c1.points.size(); ++i) (*out)[i].getVector3fMap() = c1.points[i];
  out->width = static_cast<std::uint32_t>(c1.width);
  out->height = static_cast<std::uint32_t>(c1.height);
  out->is_dense = false;
  return out;
}

Cloud::Ptr finite_only(const Cloud& in) {
  Cloud::Ptr out(new Cloud);
  for (const auto& p : in) {
    if (pcl::isFinite(p)) out->push_back(p);
  }
  return out;
}

}  // namespace

TEST(PclOracle, PassThroughKeepsTheSameIndices) {
  EXPECT_GT(expect_same_passthrough(rig_cloud(1), 0.02f, 0.25f, "rig cloud"), 1000u);
}

TEST(PclOracle, RandomSampleCount) {
  const Cloud::Ptr cloud = finite_only(*rig_cloud(2));
  for (unsigned n : {100u, 35000u, static_cast<unsigned>(cloud->size()), static_cast<unsigned>(cloud->size()) + 10}) {
    pcl::RandomSample<pcl::PointXYZ> rs;
    rs.setInputCloud(cloud);
    rs.setSample(n);
    pcl::Indices ref;
    rs.filter(ref);
    std::vector<std::uint32_t> all(cloud->size()), got;
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
    Downsample ds;
    ds.settings.max_points = n;
    ds.apply(all, got);
    EXPECT_EQ(got.size(), ref.size()) << n;
  }
}

TEST(PclOracle, CropBoxRemovesTheSamePoints) {
  const Cloud::Ptr cloud = finite_only(*rig_cloud(3));
  const test::RigFrames rig;
  ProbeExclusion ex;
  ex.settings.box_min_probe = {-0.04f, -0.03f, -0.25f};
  ex.settings.box_max_probe = {0.04f, 0.03f, 0.01f};
  pcl::CropBox<pcl::PointXYZ> box;
  box.setInputCloud(cloud);
  box.setMin(Eigen::Vector4f(-0.04f, -0.03f, -0.25f, 1));
  box.setMax(Eigen::Vector4f(0.04f, 0.03f, 0.01f, 1));
  box.setTransform(Eigen::Affine3f(rig.cam1_T_probe.inverse().matrix()));
  box.setNegative(true);
  pcl::Indices ref;
  box.filter(ref);
  FusedCloud fc;
  fc.points = as_vectors(*cloud);
  fc.camera.assign(fc.points.size(), 1);
  ex.apply(fc, rig.cam1_T_probe);
  ASSERT_LT(ref.size(), cloud->size());  // the box does cut
  ASSERT_EQ(fc.points.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_EQ(fc.points[i], (*cloud)[ref[i]].getVector3fMap()) << i;
}

TEST(PclOracle, VoxelGridSameVoxelsOrderAndCentroids) {
  for (float leaf : {0.002f, 0.004f, 0.007f}) expect_same_voxels(rig_cloud(4), leaf, "rig cloud, leaf " + std::to_string(leaf));
}

TEST(PclOracle, StatisticalOutlierRemovalSameIndices) {
  for (std::uint64_t seed : {5u, 6u}) {
    pcl::VoxelGrid<pcl::PointXYZ> vg;  // the paper's input to SOR: the voxel grid's output
    vg.setInputCloud(rig_cloud(seed));
    vg.setLeafSize(0.003f, 0.003f, 0.003f);
    Cloud::Ptr vox(new Cloud);
    vg.filter(*vox);
    expect_same_sor(vox, 50, "rig voxels, seed " + std::to_string(seed));
  }
}

TEST(PclOracle, StatisticalOutlierRemovalSkipsHolesAsPclDoes) {
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(rig_cloud(8));
  vg.setLeafSize(0.003f, 0.003f, 0.003f);
  Cloud::Ptr vox(new Cloud);
  vg.filter(*vox);
  // Every 17th point a hole, as an organized cloud has them (is_dense false, as PCL requires).
  Cloud::Ptr holes(new Cloud);
  for (std::size_t i = 0; i < vox->size(); ++i) {
    if (i % 17 == 3) holes->push_back(pcl::PointXYZ(NAN, NAN, NAN));
    holes->push_back((*vox)[i]);
  }
  holes->is_dense = false;
  expect_same_sor(holes, 50, "rig voxels with holes");
}

TEST(PclOracle, NormalEstimationSameNormalsUpToSign) {
  const Cloud::Ptr organized = rig_cloud(7);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(organized);
  vg.setLeafSize(0.003f, 0.003f, 0.003f);
  Cloud::Ptr vox(new Cloud);
  vg.filter(*vox);
  const float radius = 0.01f;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(vox);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setRadiusSearch(radius);
  pcl::PointCloud<pcl::Normal> ref;
  ne.compute(ref);
  LocalNormals ours;
  ours.settings.radius = radius;
  ours.settings.min_neighbours = 3;  // as PCL
  std::vector<Eigen::Vector3f> got;
  std::vector<float> curvature;
  ours.apply(as_vectors(*vox), got, curvature);
  ASSERT_EQ(got.size(), ref.size());
  ASSERT_EQ(curvature.size(), ref.size());
  double worst_curvature = 0.0;
  std::size_t compared = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Eigen::Vector3f r = ref[i].getNormalVector3fMap();
    if (!r.allFinite()) {
      EXPECT_FALSE(got[i].allFinite()) << i;
      continue;
    }
    if (!got[i].allFinite()) {
      // Only a (near-)collinear neighbourhood may be rejected by us and not by PCL.
      ADD_FAILURE() << "no normal at " << i;
      continue;
    }
    // PCL flips towards the viewpoint (0,0,0) as we do; compare up to sign anyway. PCL's float
    // covariance limits agreement on well-conditioned patches to ~1e-3 rad.
    const double e = std::min((got[i] - r).norm(), (got[i] + r).norm());
    EXPECT_LT(e, 2e-3) << i;
    // Curvature, PCL's lambda_0 / trace: PCL shifts the points by one of them before its float
    // covariance (computeMeanAndCovarianceMatrix), so the two agree to float rounding (< 1e-6
    // measured here); 1e-5 leaves room for an ill-conditioned patch's smallest eigenvalue.
    const double dc = std::abs(static_cast<double>(curvature[i]) - ref[i].curvature);
    worst_curvature = std::max(worst_curvature, dc);
    EXPECT_LT(dc, 1e-5) << i << ": " << curvature[i] << " vs PCL's " << ref[i].curvature;
    ++compared;
  }
  EXPECT_GT(compared, ref.size() * 9 / 10);
  std::ostringstream worst;
  worst << worst_curvature;
  RecordProperty("worst_curvature_difference", worst.str());
}
