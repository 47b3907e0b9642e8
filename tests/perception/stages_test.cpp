// SPDX-License-Identifier: MIT
// Stages a-e (and the opt-in ROI pre-crop) against analytic ground truth and hand-checked cases.
#include <asee/core/constants.hpp>
#include <asee/perception/depth_to_cloud.hpp>
#include <asee/perception/downsample.hpp>
#include <asee/perception/fusion.hpp>
#include <asee/perception/probe_exclusion.hpp>
#include <asee/perception/z_crop.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

using namespace asee;

TEST(DepthToCloud, BackProjectsAndMarksZeroDepthInvalid) {
  DepthToCloud<std::uint16_t> d2c;
  d2c.settings.intrinsics = {4, 3, 100.0f, 200.0f, 1.5f, 1.0f, 0.001f};
  std::vector<std::uint16_t> depth(12, 0);
  depth[1 * 4 + 3] = 250;  // u = 3, v = 1, z = 0.25 m
  OrganizedCloud c;
  const StageResult r = d2c.apply(depth.data(), depth.size(), c);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.points_out, 1u);
  ASSERT_EQ(c.width, 4u);
  ASSERT_EQ(c.height, 3u);
  const Eigen::Vector3f p = c.at(3, 1);
  EXPECT_FLOAT_EQ(p.z(), 0.25f);
  EXPECT_FLOAT_EQ(p.x(), (3 - 1.5f) / 100.0f * 0.25f);
  EXPECT_FLOAT_EQ(p.y(), 0.0f);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (i != 7) {
      EXPECT_FALSE(c.points[i].allFinite()) << i;  // never a point at the origin
    }
  }
}

TEST(DepthToCloud, RejectsBadIntrinsicsAndSizes) {
  DepthToCloud<float> d2c;
  d2c.settings.intrinsics = {2, 2, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f};
  std::vector<float> depth(4, 0.2f);
  OrganizedCloud c;
  EXPECT_EQ(d2c.apply(depth.data(), 4, c).status, Status::kInvalidArgument);
  d2c.settings.intrinsics.fx = 1.0f;
  EXPECT_EQ(d2c.apply(depth.data(), 3, c).status, Status::kInvalidArgument);
  depth = {0.0f, -1.0f, std::nanf(""), std::numeric_limits<float>::infinity()};
  EXPECT_EQ(d2c.apply(depth.data(), 4, c).status, Status::kEmptyInput);
  for (const auto& p : c.points) EXPECT_FALSE(p.allFinite());
}

TEST(ZCrop, KeepsFiniteInclusiveRange) {
  std::vector<Eigen::Vector3f> pts{{0, 0, 0.01f}, {0, 0, 0.02f}, {0, 0, 0.1f}, {0, 0, 0.25f},
                                   {0, 0, 0.2501f}, {NAN, 0, 0.1f}, {0, 0, NAN}};
  ZCrop crop;
  std::vector<std::uint32_t> kept;
  const StageResult r = crop.apply(pts, kept);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(kept, (std::vector<std::uint32_t>{1, 2, 3}));
  crop.settings.z_min = 0.3f;
  EXPECT_EQ(crop.apply(pts, kept).status, Status::kInvalidArgument);
  crop.settings = {0.5f, 0.6f};
  EXPECT_EQ(crop.apply(pts, kept).status, Status::kEmptyInput);
}

TEST(Downsample, ExactCountDistinctOrderedDeterministic) {
  std::vector<std::uint32_t> in(100003);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint32_t>(3 * i);
  Downsample ds;
  ds.settings.max_points = 35000;
  std::vector<std::uint32_t> a, b;
  EXPECT_EQ(ds.apply(in, a).points_out, 35000u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());
  for (auto v : a) EXPECT_EQ(v % 3, 0u);
  ds.apply(in, b);
  EXPECT_EQ(a, b);
  ds.settings.seed = 7;
  ds.apply(in, b);
  EXPECT_NE(a, b);
  // Fewer points than N: all kept.
  in.resize(100);
  EXPECT_EQ(ds.apply(in, a).points_out, 100u);
  EXPECT_EQ(a, in);
}

