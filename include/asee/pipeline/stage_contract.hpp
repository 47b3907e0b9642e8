// SPDX-License-Identifier: MIT
// The contract of PerceptionPipeline's stage slots, checked at compile time (C++17: a detection
// idiom in place of a concept). A slot takes any type whose apply() has the slot's shape; each
// filter returns a StageResult (status, points in and out) and writes into a buffer the pipeline
// owns and the next stage reads, so no stage copies another's output. The estimator returns the
// NormalEstimate, which holds its status.
//   crop       apply(const Cloud&, std::vector<std::uint32_t>& kept)        indices into the cloud
//   downsample apply(const std::vector<std::uint32_t>& in, std::vector<std::uint32_t>& out)
//   fusion     apply(cloud1, sel1, cloud2, sel2, cam1_T_cam2, FusedCloud& out)  points in cam1 [m]
//   exclusion  apply(FusedCloud&, cam1_T_probe)                             in place
//   voxel grid apply(const FusedCloud&, std::vector<Eigen::Vector3f>& out)   centroids [m]
//   outlier    apply(const std::vector<Eigen::Vector3f>&, std::vector<std::uint32_t>& kept)
//   estimator  apply(const std::vector<Eigen::Vector3f>&, cam1_T_probe) -> NormalEstimate
// A slot without its apply fails with a static_assert that names the slot and the member.
// Optional, each used when the stage has it:
//   any slot   template <class Self, class F> static void visit_settings(Self& stage, F&& f):
//              calls f(const SettingInfo&, field) for each of its settings (Self is const when
//              they are only read; core/setting.hpp). visit_perception_settings walks the
//              slots, so the stage's settings reach the tools' flags, the ROS node's
//              parameters, docs/settings.md and validate_perception's ranges.
//   any slot   std::string check_settings() const: the rules between its own settings, ""
//              when they hold, else one line naming the setting (validate_perception).
//   estimator  Eigen::Vector2f precrop_half_extent(float margin) const: the half extents in the
//              probe frame's x and y [m] of the region its estimate reads, dilated by margin
//              [m]; with it and the exclusion's apply(FusedCloud&, cam1_T_probe,
//              const Eigen::Vector2f& keep_half_xy_probe), the pipeline offers the ROI pre-crop
//              (roi_precrop); without either there is no pre-crop.
//   voxel grid + estimator: the voxel grid's cameras() (per voxel, each camera's points and the
//              gap between them) and the estimator's apply(points, cam1_T_probe,
//              const std::vector<VoxelCameras>*), so the estimator can take out an offset
//              between the cameras.
// An optional member that is there in another shape (a non-static visit_settings, a
// precrop_half_extent of another signature) fails with a static_assert too, rather than being
// silently left out.
// The rig's transforms (Eigen::Isometry3f, [m]) are arguments, not stage settings: the pipeline
// holds the one copy (PerceptionPipeline::set_rig) and hands it to the stages that need it.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/perception/normal_estimate.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace asee::contract {

namespace detail {
template <class Void, class R, class S, class... A>
struct apply_returns : std::false_type {};
template <class R, class S, class... A>
struct apply_returns<std::void_t<decltype(std::declval<S&>().apply(std::declval<A>()...))>, R, S, A...>
    : std::is_same<decltype(std::declval<S&>().apply(std::declval<A>()...)), R> {};
}  // namespace detail

/// True when `s.apply(a...)` exists for an lvalue S and returns exactly R.
template <class R, class S, class... A>
inline constexpr bool apply_returns = detail::apply_returns<void, R, S, A...>::value;

using Indices = std::vector<std::uint32_t>;
using Points = std::vector<Eigen::Vector3f>;
using Rigid = Eigen::Isometry3f;

template <class S, class Cloud>
inline constexpr bool is_crop = apply_returns<StageResult, S, const Cloud&, Indices&>;
template <class S>
inline constexpr bool is_sampler = apply_returns<StageResult, S, const Indices&, Indices&>;
template <class S, class Cloud1, class Cloud2>
inline constexpr bool is_fusion =
    apply_returns<StageResult, S, const Cloud1&, const Indices&, const Cloud2&, const Indices&, const Rigid&,
                  FusedCloud&>;
template <class S>
inline constexpr bool is_exclusion = apply_returns<StageResult, S, FusedCloud&, const Rigid&>;
/// The exclusion also keeps only a prism of half extents keep_half_xy_probe [m] (ROI pre-crop).
template <class S>
inline constexpr bool takes_precrop = apply_returns<StageResult, S, FusedCloud&, const Rigid&, const Eigen::Vector2f&>;
template <class S>
inline constexpr bool is_voxel_grid = apply_returns<StageResult, S, const FusedCloud&, Points&>;
template <class S>
inline constexpr bool is_outlier = apply_returns<StageResult, S, const Points&, Indices&>;
template <class S>
inline constexpr bool is_estimator = apply_returns<NormalEstimate, S, const Points&, const Rigid&>;

