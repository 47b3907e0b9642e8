// SPDX-License-Identifier: MIT
// The stock PCL chain built the way the paper describes (Sec. II-C), with the library's default
// parameters: PassThrough z -> RandomSample per camera -> transform + concatenate -> CropBox probe
// exclusion -> VoxelGrid -> StatisticalOutlierRemoval -> NormalEstimation -> ROI average (eq. 1).
#pragma once

#include <asee/points/organized_cloud.hpp>

#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/random_sample.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include "reference_chain_settings.hpp"

namespace asee::bench {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/// Copies an asee OrganizedCloud (NaN where no depth) into the PCL cloud both chains read.
inline void to_pcl(const OrganizedCloud& in, Cloud& out) {
  out.resize(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) out[i].getVector3fMap() = in.points[i];
  out.width = static_cast<std::uint32_t>(in.width);
  out.height = static_cast<std::uint32_t>(in.height);
  out.is_dense = false;
}

/// The chain's parameters: one struct that the Open3D chain (open3d_reference_chain.hpp) reads too.
using PclChainSettings = ReferenceChainSettings;

/// Returns the probe normal (z >= 0) or a zero vector when the ROI is empty.
inline Eigen::Vector3f pcl_reference_chain(const Cloud::ConstPtr& cam1, const Cloud::ConstPtr& cam2,
                                           const PclChainSettings& s, std::size_t* used = nullptr) {
  Cloud::Ptr a(new Cloud), b(new Cloud), b1(new Cloud), fused(new Cloud), boxed(new Cloud), vox(new Cloud), clean(new Cloud);
  pcl::PassThrough<pcl::PointXYZ> pass;
  pass.setFilterFieldName("z");
  pass.setFilterLimits(s.z_min, s.z_max);
  pcl::RandomSample<pcl::PointXYZ> rs;
  rs.setSample(s.samples);
  rs.setSeed(s.seed);
  pass.setInputCloud(cam1);
  pass.filter(*a);
  rs.setInputCloud(a);
  rs.filter(*fused);
  pass.setInputCloud(cam2);
  pass.filter(*b);
  rs.setInputCloud(b);
  rs.filter(*b1);
  Cloud b_cam1;
  pcl::transformPointCloud(*b1, b_cam1, s.cam1_T_cam2.matrix());
  *fused += b_cam1;
  pcl::CropBox<pcl::PointXYZ> box;
  box.setMin(Eigen::Vector4f(s.box_min.x(), s.box_min.y(), s.box_min.z(), 1.0f));
  box.setMax(Eigen::Vector4f(s.box_max.x(), s.box_max.y(), s.box_max.z(), 1.0f));
  box.setTransform(Eigen::Affine3f(s.cam1_T_probe.inverse().matrix()));
  box.setNegative(true);
  box.setInputCloud(fused);
  box.filter(*boxed);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setLeafSize(s.leaf, s.leaf, s.leaf);
  vg.setInputCloud(boxed);
  vg.filter(*vox);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setMeanK(s.sor_k);
  sor.setStddevMulThresh(s.sor_std);
  sor.setInputCloud(vox);
  sor.filter(*clean);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(s.normal_radius);
  ne.setInputCloud(clean);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  const Eigen::Isometry3f probe_T_cam1 = s.cam1_T_probe.inverse();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < clean->size(); ++i) {
    const Eigen::Vector3f q = probe_T_cam1 * (*clean)[i].getVector3fMap();
    if (std::fabs(q.x()) > s.roi_half || std::fabs(q.y()) > s.roi_half) continue;
    const Eigen::Vector3f nc = normals[i].getNormalVector3fMap();
    if (!nc.allFinite()) continue;
    Eigen::Vector3d np = (probe_T_cam1.linear() * nc).cast<double>();
    if (np.z() < 0) np = -np;  // eq. (1)
    sum += np;
    ++n;
  }
  if (used) *used = n;
  return n > 0 ? Eigen::Vector3f(sum.normalized().cast<float>()) : Eigen::Vector3f::Zero();
}

}  // namespace asee::bench
