// SPDX-License-Identifier: MIT
// Downstream check of asee::pcl: every perception stage, one by one, on two organized
// pcl::PointCloud<pcl::PointXYZ> with NaN holes (as a RealSense driver gives them), gives the
// pipeline's result exactly, and that result is the plane's normal. The clouds are a tilted
// plane through the probe tip ray-cast by two pinhole cameras at the A-SEE 2.0 rig's transforms.
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The plane {p : n.(p - p0) = 0}, given in cam1, as camera `cam1_T_cam` sees it: 424x240 pixels,
// f = 213 px; every 11th pixel (in a diagonal pattern) and one 40x20 block are holes.
Cloud render(const Eigen::Isometry3f& cam1_T_cam, const Eigen::Vector3f& p0_cam1, const Eigen::Vector3f& n_cam1) {
  const int w = 424, h = 240;
  const float f = 213.0f, cx = 211.5f, cy = 119.5f;
  const Eigen::Isometry3f cam_T_cam1 = cam1_T_cam.inverse();
  const Eigen::Vector3f p0 = cam_T_cam1 * p0_cam1, n = cam_T_cam1.linear() * n_cam1;
  Cloud c(w, h);
  c.is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3f d((u - cx) / f, (v - cy) / f, 1.0f);
      const float t = n.dot(p0) / n.dot(d);
      const bool hole = (u * 7 + v * 3) % 11 == 0 || (u >= 300 && u < 340 && v >= 40 && v < 60);
      const Eigen::Vector3f p = t * d;
      c(u, v) = hole || !(t > 0.0f) ? pcl::PointXYZ(nan, nan, nan) : pcl::PointXYZ(p.x(), p.y(), p.z());
    }
  }
  return c;
}

int fail(const char* what) {
  std::fprintf(stderr, "consumer_pcl_stages: %s\n", what);
  return 1;
}

}  // namespace

int main() {
  const Eigen::Isometry3f cam1_T_cam2 = asee::asee2::cam1_T_cam2<float>();
  const Eigen::Isometry3f cam1_T_probe = asee::asee2::cam1_T_probe<float>();
  // The skin: a plane through the probe tip, its normal 10 deg off the probe axis.
  const Eigen::Vector3f n_probe = Eigen::AngleAxisf(0.17453293f, Eigen::Vector3f(1, 0.5f, 0).normalized()) * Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f n_cam1 = cam1_T_probe.linear() * n_probe;
  const Cloud c1 = render(Eigen::Isometry3f::Identity(), cam1_T_probe.translation(), n_cam1);
  const Cloud c2 = render(cam1_T_cam2, cam1_T_probe.translation(), n_cam1);

  // The pipeline.
  asee::PerceptionPipeline<> pipe;
  if (pipe.set_rig(cam1_T_cam2, cam1_T_probe) != asee::Status::kOk) return fail("rig");
  const asee::NormalEstimate whole = pipe.process(c1, c2).estimate;
  if (!whole.valid()) return fail(asee::to_string(whole.status));

  // The same stages, one by one; each reads the previous one's output as it is.
  asee::ZCrop crop;
  asee::Downsample downsample;
  asee::Fusion fusion;
  asee::ProbeExclusion exclusion;
  asee::VoxelGrid voxel_grid;
  asee::StatisticalOutlierRemoval outliers;
  asee::NormalEstimator estimator;
  std::vector<std::uint32_t> idx1, idx2, sel1, sel2, kept;
  asee::FusedCloud fused;
  std::vector<Eigen::Vector3f> voxels, filtered;
  std::vector<asee::VoxelCameras> cameras;  // each kept voxel's cameras
  if (crop.apply(c1, idx1).status != asee::Status::kOk || crop.apply(c2, idx2).status != asee::Status::kOk)
    return fail("crop");
  if (downsample.apply(idx1, sel1).status != asee::Status::kOk || downsample.apply(idx2, sel2).status != asee::Status::kOk)
    return fail("downsample");
  if (fusion.apply(c1, sel1, c2, sel2, cam1_T_cam2, fused).status != asee::Status::kOk) return fail("fusion");
  if (exclusion.apply(fused, cam1_T_probe).status != asee::Status::kOk) return fail("probe exclusion");
  if (voxel_grid.apply(fused, voxels).status != asee::Status::kOk) return fail("voxel grid");
  if (outliers.apply(voxels, kept).status != asee::Status::kOk) return fail("outlier removal");
  for (std::uint32_t i : kept) {
    filtered.push_back(voxels[i]);
    cameras.push_back(voxel_grid.cameras()[i]);
  }
  const asee::NormalEstimate one_by_one = estimator.apply(filtered, cam1_T_probe, &cameras);
  if (!one_by_one.valid()) return fail(asee::to_string(one_by_one.status));

  if (one_by_one.normal_probe != whole.normal_probe || one_by_one.points_used != whole.points_used)
    return fail("the stages one by one and the pipeline disagree");
  const double err = std::acos(std::min(1.0, static_cast<double>(whole.normal_probe.dot(n_probe)))) * 57.29577951308232;
  // Noise-free points: only the float arithmetic and the fit's weights separate it from the truth.
  if (!(err < 0.05)) return fail("the normal is not the plane's");
  std::printf("consumer_pcl_stages: %zu + %zu points with holes, stages one by one = pipeline, %.4f deg off the plane\n",
              c1.size(), c2.size(), err);
  return 0;
}
