// SPDX-License-Identifier: MIT
// PerceptionPipelines with one slot's stage missing a member the slot needs, or with an optional
// member in another shape, or asked for what their stages do not offer. run_slot_cases.cmake
// compiles this file alone (well formed: it must compile) and with ASEE_BAD_CASES (one
// translation unit for all, the headers being most of the time), and expects each case's
// static_assert, which names the slot and the member.
#include <asee/pipeline/perception_pipeline.hpp>

#include <cstdint>
#include <vector>

namespace {

using namespace asee;
using Points = std::vector<Eigen::Vector3f>;
using Indices = std::vector<std::uint32_t>;

// Stages of the right shape that do nothing (cheap to instantiate); each case swaps one.
struct Crop {
  template <class Cloud>
  StageResult apply(const Cloud&, Indices&) { return {}; }
};
struct Sampler {
  StageResult apply(const Indices&, Indices&) { return {}; }
};
struct Fuse {
  template <class C1, class C2>
  StageResult apply(const C1&, const Indices&, const C2&, const Indices&, const Eigen::Isometry3f&, FusedCloud&) {
    return {};
  }
};
struct Exclude {
  StageResult apply(FusedCloud&, const Eigen::Isometry3f&) { return {}; }
  StageResult apply(FusedCloud&, const Eigen::Isometry3f&, const Eigen::Vector2f&) { return {}; }
};
struct Voxel {
  StageResult apply(const FusedCloud&, Points&) { return {}; }
};
struct Outlier {
  StageResult apply(const Points&, Indices&) { return {}; }
};
struct Estimator {  // no precrop_half_extent: fine in its slot, but no ROI pre-crop
  NormalEstimate apply(const Points&, const Eigen::Isometry3f&) { return {}; }
};

struct NoApply {};  // a stage without the member its slot needs

/// A crop whose visit_settings is a non-static member: a const pipeline could not be visited.
struct MemberVisitCrop : Crop {
  float z = 0.0f;
  template <class F>
  void visit_settings(F&& f) {
    f(SettingInfo{"crop/z", "z", "m", "z", Range::closed(0, 1)}, z);
  }
};

/// A sampler whose static visit_settings takes only a non-const stage: docs could not read it.
struct NonConstVisitSampler : Sampler {
  std::size_t n = 1;
  template <class F>
  static void visit_settings(NonConstVisitSampler& self, F&& f) {
    f(SettingInfo{"sampler/n", "n", "points", "n", Range::closed(1, 10)}, self.n);
  }
};

/// An estimator whose precrop_half_extent takes no margin.
struct PrecropWithoutMargin : Estimator {
  Eigen::Vector2f precrop_half_extent() const { return Eigen::Vector2f::Zero(); }
};

/// A voxel grid whose check_settings returns a bool.
struct BoolCheckVoxel : Voxel {
  bool check_settings() const { return true; }
};

/// Builds and runs a pipeline of these stages: instantiates the class and process().
template <class P>
int run() {
  P p;
  const Points cloud;
  return static_cast<int>(p.process(cloud, cloud).estimate.status);
}

}  // namespace

int main() {
  int r = run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, Voxel, Outlier, Estimator>>();
#ifdef ASEE_BAD_CASES
  r += run<PerceptionPipeline<Crop, NoApply, Fuse, Exclude, Voxel, Outlier, Estimator>>();         // 1
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, NoApply, Voxel, Outlier, Estimator>>();         // 2
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, NoApply, Outlier, Estimator>>();       // 3
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, Voxel, NoApply, Estimator>>();         // 4
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, Voxel, Outlier, NoApply>>();           // 5
  r += run<PerceptionPipeline<NoApply, Sampler, Fuse, Exclude, Voxel, Outlier, Estimator>>();      // 6
  r += run<PerceptionPipeline<Crop, Sampler, NoApply, Exclude, Voxel, Outlier, Estimator>>();      // 7
  r += run<PerceptionPipeline<MemberVisitCrop, Sampler, Fuse, Exclude, Voxel, Outlier, Estimator>>();  // 8
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, Voxel, Outlier, PrecropWithoutMargin>>();  // 9
  r += run<PerceptionPipeline<Crop, Sampler, Fuse, Exclude, BoolCheckVoxel, Outlier, Estimator>>();    // 10
  r += run<PerceptionPipeline<Crop, NonConstVisitSampler, Fuse, Exclude, Voxel, Outlier, Estimator>>();  // 8, again
  // 11: the ROI pre-crop's extent asked of an estimator without precrop_half_extent.
  const PerceptionPipeline<Crop, Sampler, Fuse, Exclude, Voxel, Outlier, Estimator> no_precrop;
  r += static_cast<int>(no_precrop.roi_precrop_half_extent().x());
#endif
  return r;
}
