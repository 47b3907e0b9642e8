// SPDX-License-Identifier: MIT
// The readers on the real files in ASEE_DATA_DIR (see /work/shared/data/README.md): point counts and
// organized sizes as the headers declare, and finite points inside plausible boxes [m].
// Skips with a message when ASEE_DATA_DIR is unset or a file is missing.
#include <asee/core/asee2_rig.hpp>
#include <asee/io/cloud_file.hpp>
#include <asee/io/rig_json.hpp>

#include "io/io_test_util.hpp"
#include "support/data_dir.hpp"

#include <iostream>

namespace asee::io::test::real_data {  // one namespace a file: the test binary is one unity TU
namespace {

struct RealCloud {
  const char* file;
  std::size_t width, height;
  std::size_t min_finite;       ///< at least this many finite points
  Eigen::Vector3f lo, hi;       ///< every finite point lies in [lo, hi] [m]
  float z_min_lo, z_max_hi;     ///< finite z range lies in [z_min_lo, z_max_hi] [m]
};

void PrintTo(const RealCloud& c, std::ostream* os) { *os << c.file; }

class RealClouds : public ::testing::TestWithParam<RealCloud> {};

TEST_P(RealClouds, ReadsWithHeaderSizesAndPlausibleBounds) {
  const RealCloud& e = GetParam();
  const auto path = asee_data_path(e.file);
  if (!path) GTEST_SKIP() << asee_data_skip_reason(e.file);
  CloudData c;
  const ReadResult r = read_cloud_file(*path, c);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(c.width, e.width);
  EXPECT_EQ(c.height, e.height);
  EXPECT_EQ(c.organized(), e.height > 1);
  ASSERT_EQ(c.points.size(), e.width * e.height);
  std::size_t finite = 0, partial = 0;
  Eigen::Vector3f mn = Eigen::Vector3f::Constant(1e30f), mx = Eigen::Vector3f::Constant(-1e30f);
  for (const auto& p : c.points) {
    const int k = static_cast<int>(p.array().isFinite().count());
    if (k == 3) {
      ++finite;
      mn = mn.cwiseMin(p);
      mx = mx.cwiseMax(p);
    } else if (k != 0) {
      ++partial;
    }
  }
  std::cout << "  " << e.file << ": " << c.width << " x " << c.height << ", " << finite << " finite, bbox ["
            << mn.transpose() << "] .. [" << mx.transpose() << "] m\n";
  EXPECT_GE(finite, e.min_finite);
  EXPECT_EQ(partial, 0u) << "points with some but not all coordinates finite";
  EXPECT_TRUE((mn.array() >= e.lo.array()).all()) << mn.transpose();
  EXPECT_TRUE((mx.array() <= e.hi.array()).all()) << mx.transpose();
  EXPECT_GE(mn.z(), e.z_min_lo);
  EXPECT_LE(mx.z(), e.z_max_hi);
}

const Eigen::Vector3f kLo(-5, -5, -5), kHi(5, 5, 5);

INSTANTIATE_TEST_SUITE_P(
    Data, RealClouds,
    ::testing::Values(
        RealCloud{"asee2/example_cam1_pcd.npy", 58475, 1, 58475, kLo, kHi, 0.07f, 0.38f},
        RealCloud{"asee2/example_cam2_pcd.npy", 52624, 1, 52624, kLo, kHi, 0.07f, 0.38f},
        RealCloud{"asee2/cam1_pcd.npy", 3061, 1, 3061, kLo, kHi, 0.17f, 0.18f},
        RealCloud{"asee2/cam2_pcd.npy", 2750, 1, 2750, kLo, kHi, 0.17f, 0.18f},
        RealCloud{"asee2/merged_pcd.npy", 5602, 1, 5602, kLo, kHi, 0.14f, 0.24f},
        RealCloud{"open3d/vertex_map.npy", 640, 480, 250000, kLo, kHi, 0.6f, 2.6f},
        RealCloud{"pcl/bun0.pcd", 397, 1, 397, Eigen::Vector3f::Constant(-0.3f), Eigen::Vector3f::Constant(0.3f), -0.3f, 0.3f},
        RealCloud{"pcl/sac_plane_test.pcd", 3283, 1, 3283, kLo, kHi, -5.0f, 5.0f},
        RealCloud{"pcl/table_scene_mug_stereo_textured.pcd", 640, 480, 200000, kLo, kHi, 0.6f, 2.6f},
        RealCloud{"pcl/milk_cartoon_all_small_clorox.pcd", 640, 480, 200000, kLo, kHi, 0.5f, 2.1f},
        RealCloud{"pcl/person.pcd", 640, 480, 200000, kLo, kHi, 0.6f, 3.8f},
        RealCloud{"pcl/grabber_sequences/pcd/frame_20121214T142255.814212.pcd", 640, 480, 250000, kLo, kHi, 0.6f, 1.8f},
        RealCloud{"pcl/grabber_sequences/pcd/frame_20121214T142256.068683.pcd", 640, 480, 250000, kLo, kHi, 0.6f, 1.8f},
        RealCloud{"pcl/grabber_sequences/pcd/frame_20121214T142256.332395.pcd", 640, 480, 250000, kLo, kHi, 0.6f, 1.8f}));

TEST(RealData, RigJsonMatchesThePublishedTransforms) {
  const auto path = asee_data_path("asee2/rig.json");
  if (!path) GTEST_SKIP() << asee_data_skip_reason("asee2/rig.json");
  RigConfig cfg;
  const ReadResult r = read_rig_json_file(*path, cfg);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(cfg.cam1_T_cam2.linear().isIdentity(0.0f));
  EXPECT_EQ(cfg.cam1_T_cam2.translation(), Eigen::Vector3f(0, 0.12544f, 0));
  EXPECT_FLOAT_EQ(cfg.cam1_T_probe.translation().z(), 0.17898964f);
  EXPECT_TRUE(cfg.cam1_T_probe.isApprox(asee2::cam1_T_probe<float>(), 1e-6f));
  ASSERT_TRUE(cfg.flange_T_probe.has_value());
  EXPECT_TRUE(cfg.flange_T_probe->isApprox(asee2::flange_T_probe<float>(), 1e-6f));
  EXPECT_FALSE(cfg.probe_box_min.has_value());
}

// The file stores no-depth pixels as (inf, 0, 0); the reader marks them all-NaN (organized cloud).
TEST(RealData, VertexMapIsTheBackProjectedDepth) {
  const auto path = asee_data_path("open3d/vertex_map.npy");
  if (!path) GTEST_SKIP() << asee_data_skip_reason("open3d/vertex_map.npy");
  CloudData c;
  ASSERT_TRUE(read_cloud_file(*path, c).ok);
  // Back-projection with fx = fy = 525, cx = 319.5, cy = 239.5: x = (u - cx) z / fx at every finite pixel.
  std::size_t checked = 0;
  for (std::size_t v = 0; v < c.height; v += 7)
    for (std::size_t u = 0; u < c.width; u += 5) {
      const Eigen::Vector3f& p = c.points[v * c.width + u];
      if (!std::isfinite(p.z())) continue;
      EXPECT_NEAR(p.x(), (static_cast<float>(u) - 319.5f) * p.z() / 525.0f, 1e-4f) << u << "," << v;
      EXPECT_NEAR(p.y(), (static_cast<float>(v) - 239.5f) * p.z() / 525.0f, 1e-4f) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(checked, 1000u);
}

}  // namespace
}  // namespace asee::io::test::real_data