TEST(Downsample, PicksTheDocumentedIndexOfEveryStratum) {
  // The definition stepped stratum by stratum with one generator: stratum i is
  // [floor(i n / N), floor((i + 1) n / N)), pick lo + floor(u w) with u the low then the high
  // 32 bits of each SplitMix64 draw. The stage steps four strata blocks at once; the picks must
  // be these, for sizes that split into blocks unevenly and odd N (a last pair of one stratum).
  for (std::size_t n : {2u, 9u, 1000u, 130508u})
    for (std::size_t N : {1u, 3u, 8u, 9u, 35000u, 35001u})
      for (std::uint64_t seed : {0ull, 0x5eedull, ~0ull}) {
        if (N >= n) continue;
        std::vector<std::uint32_t> in(n), got;
        for (std::size_t i = 0; i < n; ++i) in[i] = static_cast<std::uint32_t>(7 * i + 1);
        Downsample ds;
        ds.settings.max_points = N;
        ds.settings.seed = seed;
        ds.apply(in, got);
        ASSERT_EQ(got.size(), N);
        SplitMix64 rng(seed);
        std::uint64_t bits = 0;
        for (std::size_t i = 0; i < N; ++i) {
          const std::uint64_t lo = i * n / N, w = (i + 1) * n / N - lo;
          if (i % 2 == 0) bits = rng.next();
          const std::uint64_t u = i % 2 == 0 ? (bits & 0xffffffffull) : (bits >> 32);
          ASSERT_EQ(got[i], in[lo + ((u * w) >> 32)]) << "n " << n << " N " << N << " stratum " << i;
        }
      }
}

TEST(Downsample, EveryPointEquallyLikely) {
  // Over many seeds each of n points is kept with probability N/n; check each quarter of the
  // input receives N/4 picks per call exactly (strata are equal) and single points ~ N/n.
  const std::size_t n = 1000, N = 250, calls = 4000;
  std::vector<std::uint32_t> in(n), out;
  for (std::size_t i = 0; i < n; ++i) in[i] = static_cast<std::uint32_t>(i);
  std::vector<int> hits(n, 0);
  Downsample ds;
  ds.settings.max_points = N;
  for (std::size_t s = 0; s < calls; ++s) {
    ds.settings.seed = s;
    ds.apply(in, out);
    for (auto v : out) ++hits[v];
  }
  // Binomial(calls, 1/4): sigma = sqrt(4000 * 0.25 * 0.75) = 27.4; 5 sigma bound.
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(hits[i], 1000.0, 5 * 27.4) << "point " << i;
}

TEST(Fusion, MapsCam2IntoCam1AndTags) {
  std::vector<Eigen::Vector3f> c1{{0, 0, 0.1f}}, c2{{0, 0, 0.2f}, {0.01f, 0, 0.2f}};
  Fusion f;
  const Eigen::Isometry3f cam1_T_cam2(Eigen::Translation3f(0, 0.12544f, 0) * Eigen::AngleAxisf(0.1f, Eigen::Vector3f::UnitZ()));
  FusedCloud out;
  const StageResult r = f.apply(c1, {0}, c2, {0, 1}, cam1_T_cam2, out);
  EXPECT_EQ(r.points_out, 3u);
  EXPECT_EQ(out.count_from(1), 1u);
  EXPECT_EQ(out.count_from(2), 2u);
  EXPECT_TRUE(out.points[2].isApprox(cam1_T_cam2 * c2[1], 1e-6f));
  // A dropped camera still fuses.
  EXPECT_EQ(f.apply(c1, {}, c2, {0}, cam1_T_cam2, out).status, Status::kOk);
  EXPECT_EQ(f.apply(c1, {}, c2, {}, cam1_T_cam2, out).status, Status::kEmptyInput);
}

