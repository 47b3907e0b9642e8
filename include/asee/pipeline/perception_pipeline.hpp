// SPDX-License-Identifier: MIT
// PerceptionPipeline: the paper's per-frame chain (Sec. II-C) as a policy-template composition:
// z-crop -> downsample (per camera) -> fusion -> probe exclusion -> voxel grid -> statistical
// outlier removal -> normal estimator. Every filter default is the paper's; the estimator
// defaults to the tip surface fit (the most accurate on narrow, curved anatomy) and takes the
// paper's ROI average with estimator.settings.method = NormalMethod::kPaper. Opt-in,
// roi_precrop restricts the voxel grid, outlier removal and estimator to the points that can
// reach the ROI (when the estimator says which region it reads: stage_contract.hpp).
// Each stage is a public member whose `settings` may be changed between frames. All buffers are
// members and reused, so after the first frames of a given size nothing is allocated.
#pragma once

#include "asee/core/asee2_rig.hpp"
#include "asee/core/rigid_motion.hpp"
#include "asee/perception/downsample.hpp"
#include "asee/perception/fusion.hpp"
#include "asee/perception/probe_exclusion.hpp"
#include "asee/perception/normal_estimator.hpp"
#include "asee/perception/statistical_outlier_removal.hpp"
#include "asee/perception/voxel_grid.hpp"
#include "asee/perception/z_crop.hpp"
#include "asee/pipeline/perception_result.hpp"
#include "asee/pipeline/stage_contract.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

namespace asee {

template <class Crop = ZCrop, class Sampler = Downsample, class Fuse = Fusion, class Exclude = ProbeExclusion,
          class Voxel = VoxelGrid, class Outlier = StatisticalOutlierRemoval, class Estimator = NormalEstimator>
class PerceptionPipeline {
  // Each slot's shape (asee/pipeline/stage_contract.hpp), one message per slot naming its
  // member; crop and fusion are checked in process(), against the cloud types it is given.
  static_assert(contract::is_sampler<Sampler>,
                "PerceptionPipeline slot Sampler (member downsample) needs "
                "StageResult apply(const std::vector<std::uint32_t>& in, std::vector<std::uint32_t>& out)");
  static_assert(contract::is_exclusion<Exclude>,
                "PerceptionPipeline slot Exclude (member probe_exclusion) needs "
                "StageResult apply(FusedCloud& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe)");
  static_assert(contract::is_voxel_grid<Voxel>,
                "PerceptionPipeline slot Voxel (member voxel_grid) needs "
                "StageResult apply(const FusedCloud& in, std::vector<Eigen::Vector3f>& out)");
  static_assert(contract::is_outlier<Outlier>,
                "PerceptionPipeline slot Outlier (member outlier_removal) needs "
                "StageResult apply(const std::vector<Eigen::Vector3f>& in, std::vector<std::uint32_t>& kept)");
  static_assert(contract::is_estimator<Estimator>,
                "PerceptionPipeline slot Estimator (member estimator) needs NormalEstimate "
                "apply(const std::vector<Eigen::Vector3f>& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe)");
  static_assert(!contract::misshapen_precrop<Estimator>,
                "PerceptionPipeline slot Estimator (member estimator): precrop_half_extent must be "
                "Eigen::Vector2f precrop_half_extent(float margin) const");
  static_assert(contract::optional_members_fit<Crop>() && contract::optional_members_fit<Sampler>() &&
                contract::optional_members_fit<Fuse>() && contract::optional_members_fit<Exclude>() &&
                contract::optional_members_fit<Voxel>() && contract::optional_members_fit<Outlier>() &&
                contract::optional_members_fit<Estimator>());

