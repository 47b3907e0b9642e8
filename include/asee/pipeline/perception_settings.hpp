// SPDX-License-Identifier: MIT
// The perception pipeline's settings, each once (core/setting.hpp): visit_perception_settings
// hands every setting's description and field to a visitor; the tools' flags, the ROS
// perception node's parameters, docs/settings.md and validate() below are made from it.
// Defaults are the fields' own initializers. The rig's transforms are not settings here: they
// are the rig (PerceptionPipeline::set_rig, rig.json, the ROS ~cam1_T_cam2 / ~cam1_T_probe).
#pragma once

#include "asee/core/setting.hpp"
#include "asee/pipeline/perception_pipeline.hpp"

#include <string>

namespace asee {

/// Calls f(const SettingInfo&, field&) for every setting of `p` (a PerceptionPipeline, const
/// to read only); the estimator's method comes as a Choice<NormalMethod>.
template <class P, class F>
void visit_perception_settings(P& p, F&& f) {
  constexpr double kBig = 1e8;
  f(SettingInfo{"z_crop/z_min", "z-min", "m", "z-crop: nearest kept depth (paper, Sec. II-C)", Range::closed(0, 10)},
    p.crop.settings.z_min);
  f(SettingInfo{"z_crop/z_max", "z-max", "m", "z-crop: farthest kept depth (paper, Sec. II-C)", Range::closed(0, 10)},
    p.crop.settings.z_max);
  f(SettingInfo{"downsample/max_points", "max-points", "points", "downsample: points kept per camera (paper)",
                Range::closed(1, kBig)},
    p.downsample.settings.max_points);
  f(SettingInfo{"downsample/seed", "seed", "1", "downsample: sampling seed; equal seeds give equal selections",
                Range::closed(0, 4294967295.0)},
    p.downsample.settings.seed);
  f(SettingInfo{"probe_exclusion/box_min_probe", "box-min", "m",
                "probe exclusion: box corner in the probe frame (a C1-6-sized head with a 5 mm margin)",
                Range::closed(-1, 1)},
    p.probe_exclusion.settings.box_min_probe);
  f(SettingInfo{"probe_exclusion/box_max_probe", "box-max", "m", "probe exclusion: the opposite corner",
                Range::closed(-1, 1)},
    p.probe_exclusion.settings.box_max_probe);
  f(SettingInfo{"voxel_grid/leaf", "leaf", "m", "voxel grid: voxel edge (this library's choice; the paper gives none)",
                Range::above(0, 1)},
    p.voxel_grid.settings.leaf);
  f(SettingInfo{"voxel_grid/min_points_per_voxel", "min-points-per-voxel", "points",
                "voxel grid: voxels with fewer points are dropped", Range::closed(1, kBig)},
    p.voxel_grid.settings.min_points_per_voxel);
  f(SettingInfo{"outlier_removal/k", "sor-k", "points", "outlier removal: neighbours per point (the paper's PCL chain)",
                Range::closed(1, 1000)},
    p.outlier_removal.settings.k);
  f(SettingInfo{"outlier_removal/std_mul", "sor-std", "1",
                "outlier removal: threshold in standard deviations (the paper's PCL chain)", Range::closed(-10, 100)},
    p.outlier_removal.settings.std_mul);
  using Method = std::conditional_t<std::is_const_v<P>, const NormalMethod, NormalMethod>;
  f(SettingInfo{"estimator/method", "estimator", "",
                "normal estimator: 'tip' (surface fit at the tip) or 'paper' (ROI average, eq. 1)"},
    Choice<Method>{p.estimator.settings.method, &to_string, &parse_normal_method, "'tip' or 'paper'"});
  f(SettingInfo{"roi/half_x", "roi-half-x", "m", "ROI half width along probe x, both estimators (Sec. II-C: 10 cm ROI)",
                Range::above(0, 1)},
    p.estimator.settings.roi.half_x);
  f(SettingInfo{"roi/half_y", "roi-half-y", "m", "ROI half width along probe y", Range::above(0, 1)},
    p.estimator.settings.roi.half_y);
  f(SettingInfo{"roi/min_points", "min-points", "points", "paper estimator: fewest local normals for an estimate",
                Range::closed(1, kBig)},
    p.estimator.settings.roi.min_points);
  f(SettingInfo{"tip/seed_radius", "seed-radius", "m", "tip estimator: seeds within this distance of the probe axis",
                Range::above(0, 1)},
    p.estimator.tip.settings.seed_radius);
  f(SettingInfo{"tip/seed_fallback_radius", "seed-fallback-radius", "m",
                "tip estimator: ... or within this one when none is (0: no fallback)", Range::closed(0, 1)},
    p.estimator.tip.settings.seed_fallback_radius);
  f(SettingInfo{"tip/connect_radius", "connect-radius", "m",
                "tip estimator: region-growing neighbour distance (at least 2 voxel edges)", Range::above(0, 1)},
    p.estimator.tip.settings.connect_radius);
  f(SettingInfo{"tip/fit_radius", "fit-radius", "m", "tip estimator: points within this distance of the axis are fitted",
                Range::above(0, 1)},
    p.estimator.tip.settings.fit_radius);
  f(SettingInfo{"tip/fit_sigma", "fit-sigma", "m", "tip estimator: Gaussian weight width over the distance to the axis",
                Range::above(0, 1)},
    p.estimator.tip.settings.fit_sigma);
  f(SettingInfo{"tip/min_fit_points", "min-fit-points", "points",
                "tip estimator: fewer fitted points give kTooFewPoints (a plane needs 3)", Range::closed(3, kBig)},
    p.estimator.tip.settings.min_fit_points);
  f(SettingInfo{"tip/min_shared_voxels", "min-shared-voxels", "voxels",
                "tip estimator: voxels with both cameras' points needed to take out camera 2's offset (0: never)",
                Range::closed(0, kBig)},
    p.estimator.tip.settings.min_shared_voxels);
  f(SettingInfo{"local/radius", "normal-radius", "m",
                "paper estimator: local-normal neighbourhood radius (this library's choice, 3 voxels)",
                Range::above(0, 1)},
    p.estimator.paper.settings.local.radius);
  f(SettingInfo{"local/min_neighbours", "min-neighbours", "points",
                "paper estimator: fewer neighbours give no local normal (a plane needs 3)", Range::closed(3, kBig)},
    p.estimator.paper.settings.local.min_neighbours);
  f(SettingInfo{"min_dz_quantile", "min-dz-quantile", "1",
                "eq. (4)'s min(d_z): the depth quantile reported (0: the plain minimum)", Range::closed(0, 1)},
    p.min_dz_quantile);
  f(SettingInfo{"roi_precrop/enabled", "roi-precrop", "", "only the region that can reach the ROI is filtered"},
    p.roi_precrop.enabled);
  f(SettingInfo{"roi_precrop/margin", "roi-precrop-margin", "m", "ROI pre-crop: dilation of the ROI",
                Range::closed(0, 1)},
    p.roi_precrop.margin);
}

/// Every setting inside its range, then the rules between them; "" when all hold, else one line
/// naming the first that does not.
template <class P>
std::string validate_perception(const P& p) {
  if (std::string why = first_out_of_range([&p](auto&& f) { visit_perception_settings(p, f); }); !why.empty())
    return why;
  if (!(p.crop.settings.z_min < p.crop.settings.z_max)) return "z_crop/z_min must be below z_crop/z_max";
  if (!(p.probe_exclusion.settings.box_min_probe.array() <= p.probe_exclusion.settings.box_max_probe.array()).all())
    return "probe_exclusion/box_min_probe must not exceed box_max_probe in any axis";
  const auto& tip = p.estimator.tip.settings;
  // The region grows over voxel centroids; neighbours on a tilted surface lie up to about two
  // voxel edges apart, so a shorter reach breaks the skin into islands.
  if (!(tip.connect_radius >= 2.0f * p.voxel_grid.settings.leaf))
    return "tip/connect_radius must be at least 2 voxel_grid/leaf";
  if (!(tip.seed_fallback_radius == 0.0f || tip.seed_fallback_radius >= tip.seed_radius))
    return "tip/seed_fallback_radius must be 0 or at least tip/seed_radius";
  return {};
}

}  // namespace asee
