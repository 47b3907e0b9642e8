// SPDX-License-Identifier: MIT
// Reading asee settings from the ROS parameter server: each helper keeps the library default
// when the parameter is absent and returns false (with a ROS_ERROR naming the parameter) when it
// is present but of the wrong type, length or domain. Nodes exit on a false at start-up.
#pragma once

#include <asee/core/rigid_motion.hpp>
#include <asee/core/setting.hpp>

#include <ros/ros.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace asee_ros {

/// A double (ints accepted) into a float or double field.
template <class T>
bool read_real(const ros::NodeHandle& nh, const std::string& name, T& field) {
  if (!nh.hasParam(name)) return true;
  double v = 0.0;
  if (!nh.getParam(name, v)) {
    int i = 0;
    if (!nh.getParam(name, i)) {
      ROS_ERROR("param ~%s: not a number", name.c_str());
      return false;
    }
    v = i;
  }
  if (!std::isfinite(v)) {
    ROS_ERROR("param ~%s: not finite", name.c_str());
    return false;
  }
  field = static_cast<T>(v);
  return true;
}

/// A non-negative integer into an integer field; `min` is the smallest accepted value.
template <class T>
bool read_count(const ros::NodeHandle& nh, const std::string& name, T& field, long min = 0) {
  if (!nh.hasParam(name)) return true;
  int i = 0;
  if (!nh.getParam(name, i)) {
    ROS_ERROR("param ~%s: not an integer", name.c_str());
    return false;
  }
  if (i < min) {
    ROS_ERROR("param ~%s: %d is below %ld", name.c_str(), i, min);
    return false;
  }
  field = static_cast<T>(i);
  return true;
}

inline bool read_bool(const ros::NodeHandle& nh, const std::string& name, bool& field) {
  if (!nh.hasParam(name)) return true;
  if (!nh.getParam(name, field)) {
    ROS_ERROR("param ~%s: not a bool", name.c_str());
    return false;
  }
  return true;
}

/// A list of exactly n numbers.
inline bool read_list(const ros::NodeHandle& nh, const std::string& name, std::size_t n, std::vector<double>& out) {
  if (!nh.hasParam(name)) return true;
  XmlRpc::XmlRpcValue v;
  nh.getParam(name, v);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<std::size_t>(v.size()) != n) {
    ROS_ERROR("param ~%s: expected a list of %zu numbers", name.c_str(), n);
    return false;
  }
  std::vector<double> r(n);
  for (int i = 0; i < v.size(); ++i) {
    if (v[i].getType() == XmlRpc::XmlRpcValue::TypeDouble) {
      r[i] = static_cast<double>(v[i]);
    } else if (v[i].getType() == XmlRpc::XmlRpcValue::TypeInt) {
      r[i] = static_cast<int>(v[i]);
    } else {
      ROS_ERROR("param ~%s: element %d is not a number", name.c_str(), i);
      return false;
    }
    if (!std::isfinite(r[i])) {
      ROS_ERROR("param ~%s: element %d is not finite", name.c_str(), i);
      return false;
    }
  }
  out = r;
  return true;
}

/// A rigid transform a_T_b [m] from 16 numbers, row-major; the last row must be 0 0 0 1 and the
/// rotation orthonormal within 1e-4 (it is then re-orthonormalized).
template <class S>
bool read_transform(const ros::NodeHandle& nh, const std::string& name, Eigen::Transform<S, 3, Eigen::Isometry>& T) {
  std::vector<double> v;
  if (!read_list(nh, name, 16, v)) return false;
  if (v.empty()) return true;
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[4 * r + c];
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    ROS_ERROR("param ~%s: last row is not 0 0 0 1", name.c_str());
    return false;
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (!(asee::orthonormal_deviation(R) <= asee::kOrthonormalTolerance) || R.determinant() < 0) {
    ROS_ERROR("param ~%s: rotation is not orthonormal (within 1e-4)", name.c_str());
    return false;
  }
  Eigen::Transform<double, 3, Eigen::Isometry> Td = Eigen::Transform<double, 3, Eigen::Isometry>::Identity();
  Td.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  Td.translation() = M.topRightCorner<3, 1>();
  T = Td.cast<S>();
  return true;
}

inline bool read_string(const ros::NodeHandle& nh, const std::string& name, std::string& field) {
  if (!nh.hasParam(name)) return true;
  if (!nh.getParam(name, field)) {
    ROS_ERROR("param ~%s: not a string", name.c_str());
    return false;
  }
  return true;
}

/// One described library setting (asee::SettingInfo) from ~<info.key>, by the field's type:
/// numbers, switches, names (asee::Choice) and fixed-size vectors (a list of that many numbers).
/// Only the type is checked here; the caller's validate() checks ranges and rules afterwards.
template <class T>
bool read_setting(const ros::NodeHandle& nh, const asee::SettingInfo& info, T& field) {
  const std::string key = info.key;
  if constexpr (std::is_same_v<T, bool>) {
    return read_bool(nh, key, field);
  } else if constexpr (std::is_floating_point_v<T>) {
    return read_real(nh, key, field);
  } else if constexpr (std::is_integral_v<T>) {
    return read_count(nh, key, field, std::is_signed_v<T> ? std::numeric_limits<long>::min() : 0);
  } else {
    static_assert(T::SizeAtCompileTime > 0, "read_setting: a number, bool, Choice or fixed-size Eigen vector");
    std::vector<double> v;
    if (!read_list(nh, key, static_cast<std::size_t>(T::SizeAtCompileTime), v)) return false;
    for (std::size_t i = 0; i < v.size(); ++i) field(static_cast<Eigen::Index>(i)) = static_cast<typename T::Scalar>(v[i]);
    return true;
  }
}

template <class E>
bool read_setting(const ros::NodeHandle& nh, const asee::SettingInfo& info, asee::Choice<E> field) {
  std::string name = field.name(field.value);
  if (!read_string(nh, info.key, name)) return false;
  if (!field.parse(name.c_str(), field.value)) {
    ROS_ERROR("param ~%s: '%s' must be %s", info.key, name.c_str(), field.names);
    return false;
  }
  return true;
}

}  // namespace asee_ros