 public:
  Crop crop;
  Sampler downsample;
  Fuse fusion;
  Exclude probe_exclusion;
  Voxel voxel_grid;
  Outlier outlier_removal;
  Estimator estimator;
  /// eq. (4) takes min(d_z) over the processed cloud; a single stray point (a flying pixel at the
  /// probe's edge that survived the filters) would end landing early, so the pipeline reports
  /// the z below which this fraction of the filtered points lie [1]. 0 gives the plain minimum.
  float near_dz_quantile = 0.01f;

  /// Opt-in ROI pre-crop, valid when only the probe normal is asked for: in the probe-exclusion
  /// pass (stage e, in its probe frame, which set_rig makes the estimator's) it also removes every
  /// point farther than `margin` outside the estimator's ROI prism (|x| <= half_x + reach,
  /// |y| <= half_y + reach, any depth), so the voxel grid, the outlier removal and the estimator
  /// cost what that region holds (a quarter of the voxels on the benchmark abdomen, under a third
  /// on a forearm), organized or unorganized clouds alike. Crop and downsample still see the whole
  /// image: the downsample's strata follow the count of all its valid pixels, so a crop before it
  /// would change which points are sampled; after it, every point kept is one the full chain has.
  /// The margin covers what outside the ROI can move the normal: a ROI voxel's centroid takes
  /// points up to sqrt(3) leaf away; its k = 50 outlier-removal neighbours lie within its k-th
  /// neighbour distance (<= 20 mm for the kept ROI voxels of the benchmark scenes, 4 mm voxels),
  /// each a centroid of points up to sqrt(3) leaf away again: 2 sqrt(3) 4 mm + 20 mm = 34 mm,
  /// so the ROI's neighbourhoods are exact. The tip fit reads only ROI points; the paper's average
  /// adds its local-normal radius (reach = margin + radius).
  /// Not bit-identical: the outlier threshold is the mean + sigma of the neighbour distances of
  /// the whole, now smaller, cloud, so points near it flip. The 50 mm default (16 mm beyond the
  /// exact-neighbourhood bound: it halves the effect against 35 mm) keeps the tip normal within
  /// 0.03 deg mean, 0.08 deg max of the full chain's on the benchmark abdomen over ten noise and
  /// sampling seeds (the full chain's own seed-to-seed spread there: 0.08 deg rms), 0.04-0.08 /
  /// 0.36 deg on a forearm (spread 0.11 rms); BenchmarkScenes.RoiPrecropNormalAgreesWithTheFullChain
  /// holds it. near_dz is then taken over the cropped region (the skin near the probe: 0.25 mm
  /// nearer on that abdomen).
  /// The pre-crop asks the estimator for the region it reads (precrop_half_extent(margin)) and
  /// hands it to the exclusion's apply(cloud, cam1_T_probe, keep_half_xy_probe); with a stage
  /// that lacks either there is none (kRoiPrecrop false: no roi_precrop setting is offered,
  /// process() never crops, and validate_perception refuses enabled = true).
  struct RoiPrecropSettings {
    bool enabled = false;
    float margin = 0.05f;  ///< dilation of the ROI [m]
  } roi_precrop;
  static constexpr bool kRoiPrecrop = contract::has_precrop<Estimator> && contract::takes_precrop<Exclude>;

  /// The pre-crop's half extents in the probe frame's x and y [m]: the estimator's, for
  /// roi_precrop.margin (the default estimator: ROI + margin + its reach).
  Eigen::Vector2f roi_precrop_half_extent() const {
    static_assert(contract::has_precrop<Estimator>,
                  "PerceptionPipeline slot Estimator (member estimator) has no "
                  "Eigen::Vector2f precrop_half_extent(float margin) const: no ROI pre-crop");
    return estimator.precrop_half_extent(roi_precrop.margin);
  }

  /// Calls f(stage) for each slot's stage, in the chain's order (crop ... estimator); Self is
  /// this pipeline type, const when the stages are only read.
  template <class Self, class F>
  static void visit_stages(Self& p, F&& f) {
    f(p.crop);
    f(p.downsample);
    f(p.fusion);
    f(p.probe_exclusion);
    f(p.voxel_grid);
    f(p.outlier_removal);
    f(p.estimator);
  }

