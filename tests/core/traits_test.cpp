// SPDX-License-Identifier: MIT
// The traits contract, shown on a minimal user type and on every built-in cloud type.
#include <asee/asee.hpp>
#include <gtest/gtest.h>

#include <set>
#include <string>

#include <cmath>

namespace {
struct MinimalCloud {  // what an integrator's own buffer might look like
  std::vector<float> xyz;
};
}  // namespace

namespace asee::traits {
template <>
struct Traits<MinimalCloud> {
  static std::size_t size(const MinimalCloud& c) { return c.xyz.size() / 3; }
  static Eigen::Vector3f point(const MinimalCloud& c, std::size_t i) {
    return Eigen::Vector3f(c.xyz[3 * i], c.xyz[3 * i + 1], c.xyz[3 * i + 2]);
  }
};
}  // namespace asee::traits

TEST(Traits, MinimalCloudIsUnorganized) {
  MinimalCloud c{{1, 2, 3, 4, 5, 6}};
  EXPECT_EQ(asee::cloud_size(c), 2u);
  EXPECT_EQ(asee::cloud_width(c), 2u);
  EXPECT_EQ(asee::cloud_height(c), 1u);
  EXPECT_FALSE(asee::is_organized(c));
  EXPECT_EQ(asee::cloud_point(c, 1), Eigen::Vector3f(4, 5, 6));
}

TEST(Traits, VectorOfVector4dDropsFourthComponent) {
  std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> c{{1, 2, 3, 9}};
  EXPECT_EQ(asee::cloud_point(c, 0), Eigen::Vector3f(1, 2, 3));
  std::vector<Eigen::Vector3d> d{{0.5, 0.25, 0.125}};
  EXPECT_EQ(asee::cloud_point(d, 0), Eigen::Vector3f(0.5f, 0.25f, 0.125f));
}

TEST(Traits, PointViewHonoursStrideAndGrid) {
  const double raw[] = {1, 2, 3, -1, 4, 5, 6, -1, 7, 8, 9, -1, 10, 11, 12, -1};
  asee::PointView<double> v{raw, 4, 4, 2, 2};
  EXPECT_EQ(asee::cloud_size(v), 4u);
  EXPECT_TRUE(asee::is_organized(v));
  EXPECT_EQ(asee::cloud_point(v, 3), Eigen::Vector3f(10, 11, 12));
  asee::PointView<double> flat{raw, 4, 4};
  EXPECT_FALSE(asee::is_organized(flat));
}

// Found by tests/fuzz/fuzz_perception: width * height = 2^64 + 1024 wrapped to the point count,
// so the grid was taken as organized and OrganizedRoiNormal read far past the 1024 points.
TEST(Traits, GridWhoseSizeWrapsIsNotOrganized) {
  std::vector<float> xyz(1024 * 3, 0.1f);
  const asee::PointView<float> v{xyz.data(), 1024, 3, 18014394214515712u, 4194305u};
  EXPECT_FALSE(asee::is_organized(v));
  asee::OrganizedRoiNormal org;
  const Eigen::Isometry3f I = Eigen::Isometry3f::Identity();
  EXPECT_EQ(org.apply(v, asee::PointView<float>{}, I, I).status, asee::Status::kInvalidArgument);
}

TEST(Traits, OrganizedCloudKeepsNaNHoles) {
  asee::OrganizedCloud c;
  c.resize(3, 2);
  for (auto& p : c.points) p = asee::invalid_point();
  c.points[4] = Eigen::Vector3f(0, 0, 0.1f);
  EXPECT_TRUE(asee::is_organized(c));
  EXPECT_FALSE(asee::is_finite_point(asee::cloud_point(c, 0)));
  EXPECT_TRUE(asee::is_finite_point(c.at(1, 1)));
}

TEST(Status, EveryCodeHasAName) {
  std::set<std::string> names;
  for (int s = 0; s <= static_cast<int>(asee::kLastStatus); ++s) {
    const std::string name = asee::to_string(static_cast<asee::Status>(s));
    EXPECT_NE(name, "unknown") << s;
    EXPECT_TRUE(names.insert(name).second) << "duplicate name " << name;
  }
  EXPECT_STREQ(asee::to_string(static_cast<asee::Status>(static_cast<int>(asee::kLastStatus) + 1)), "unknown");
}