TEST(ProbeExclusion, RemovesExactlyTheBoxInTheProbeFrame) {
  ProbeExclusion ex;
  const Eigen::Isometry3f cam1_T_probe(Eigen::Translation3f(0.01f, 0.05f, 0.18f) *
                                       Eigen::AngleAxisf(0.3f, Eigen::Vector3f(1, 1, 0).normalized()));
  ex.settings.box_min_probe = {-0.02f, -0.01f, -0.1f};
  ex.settings.box_max_probe = {0.02f, 0.01f, 0.0f};
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  FusedCloud c;
  std::vector<bool> inside;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3f q(u(rng), u(rng) * 0.5f, u(rng) * 2.0f - 0.02f);  // probe frame
    c.points.push_back(cam1_T_probe * q);
    c.camera.push_back(static_cast<std::uint8_t>(1 + i % 2));
    inside.push_back((q.array() >= ex.settings.box_min_probe.array()).all() &&
                     (q.array() <= ex.settings.box_max_probe.array()).all());
  }
  const auto expected = static_cast<std::size_t>(std::count(inside.begin(), inside.end(), false));
  ASSERT_GT(expected, 100u);
  ASSERT_LT(expected, 4900u);
  FusedCloud before = c;
  EXPECT_EQ(ex.apply(c, cam1_T_probe).points_out, expected);
  std::size_t j = 0;
  for (std::size_t i = 0; i < inside.size(); ++i) {
    if (inside[i]) continue;
    EXPECT_EQ(c.points[j], before.points[i]);
    EXPECT_EQ(c.camera[j], before.camera[i]);
    ++j;
  }
}

TEST(ProbeExclusion, RoiPrecropKeepsOnlyTheDilatedRoiPrismInTheProbeFrame) {
  // The probe 0.18 m in front of the camera, turned 90 deg about its axis (x_probe = y_cam).
  ProbeExclusion ex;
  Eigen::Isometry3f cam1_T_probe = Eigen::Isometry3f::Identity();
  cam1_T_probe.linear() = Eigen::AngleAxisf(kPi<float> / 2, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  cam1_T_probe.translation() = Eigen::Vector3f(0.01f, 0.02f, 0.18f);
  const Eigen::Vector2f keep(0.05f + 0.05f, 0.05f + 0.05f);  // the 10 x 10 cm ROI + a 5 cm margin [m]
  const std::vector<Eigen::Vector3f> probe_pts = {
      {0.04f, 0.0f, 0.0f},       // in the ROI, beside the probe box: kept
      {0.099f, -0.099f, 0.03f},  // inside the margin, deeper: kept (a prism: any depth)
      {0.101f, 0.0f, 0.0f},      // 1 mm beyond the margin along x: removed
      {0.0f, -0.101f, -0.02f},   // ... along y: removed
      {0.0f, 0.0f, -0.1f},       // inside the probe box: removed as without the pre-crop
      {0.02f, 0.03f, -0.1f},     // in the ROI, 10 cm towards the camera: kept
  };
  // 22 points: three times the six, then the first four again, so that the last two (both beyond
  // the margin) take the scalar tail after the four-point vector steps.
  FusedCloud c;
  for (std::size_t k = 0; k < 22; ++k) {
    c.points.push_back(cam1_T_probe * probe_pts[k % 6]);
    c.camera.push_back(static_cast<std::uint8_t>(1 + k / 6 % 2));
  }
  FusedCloud all = c;
  const StageResult r = ex.apply(c, cam1_T_probe, keep);
  EXPECT_EQ(r.status, Status::kOk);
  const std::vector<std::size_t> kept = {0, 1, 5, 6, 7, 11, 12, 13, 17, 18, 19};  // in order
  ASSERT_EQ(c.size(), kept.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c.points[i], all.points[kept[i]]) << i;
    EXPECT_EQ(c.camera[i], all.camera[kept[i]]) << i;
  }
  EXPECT_EQ(ex.apply(all, cam1_T_probe).points_out, 19u);  // without it only the box goes
  FusedCloud one;
  one.points = {Eigen::Vector3f(0.0f, 0.0f, 0.2f)};
  one.camera = {1};
  EXPECT_EQ(ex.apply(one, cam1_T_probe, Eigen::Vector2f(-1.0f, 0.1f)).status, Status::kInvalidArgument);
}