  /// The rig's transforms [m], held here once and handed to the stages that use them (fusion:
  /// cam1_T_cam2; probe exclusion, ROI pre-crop and estimator: cam1_T_probe). a_T_b maps points
  /// from b into a. Defaults: the A-SEE 2.0 rig (asee2_rig.hpp).
  struct Rig {
    Eigen::Isometry3f cam1_T_cam2 = asee2::cam1_T_cam2<float>();
    Eigen::Isometry3f cam1_T_probe = asee2::cam1_T_probe<float>();
  };

  /// Replaces the rig; kInvalidArgument (nothing changed) unless both are rigid motions
  /// (is_rigid_motion: finite, rotation orthonormal within 1e-4, determinant +1).
  Status set_rig(const Eigen::Isometry3f& cam1_T_cam2, const Eigen::Isometry3f& cam1_T_probe) {
    if (!is_rigid_motion(cam1_T_cam2) || !is_rigid_motion(cam1_T_probe)) return Status::kInvalidArgument;
    rig_ = Rig{cam1_T_cam2, cam1_T_probe};
    return Status::kOk;
  }
  const Rig& rig() const { return rig_; }

  /// Runs one frame pair. Either camera may be empty (a dropped camera); each cloud is in its
  /// own camera's frame. The returned reference stays valid until the next call.
  template <class Cloud1, class Cloud2>
  const PerceptionResult& process(const Cloud1& cam1, const Cloud2& cam2) {
    static_assert(contract::is_crop<Crop, Cloud1> && contract::is_crop<Crop, Cloud2>,
                  "PerceptionPipeline slot Crop (member crop) needs "
                  "StageResult apply(const Cloud& cloud, std::vector<std::uint32_t>& kept) for both clouds' types");
    static_assert(contract::is_fusion<Fuse, Cloud1, Cloud2>,
                  "PerceptionPipeline slot Fuse (member fusion) needs StageResult apply(const Cloud1&, "
                  "const std::vector<std::uint32_t>& sel1, const Cloud2&, const std::vector<std::uint32_t>& sel2, "
                  "const Eigen::Isometry3f& cam1_T_cam2, FusedCloud& out)");
    using clock = std::chrono::steady_clock;
    PerceptionResult& r = result_;
    r = PerceptionResult{};
    const auto t0 = clock::now();
    const StageResult c1 = crop.apply(cam1, idx1_), c2 = crop.apply(cam2, idx2_);
    r.counts.cam1_in = c1.points_in;
    r.counts.cam2_in = c2.points_in;
    r.counts.cam1_cropped = c1.points_out;
    r.counts.cam2_cropped = c2.points_out;
    const auto t1 = clock::now();
    const StageResult d1 = downsample.apply(idx1_, sel1_), d2 = downsample.apply(idx2_, sel2_);
    r.counts.cam1_sampled = d1.points_out;
    r.counts.cam2_sampled = d2.points_out;
    const auto t2 = clock::now();
    const StageResult f = fusion.apply(cam1, sel1_, cam2, sel2_, rig_.cam1_T_cam2, fused_);
    r.counts.fused = f.points_out;
    const auto t3 = clock::now();
    const StageResult e = exclude_probe();
    r.counts.after_probe_exclusion = e.points_out;
    const auto t4 = clock::now();
    const StageResult v = voxel_grid.apply(fused_, voxels_);
    r.counts.after_voxel_grid = v.points_out;
    const auto t5 = clock::now();
    const StageResult o = outlier_removal.apply(voxels_, kept_);
    filtered_.resize(kept_.size());
    for (std::size_t i = 0; i < kept_.size(); ++i) filtered_[i] = voxels_[kept_[i]];
    const std::vector<VoxelCameras>* cameras = nullptr;  // each kept voxel's cameras, when known
    cameras_.clear();
    if constexpr (contract::passes_cameras<Voxel, Estimator>) {
      const std::vector<VoxelCameras>& all = voxel_grid.cameras();
      if (all.size() == voxels_.size()) {
        cameras_.resize(kept_.size());
        for (std::size_t i = 0; i < kept_.size(); ++i) cameras_[i] = all[kept_[i]];
        cameras = &cameras_;
      }
    }
    r.counts.after_outlier_removal = filtered_.size();
    const auto t6 = clock::now();
    // One rule: in stage order, the first status other than kOk names the frame's cause, and the
    // estimator never sees a failed cloud. Tolerated by design: a camera with no points at the
    // per-camera stages (a dropped camera; fusion says kEmptyInput when both are), and outlier
    // removal's kTooFewPoints (no voxels to judge: the estimator then has nothing, kEmptyInput).
    Status s = Status::kOk;
    const auto fold = [&s](const StageResult& sr, Status tolerated) {
      if (s == Status::kOk && sr.status != Status::kOk && sr.status != tolerated) s = sr.status;
    };
    for (const StageResult* sr : {&c1, &c2, &d1, &d2}) fold(*sr, Status::kEmptyInput);
    for (const StageResult* sr : {&f, &e, &v}) fold(*sr, Status::kOk);
    fold(o, Status::kTooFewPoints);
    if (s == Status::kOk && !filtered_.empty()) {
      if constexpr (contract::passes_cameras<Voxel, Estimator>) {
        r.estimate = estimator.apply(filtered_, rig_.cam1_T_probe, cameras);
      } else {
        r.estimate = estimator.apply(filtered_, rig_.cam1_T_probe);
      }
      z_.resize(filtered_.size());
      for (std::size_t i = 0; i < filtered_.size(); ++i) z_[i] = filtered_[i].z();
      const float qf = std::clamp(near_dz_quantile, 0.0f, 1.0f);
      const auto k = static_cast<std::size_t>(qf * static_cast<float>(z_.size() - 1));
      std::nth_element(z_.begin(), z_.begin() + static_cast<std::ptrdiff_t>(k), z_.end());
      r.near_dz = z_[k];
    } else {
      r.estimate.status = s == Status::kOk ? Status::kEmptyInput : s;
    }
    const auto t7 = clock::now();
    auto sec = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    r.timings = {sec(t0, t1), sec(t1, t2), sec(t2, t3), sec(t3, t4), sec(t4, t5), sec(t5, t6), sec(t6, t7), sec(t0, t7)};
    return r;
  }

