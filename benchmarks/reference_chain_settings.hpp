// SPDX-License-Identifier: MIT
// The parameters of the reference chains the benchmark times beside asee (the paper's chain, Sec.
// II-C, built from PCL in pcl_reference_chain.hpp and from Open3D in open3d_reference_chain.hpp),
// in one struct so the chains cannot drift apart. The defaults are the library's.
#pragma once

#include <asee/pipeline/perception_pipeline.hpp>

namespace asee::bench {

struct ReferenceChainSettings {
  Eigen::Isometry3f cam1_T_cam2 = asee2::cam1_T_cam2<float>();    ///< cam2 in cam1 [m]
  Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();  ///< probe tip in cam1 [m]
  float z_min = 0.02f, z_max = 0.25f;                             ///< depth crop [m]
  unsigned samples = 35000;                                       ///< random sample per camera [points]
  unsigned seed = 1;                                              ///< sampling seed, set before each camera
  /// Probe exclusion box in the probe frame [m].
  Eigen::Vector3f box_min = ProbeExclusion::Settings{}.box_min_probe, box_max = ProbeExclusion::Settings{}.box_max_probe;
  float leaf = VoxelGrid::Settings{}.leaf;                        ///< voxel edge [m]
  int sor_k = 50;                                                 ///< outlier removal: neighbours, not counting the point [points]
  double sor_std = 1.0;                                           ///< outlier removal: threshold [standard deviations]
  float normal_radius = LocalNormals::Settings{}.radius;          ///< normal neighbourhood radius [m]
  float roi_half = 0.05f;                                         ///< ROI half side around the tip, eq. (1) [m]
};

}  // namespace asee::bench