namespace detail {
template <class Void, class S>
struct has_cameras : std::false_type {};
template <class S>
struct has_cameras<std::void_t<decltype(std::declval<const S&>().cameras())>, S>
    : std::is_same<std::decay_t<decltype(std::declval<const S&>().cameras())>, std::vector<VoxelCameras>> {};
}  // namespace detail

/// The voxel grid reports each output voxel's cameras, and the estimator takes them.
template <class Voxel, class Estimator>
inline constexpr bool passes_cameras =
    detail::has_cameras<void, Voxel>::value &&
    apply_returns<NormalEstimate, Estimator, const Points&, const Rigid&, const std::vector<VoxelCameras>*>;

/// A visitor that takes every setting: what visit_settings is detected with.
struct AnySetting {
  template <class T>
  void operator()(const SettingInfo&, T&&) const {}
};

namespace detail {
template <class Void, class S, class Stage>
struct visits : std::false_type {};  // S::visit_settings(Stage&, f) exists
template <class S, class Stage>
struct visits<std::void_t<decltype(S::visit_settings(std::declval<Stage&>(), std::declval<AnySetting&>()))>, S, Stage>
    : std::true_type {};
template <class Void, class S>
struct has_member_visit_settings : std::false_type {};
template <class S>
struct has_member_visit_settings<std::void_t<decltype(std::declval<S&>().visit_settings(std::declval<AnySetting&>()))>,
                                 S> : std::true_type {};
template <class Void, class S>
struct has_check : std::false_type {};
template <class S>
struct has_check<std::void_t<decltype(std::declval<const S&>().check_settings())>, S>
    : std::is_convertible<decltype(std::declval<const S&>().check_settings()), std::string> {};
template <class Void, class S>
struct names_check : std::false_type {};
template <class S>
struct names_check<std::void_t<decltype(&S::check_settings)>, S> : std::true_type {};
template <class Void, class S>
struct has_precrop : std::false_type {};
template <class S>
struct has_precrop<std::void_t<decltype(std::declval<const S&>().precrop_half_extent(1.0f))>, S>
    : std::is_same<std::decay_t<decltype(std::declval<const S&>().precrop_half_extent(1.0f))>, Eigen::Vector2f> {};
template <class Void, class S>
struct names_precrop : std::false_type {};
template <class S>
struct names_precrop<std::void_t<decltype(&S::precrop_half_extent)>, S> : std::true_type {};
}  // namespace detail

/// The stage describes its settings: static visit_settings(stage, f), for a const stage too.
template <class S>
inline constexpr bool has_settings =
    detail::visits<void, S, S>::value && detail::visits<void, S, const S>::value;
/// The stage has std::string check_settings() const (the rules between its settings).
template <class S>
inline constexpr bool has_check = detail::has_check<void, S>::value;
/// The estimator has Eigen::Vector2f precrop_half_extent(float margin) const.
template <class S>
inline constexpr bool has_precrop = detail::has_precrop<void, S>::value;
/// S has a member named precrop_half_extent, of another shape than has_precrop's.
template <class S>
inline constexpr bool misshapen_precrop = detail::names_precrop<void, S>::value && !has_precrop<S>;

/// The optional members any slot's stage may have are in the shape the pipeline uses, or absent:
/// true, or a static_assert that names the member (the compiler's note names the stage).
template <class S>
constexpr bool optional_members_fit() {
  static_assert(has_settings<S> ||
                    !(detail::visits<void, S, S>::value || detail::has_member_visit_settings<void, S>::value),
                "PerceptionPipeline stage: visit_settings must be static and take a const stage too: "
                "template <class Self, class F> static void visit_settings(Self& stage, F&& f)");
  static_assert(has_check<S> || !detail::names_check<void, S>::value,
                "PerceptionPipeline stage: check_settings must be std::string check_settings() const");
  return true;
}

/// Calls S::visit_settings(stage, f) when the stage describes settings; nothing otherwise.
template <class S, class F>
void visit_stage_settings(S& stage, F&& f) {
  if constexpr (has_settings<std::remove_const_t<S>>) std::remove_const_t<S>::visit_settings(stage, f);
}

/// The stage's check_settings(), or "" when it has none.
template <class S>
std::string check_stage_settings(const S& stage) {
  if constexpr (has_check<S>) {
    return stage.check_settings();
  } else {
    return {};
  }
}

}  // namespace asee::contract