  /// The filtered, fused cloud in cam1 of the last frame (input of the estimator) [m].
  const std::vector<Eigen::Vector3f>& filtered_cloud() const { return filtered_; }
  /// Of the filtered cloud, each point's cameras (parallel to it); empty when the voxel grid or
  /// the estimator does not carry them.
  const std::vector<VoxelCameras>& filtered_cameras() const { return cameras_; }
  /// The fused cloud after probe exclusion of the last frame [m].
  const FusedCloud& fused_cloud() const { return fused_; }
  const PerceptionResult& last() const { return result_; }

 private:
  /// Stage e, with the ROI pre-crop when it is on (and the stages offer it).
  StageResult exclude_probe() {
    if constexpr (kRoiPrecrop) {
      if (roi_precrop.enabled) return probe_exclusion.apply(fused_, rig_.cam1_T_probe, roi_precrop_half_extent());
    }
    return probe_exclusion.apply(fused_, rig_.cam1_T_probe);
  }

  Rig rig_;
  PerceptionResult result_;
  std::vector<std::uint32_t> idx1_, idx2_, sel1_, sel2_, kept_;
  FusedCloud fused_;
  std::vector<Eigen::Vector3f> voxels_, filtered_;
  std::vector<float> z_;
  std::vector<VoxelCameras> cameras_;
};

}  // namespace asee
