// SPDX-License-Identifier: MIT
// OrganizedCloud -> sensor_msgs/PointCloud2 (x, y, z FLOAT32 at offsets 0, 4, 8 and 4 bytes of
// padding: 16-byte points, as RealSense and PCL publish). Used by the simulated-rig test driver.
#pragma once

#include <asee/points/organized_cloud.hpp>

#include <sensor_msgs/PointCloud2.h>

#include <cstring>
#include <string>

namespace asee_ros {

inline sensor_msgs::PointCloud2 to_point_cloud2(const asee::OrganizedCloud& c, const std::string& frame_id) {
  sensor_msgs::PointCloud2 m;
  m.header.frame_id = frame_id;
  m.width = static_cast<std::uint32_t>(c.width);
  m.height = static_cast<std::uint32_t>(c.height);
  const char* names[3] = {"x", "y", "z"};
  for (std::uint32_t a = 0; a < 3; ++a) {
    sensor_msgs::PointField f;
    f.name = names[a];
    f.offset = 4 * a;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.is_bigendian = false;
  m.point_step = 16;
  m.row_step = m.point_step * m.width;
  m.is_dense = false;
  m.data.assign(static_cast<std::size_t>(m.row_step) * m.height, 0);
  for (std::size_t i = 0; i < c.points.size(); ++i) std::memcpy(&m.data[16 * i], c.points[i].data(), 12);
  return m;
}

}  // namespace asee_ros
