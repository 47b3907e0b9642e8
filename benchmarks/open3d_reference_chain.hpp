// SPDX-License-Identifier: MIT
// The paper's chain (Sec. II-C) built from Open3D 0.16's geometry::PointCloud API, with the
// parameters of pcl_reference_chain.hpp (one ReferenceChainSettings): Crop (z range) ->
// RandomDownSample per camera -> Transform + operator+= -> OrientedBoundingBox probe exclusion ->
// VoxelDownSample -> RemoveStatisticalOutliers -> EstimateNormals (radius search) -> ROI average
// (eq. 1), the same loop as the PCL chain's.
//
// Where Open3D's API differs from PCL's, the call is chosen so that the step does what PCL's does:
//   z crop       PassThrough on z drops non-finite points and keeps z_min <= z <= z_max; an
//                AxisAlignedBoundingBox with x, y at +-1 km and the same z does the same (its
//                comparisons are inclusive and false for NaN).
//   sample       RandomSample keeps every point when there are no more than `samples`, else exactly
//                `samples`; RandomDownSample keeps floor(ratio * n), so ratio = (samples + 0.5) / n.
//                Both are seeded with s.seed before each camera. PCL draws with std::rand (selection
//                sampling), Open3D with a shuffle on its global std::mt19937: same size, other points.
//   exclusion    CropBox with probe_T_cam1 and setNegative(true) drops the points inside the box in
//                the probe frame; the OrientedBoundingBox is that box in cam1 (centre, rotation,
//                extent), and SelectByIndex(inside, invert = true) keeps the rest.
//   voxel grid   centroid per occupied voxel in both; Open3D's grid starts at the cloud's minimum
//                minus half a leaf, PCL's at the origin (an offset below one leaf).
//   outliers     PCL searches sor_k + 1 neighbours and skips the query point; Open3D's kNN returns
//                the point itself at distance 0 and averages over all it asked for, so asking for
//                sor_k + 1 gives every mean distance times sor_k / (sor_k + 1): the cloud's mean and
//                standard deviation scale alike, and the test is PCL's (up to ties: PCL keeps
//                d <= threshold, Open3D d < threshold).
//   normals      NormalEstimation with setRadiusSearch (all neighbours within the radius, no cap) is
//                KDTreeSearchParamRadius; both take the smallest eigenvector of the neighbourhood
//                covariance in closed form (Open3D's fast_normal_computation, PCL's eigen33).
//                PCL gives NaN below 3 neighbours (skipped by the ROI loop), Open3D (0, 0, 1); after
//                the outlier removal on the 4 mm grid a 12 mm ball holds ~25 points, so neither
//                case occurs on the benchmark scenes.
// Open3D stores double coordinates; the clouds are converted before timing, as to_pcl's are.
// Open3D runs its loops with OpenMP: use_one_open3d_thread() makes the chain single-thread like
// the others in asee_bench.
#pragma once

#include <asee/points/traits.hpp>

#include <open3d/geometry/BoundingVolume.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>
#include <omp.h>

#include <cmath>
#include <cstdlib>
#include <memory>

#include "reference_chain_settings.hpp"

namespace asee::bench {

/// Copies any asee cloud (its traits; NaN where no depth) into an Open3D cloud, NaN points kept:
/// the chain's z crop drops them, as PassThrough does for the PCL chain.
template <class Cloud>
void to_open3d(const Cloud& in, open3d::geometry::PointCloud& out) {
  const std::size_t n = cloud_size(in);
  out.Clear();
  out.points_.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.points_[i] = cloud_point(in, i).template cast<double>();
}

/// Open3D's OpenMP loops on one thread, and only its errors printed. Open3D 0.16 sizes some loops
/// with num_threads(EstimateMaxThreads()), which reads omp_get_max_threads() only when
/// OMP_NUM_THREADS is set (else the core count); hence both. Call before the first chain.
inline void use_one_open3d_thread() {
  setenv("OMP_NUM_THREADS", "1", 1);  // POSIX; read by Open3D's EstimateMaxThreads at each call
  omp_set_num_threads(1);             // libgomp read the environment when it loaded
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
}

/// Returns the probe normal (z >= 0) or a zero vector when the ROI is empty.
inline Eigen::Vector3f open3d_reference_chain(const open3d::geometry::PointCloud& cam1,
                                              const open3d::geometry::PointCloud& cam2,
                                              const ReferenceChainSettings& s, std::size_t* used = nullptr) {
  namespace o3g = open3d::geometry;
  constexpr double kFar = 1000.0;  // [m]: x and y are not cropped
  const o3g::AxisAlignedBoundingBox z_range(Eigen::Vector3d(-kFar, -kFar, s.z_min), Eigen::Vector3d(kFar, kFar, s.z_max));
  const auto crop_and_sample = [&](const o3g::PointCloud& in) {
    std::shared_ptr<o3g::PointCloud> cropped = in.Crop(z_range);
    const std::size_t n = cropped->points_.size();
    if (n <= s.samples) return cropped;
    open3d::utility::random::Seed(static_cast<int>(s.seed));
    return cropped->RandomDownSample((static_cast<double>(s.samples) + 0.5) / static_cast<double>(n));
  };
  std::shared_ptr<o3g::PointCloud> fused = crop_and_sample(cam1);
  std::shared_ptr<o3g::PointCloud> b = crop_and_sample(cam2);
  b->Transform(s.cam1_T_cam2.matrix().cast<double>());
  *fused += *b;

  const Eigen::Isometry3d cam1_T_probe = s.cam1_T_probe.cast<double>();
  const Eigen::Vector3d box_min = s.box_min.cast<double>(), box_max = s.box_max.cast<double>();
  const o3g::OrientedBoundingBox box(cam1_T_probe * (0.5 * (box_min + box_max)), cam1_T_probe.linear(), box_max - box_min);
  std::shared_ptr<o3g::PointCloud> boxed = fused->SelectByIndex(box.GetPointIndicesWithinBoundingBox(fused->points_),
                                                                /*invert=*/true);
  std::shared_ptr<o3g::PointCloud> vox = boxed->VoxelDownSample(s.leaf);
  std::shared_ptr<o3g::PointCloud> clean =
      std::get<0>(vox->RemoveStatisticalOutliers(static_cast<std::size_t>(s.sor_k) + 1, s.sor_std));
  clean->EstimateNormals(o3g::KDTreeSearchParamRadius(s.normal_radius));

  const Eigen::Isometry3d probe_T_cam1 = cam1_T_probe.inverse();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < clean->points_.size(); ++i) {
    const Eigen::Vector3d q = probe_T_cam1 * clean->points_[i];
    if (std::fabs(q.x()) > s.roi_half || std::fabs(q.y()) > s.roi_half) continue;
    const Eigen::Vector3d& nc = clean->normals_[i];
    if (!nc.allFinite()) continue;
    Eigen::Vector3d np = probe_T_cam1.linear() * nc;
    if (np.z() < 0) np = -np;  // eq. (1)
    sum += np;
    ++n;
  }
  if (used) *used = n;
  return n > 0 ? Eigen::Vector3f(sum.normalized().cast<float>()) : Eigen::Vector3f::Zero();
}

}  // namespace asee::bench
