// SPDX-License-Identifier: MIT
// The perception pipeline's settings, each once (core/setting.hpp): visit_perception_settings
// hands every setting's description and field to a visitor; the tools' flags, the ROS
// perception node's parameters, docs/settings.md and validate_perception() below are made from
// it. Each stage describes its own settings (its visit_settings, pipeline/stage_contract.hpp),
// so a stage of your own in a slot brings its settings with it; the pipeline adds its own.
// Defaults are the fields' own initializers. The rig's transforms are not settings here: they
// are the rig (PerceptionPipeline::set_rig, rig.json, the ROS ~cam1_T_cam2 / ~cam1_T_probe).
#pragma once

#include "asee/core/setting.hpp"
#include "asee/pipeline/perception_pipeline.hpp"

#include <string>
#include <type_traits>

namespace asee {

/// Calls f(const SettingInfo&, field&) for every setting of `p` (a PerceptionPipeline, const
/// to read only): each slot's stage's, in the chain's order, for the stages that describe
/// theirs, then the pipeline's own (roi_precrop only when the pipeline can pre-crop).
template <class P, class F>
void visit_perception_settings(P& p, F&& f) {
  using Pipeline = std::remove_const_t<P>;
  Pipeline::visit_stages(p, [&f](auto& stage) { contract::visit_stage_settings(stage, f); });
  f(SettingInfo{"near_dz_quantile", "near-dz-quantile", "1",
                "eq. (4)'s min(d_z): the depth quantile reported (0: the plain minimum)", Range::closed(0, 1)},
    p.near_dz_quantile);
  if constexpr (Pipeline::kRoiPrecrop) {
    f(SettingInfo{"roi_precrop/enabled", "roi-precrop", "", "only the region that can reach the ROI is filtered"},
      p.roi_precrop.enabled);
    f(SettingInfo{"roi_precrop/margin", "roi-precrop-margin", "m", "ROI pre-crop: dilation of the ROI",
                  Range::closed(0, 1)},
      p.roi_precrop.margin);
  }
}

/// Every setting inside its range, then each stage's rules between its own settings
/// (check_settings), then the rules between stages; "" when all hold, else one line naming the
/// first that does not.
template <class P>
std::string validate_perception(const P& p) {
  if (std::string why = first_out_of_range([&p](auto&& f) { visit_perception_settings(p, f); }); !why.empty())
    return why;
  std::string why;
  P::visit_stages(p, [&why](const auto& stage) {
    if (why.empty()) why = contract::check_stage_settings(stage);
  });
  if (!why.empty()) return why;
  if constexpr (!P::kRoiPrecrop) {
    if (p.roi_precrop.enabled)
      return "roi_precrop/enabled: this pipeline cannot pre-crop (its estimator has no precrop_half_extent or its "
             "probe exclusion no prism)";
  }
  // The library's tip fit grows its region over the library's voxel centroids; neighbours on a
  // tilted surface lie up to about two voxel edges apart, so a shorter reach breaks the skin into
  // islands. (A stage of your own states its rules in its check_settings.)
  if constexpr (std::is_same_v<decltype(p.voxel_grid), VoxelGrid> && std::is_same_v<decltype(p.estimator), NormalEstimator>) {
    if (!(p.estimator.tip.settings.connect_radius >= 2.0f * p.voxel_grid.settings.leaf))
      return "tip/connect_radius must be at least 2 voxel_grid/leaf";
  }
  return {};
}

}  // namespace asee