TEST(RoiPrecrop, PipelineExtentIsTheEstimatorsRoiPlusMarginPlusItsReach) {
  PerceptionPipeline<> p;
  p.roi_precrop.margin = 0.03f;
  p.estimator.settings.roi.half_x = 0.04f;
  // The tip fit reads the ROI widened to its fit radius: max(0.04, 0.065) + 0.03 along x,
  // max(0.05, 0.065) + 0.03 along y; with a wider ROI, the ROI + 0.03.
  EXPECT_FLOAT_EQ(p.roi_precrop_half_extent().x(), 0.095f);
  EXPECT_FLOAT_EQ(p.roi_precrop_half_extent().y(), 0.095f);
  p.estimator.settings.roi.half_y = 0.08f;
  EXPECT_FLOAT_EQ(p.roi_precrop_half_extent().y(), 0.11f);
  p.estimator.settings.roi.half_y = 0.05f;
  p.estimator.settings.method = NormalMethod::kPaper;  // + its local-normal radius
  EXPECT_FLOAT_EQ(p.roi_precrop_half_extent().x(), 0.04f + 0.03f + p.estimator.paper.settings.local.radius);
  // A bad margin fails the frame rather than silently running the full chain.
  p.roi_precrop.enabled = true;
  p.roi_precrop.margin = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> c1 = {{0.0f, 0.05f, 0.18f}, {0.01f, 0.05f, 0.18f}}, c2 = c1;
  EXPECT_EQ(p.process(c1, c2).estimate.status, Status::kInvalidArgument);
}

// The stage contract (asee/pipeline/stage_contract.hpp) accepts the library's stages in their
// slots and refuses a stage of the wrong shape, so a slot filled wrongly fails to compile with
// the slot's message.
TEST(StageContract, AcceptsEachStageInItsSlotAndRefusesOthers) {
  namespace c = asee::contract;
  static_assert(c::is_crop<asee::ZCrop, asee::OrganizedCloud> && c::is_crop<asee::ZCrop, std::vector<Eigen::Vector3f>>);
  static_assert(c::is_sampler<asee::Downsample> && c::is_exclusion<asee::ProbeExclusion>);
  static_assert(c::is_fusion<asee::Fusion, asee::OrganizedCloud, asee::OrganizedCloud>);
  static_assert(c::is_voxel_grid<asee::VoxelGrid> && c::is_estimator<asee::NormalEstimator>);
  static_assert(!c::is_outlier<asee::Downsample> && !c::is_sampler<asee::StatisticalOutlierRemoval>);
  static_assert(!c::is_exclusion<asee::Downsample> && !c::is_estimator<asee::Downsample>);
  // The optional members: the library's stages describe their settings (fusion has none), the
  // probe exclusion takes the pre-crop's prism and the estimator names its region.
  static_assert(c::has_settings<asee::ZCrop> && c::has_settings<asee::VoxelGrid> && !c::has_settings<asee::Fusion>);
  static_assert(c::has_check<asee::ProbeExclusion> && !c::has_check<asee::Downsample>);
  static_assert(c::takes_precrop<asee::ProbeExclusion> && c::has_precrop<asee::NormalEstimator>);
  static_assert(!c::has_precrop<asee::TipSurfaceNormal>);
  EXPECT_TRUE(c::is_outlier<asee::StatisticalOutlierRemoval>);
  EXPECT_FALSE(c::is_outlier<asee::ProbeExclusion>);
}
