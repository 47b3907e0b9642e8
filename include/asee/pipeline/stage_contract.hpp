// SPDX-License-Identifier: MIT
// The contract of PerceptionPipeline's stage slots, checked at compile time (C++17: a detection
// idiom in place of a concept). A slot takes any type whose apply() has the slot's shape; each
// filter returns a StageResult (status, points in and out) and writes into a buffer the pipeline
// owns and the next stage reads, so no stage copies another's output. The estimator returns the
// NormalEstimate, which holds its status.
//   crop       apply(const Cloud&, std::vector<std::uint32_t>& kept)        indices into the cloud
//   downsample apply(const std::vector<std::uint32_t>& in, std::vector<std::uint32_t>& out)
//   fusion     apply(cloud1, sel1, cloud2, sel2, cam1_T_cam2, FusedCloud& out)  points in cam1 [m]
//   exclusion  apply(FusedCloud&, cam1_T_probe[, Eigen::Vector2f keep])      in place
//   voxel grid apply(const FusedCloud&, std::vector<Eigen::Vector3f>& out)   centroids [m]
//   outlier    apply(const std::vector<Eigen::Vector3f>&, std::vector<std::uint32_t>& kept)
//   estimator  apply(const std::vector<Eigen::Vector3f>&, cam1_T_probe) -> NormalEstimate
// Optional, used when both slots have them: the voxel grid's cameras() (per voxel, each camera's
// points and the gap between them) and the estimator's apply(points, cam1_T_probe,
// const std::vector<VoxelCameras>*), so the estimator can take out an offset between the cameras.
// The rig's transforms (Eigen::Isometry3f, [m]) are arguments, not stage settings: the pipeline
// holds the one copy (PerceptionPipeline::set_rig) and hands it to the stages that need it.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/perception/normal_estimate.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

#include <cstdint>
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
inline constexpr bool is_exclusion = apply_returns<StageResult, S, FusedCloud&, const Rigid&> &&
                                     apply_returns<StageResult, S, FusedCloud&, const Rigid&, const Eigen::Vector2f&>;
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

}  // namespace asee::contract
