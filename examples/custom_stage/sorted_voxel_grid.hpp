// SPDX-License-Identifier: MIT
// A user's own voxel grid for PerceptionPipeline's Voxel slot (asee_custom_stage.cpp): one point
// per occupied voxel at the centroid of its points, found by sorting the points' voxel keys. It
// has the slot's apply (pipeline/stage_contract.hpp) and describes its one setting
// (visit_settings), so the pipeline's tools offer it as a flag and the ROS node as a ~param.
// Its buffers are members, reused from frame to frame.
#pragma once

#include <asee/core/setting.hpp>
#include <asee/core/stage_result.hpp>
#include <asee/points/fused_cloud.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace custom {

class SortedVoxelGrid {
 public:
  struct Settings {
    float leaf = 0.005f;  ///< voxel edge [m]
  } settings;

  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(asee::SettingInfo{"sorted_voxel_grid/leaf", "grid-leaf", "m", "sorted voxel grid: voxel edge",
                        asee::Range::above(0, 1)},
      self.settings.leaf);
  }

  /// Non-finite points are skipped; voxels come out in key order.
  asee::StageResult apply(const asee::FusedCloud& in, std::vector<Eigen::Vector3f>& out) {
    asee::StageResult r;
    r.points_in = in.size();
    out.clear();
    if (!(settings.leaf > 0.0f) || !std::isfinite(settings.leaf)) {
      r.status = asee::Status::kInvalidArgument;
      return r;
    }
    keyed_.clear();
    const double inv = 1.0 / static_cast<double>(settings.leaf);
    constexpr double kHalfRange = 1048576.0;  // 21 bits per axis: +-2^20 voxels around the origin
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Array3d v = (in.points[i].cast<double>() * inv).array().floor();
      if (!v.allFinite() || (v.abs() >= kHalfRange).any()) continue;  // holes, and points out of reach
      const auto axis = [&v](int a) { return static_cast<std::uint64_t>(v(a) + kHalfRange); };
      keyed_.emplace_back(axis(0) | axis(1) << 21 | axis(2) << 42, static_cast<std::uint32_t>(i));
    }
    std::sort(keyed_.begin(), keyed_.end());
    for (std::size_t a = 0; a < keyed_.size();) {
      std::size_t b = a;
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (; b < keyed_.size() && keyed_[b].first == keyed_[a].first; ++b) sum += in.points[keyed_[b].second];
      out.push_back(sum / static_cast<float>(b - a));
      a = b;
    }
    r.points_out = out.size();
    r.status = out.empty() ? asee::Status::kEmptyInput : asee::Status::kOk;
    return r;
  }

 private:
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed_;  // (voxel key, point index)
};

}  // namespace custom
