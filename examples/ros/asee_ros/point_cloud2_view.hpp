// SPDX-License-Identifier: MIT
// PointCloud2View: asee's point traits over a sensor_msgs/PointCloud2 buffer, read in place (no
// conversion, no copy): x, y, z are FLOAT32 fields at any byte offsets, any point_step and
// row_step (padding allowed), organized (height > 1) or not. The view borrows the message's
// buffer and must not outlive it.
#pragma once

#include <asee/points/traits.hpp>

#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace asee_ros {

struct PointCloud2View {
  const std::uint8_t* data = nullptr;  ///< the message's data buffer
  std::size_t width = 0, height = 0;   ///< [points]
  std::size_t point_step = 0;          ///< bytes between points of a row [bytes]
  std::size_t row_step = 0;            ///< bytes between rows [bytes]
  std::uint32_t off_x = 0, off_y = 0, off_z = 0;  ///< byte offsets of x, y, z in a point [bytes]
};

/// Fills `view` from `msg`. False (and an empty view, a reason in `why`) when x, y or z is not a
/// single FLOAT32 field, the cloud is big-endian, or the buffer is shorter than its header says.
inline bool make_view(const sensor_msgs::PointCloud2& msg, PointCloud2View& view, std::string* why = nullptr) {
  view = PointCloud2View{};
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  std::int64_t off[3] = {-1, -1, -1};
  const char* names[3] = {"x", "y", "z"};
  for (const auto& f : msg.fields) {
    for (int a = 0; a < 3; ++a) {
      if (f.name != names[a]) continue;
      if (f.datatype != sensor_msgs::PointField::FLOAT32 || f.count != 1)
        return fail(std::string("field '") + names[a] + "' is not one FLOAT32");
      off[a] = f.offset;
    }
  }
  for (int a = 0; a < 3; ++a)
    if (off[a] < 0) return fail(std::string("no field '") + names[a] + "'");
  if (msg.is_bigendian) return fail("big-endian clouds are not supported");
  const std::size_t w = msg.width, h = msg.height;
  if (w * h == 0) return true;  // an empty cloud is a valid (dropped) frame
  for (int a = 0; a < 3; ++a)
    if (static_cast<std::size_t>(off[a]) + 4 > msg.point_step) return fail("point_step shorter than the x/y/z fields");
  if (static_cast<std::size_t>(msg.point_step) * w > msg.row_step) return fail("row_step < width * point_step");
  if (msg.data.size() < static_cast<std::size_t>(msg.row_step) * (h - 1) + static_cast<std::size_t>(msg.point_step) * w)
    return fail("data shorter than height * row_step");
  view.data = msg.data.data();
  view.width = w;
  view.height = h;
  view.point_step = msg.point_step;
  view.row_step = msg.row_step;
  view.off_x = static_cast<std::uint32_t>(off[0]);
  view.off_y = static_cast<std::uint32_t>(off[1]);
  view.off_z = static_cast<std::uint32_t>(off[2]);
  return true;
}

}  // namespace asee_ros

namespace asee::traits {
template <>
struct Traits<asee_ros::PointCloud2View> {
  using View = asee_ros::PointCloud2View;
  static std::size_t size(const View& c) { return c.width * c.height; }
  /// Point i = v * width + u [m]; memcpy keeps unaligned fields well defined.
  static Eigen::Vector3f point(const View& c, std::size_t i) {
    const std::size_t v = i / c.width, u = i - v * c.width;
    const std::uint8_t* p = c.data + v * c.row_step + u * c.point_step;
    float x, y, z;
    std::memcpy(&x, p + c.off_x, 4);
    std::memcpy(&y, p + c.off_y, 4);
    std::memcpy(&z, p + c.off_z, 4);
    return Eigen::Vector3f(x, y, z);
  }
  static std::size_t width(const View& c) { return c.width; }
  static std::size_t height(const View& c) { return c.height; }
};
}  // namespace asee::traits
