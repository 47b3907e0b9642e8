// SPDX-License-Identifier: MIT
// Shared oracle checks against PCL: same voxels (order and centroids within 1e-6 m) as
// pcl::VoxelGrid, same kept indices as pcl::StatisticalOutlierRemoval (but for points within
// 1e-6 m of the threshold).
#pragma once

#include <asee/pcl/point_traits.hpp>
#include <asee/perception/statistical_outlier_removal.hpp>
#include <asee/perception/voxel_grid.hpp>
#include <gtest/gtest.h>
#include <asee/perception/z_crop.hpp>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include <string>

namespace asee::test {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

inline std::vector<Eigen::Vector3f> as_vectors(const Cloud& c) {
  std::vector<Eigen::Vector3f> v;
  for (const auto& p : c) v.push_back(p.getVector3fMap());
  return v;
}

/// ZCrop keeps exactly the indices pcl::PassThrough on "z" keeps; returns how many.
inline std::size_t expect_same_passthrough(const Cloud::Ptr& cloud, float z_min, float z_max, const std::string& what) {
  pcl::PassThrough<pcl::PointXYZ> pass;
  pass.setInputCloud(cloud);
  pass.setFilterFieldName("z");
  pass.setFilterLimits(z_min, z_max);
  pcl::Indices ref;
  pass.filter(ref);
  ZCrop crop;
  crop.settings = {z_min, z_max};
  std::vector<std::uint32_t> got;
  crop.apply(*cloud, got);
  EXPECT_EQ(got.size(), ref.size()) << what;
  for (std::size_t i = 0; i < std::min(got.size(), ref.size()); ++i) {
    if (got[i] != static_cast<std::uint32_t>(ref[i])) {
      ADD_FAILURE() << what << ": index " << i << " differs";
      break;
    }
  }
  return ref.size();
}

inline void expect_same_voxels(const Cloud::Ptr& cloud, float leaf, const std::string& what) {
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(cloud);
  vg.setLeafSize(leaf, leaf, leaf);
  Cloud ref;
  vg.filter(ref);
  VoxelGrid ours;
  ours.settings.leaf = leaf;
  std::vector<Eigen::Vector3f> got;
  ASSERT_EQ(ours.apply(*cloud, got).status, Status::kOk) << what;
  ASSERT_EQ(got.size(), ref.size()) << what;
  for (std::size_t i = 0; i < ref.size(); ++i)
    ASSERT_LT((got[i] - ref[i].getVector3fMap()).norm(), 1e-6f) << what << " voxel " << i;
}

inline void expect_same_sor(const Cloud::Ptr& cloud, int k, const std::string& what) {
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(k);
  sor.setStddevMulThresh(1.0);
  pcl::Indices ref;
  sor.filter(ref);
  StatisticalOutlierRemoval ours;
  ours.settings.k = static_cast<std::size_t>(k);
  std::vector<std::uint32_t> got;
  ASSERT_EQ(ours.apply(as_vectors(*cloud), got).status, Status::kOk) << what;
  std::vector<char> a(cloud->size(), 0), b(cloud->size(), 0);
  for (auto i : ref) a[i] = 1;
  for (auto i : got) b[i] = 1;
  std::size_t near = 0, compared = 0;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    if (std::fabs(ours.mean_distances()[i] - ours.threshold()) < 1e-6) {
      ++near;
      continue;
    }
    ++compared;
    EXPECT_EQ(a[i], b[i]) << what << " point " << i;
  }
  EXPECT_LT(near, 3u) << what;
  EXPECT_LT(ref.size(), cloud->size()) << what << ": nothing removed";
}

}  // namespace asee::test
