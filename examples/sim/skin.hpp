// SPDX-License-Identifier: MIT
// Skin that gives: a probe pressing with force F indents the skin as a smooth dimple, F / k deep
// at the tip (k the skin stiffness of the force model). The force model and the ray caster read
// the same Indentation. The dimple's shape, the direction the skin moves and its drag are a
// family (sim/skin_family.hpp draws its members); the defaults are the rig's: (1 - s^2)^2 along
// the probe axis. Example-side code.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace asee::sim {

/// The dimple's shape: 1 on the axis, 0 from `radius` on, (1 - s^2)^2 with s = r / radius in
/// between: zero slope on the axis and at the rim (C1), so the skin has no crease [1].
inline double dimple_profile(double r, double radius) {
  if (!(radius > 0.0) || !(r < radius)) return 0.0;
  const double s2 = (r / radius) * (r / radius);
  return (1.0 - s2) * (1.0 - s2);
}

/// A raised cosine, (1 + cos(pi s)) / 2 with s = r / radius: C1, flatter on the axis and steeper
/// half-way than (1 - s^2)^2 [1].
inline double raised_cosine_profile(double r, double radius) {
  if (!(radius > 0.0) || !(r < radius)) return 0.0;
  return 0.5 * (1.0 + std::cos(3.141592653589793 * r / radius));
}

/// A rigid flat punch on an elastic half-space (Johnson, Contact Mechanics, eq. 3.35): the skin
/// under the face sinks by w0; outside a circular face of radius a it lies w0 (2 / pi) asin(a / r)
/// down, steep at the face's edge (infinite slope) with a 1 / r tail. For the probe's rectangular
/// face (half extents hx, hy) r is a + the distance from the rectangle, a the radius of the
/// circle of the same area, and the tail is faded to 0 over `extent` beyond the rim by a raised
/// cosine (the skin's finite thickness ends it). x, y in the face's plane [m] [1].
inline double flat_punch_profile(double x, double y, double hx, double hy, double extent) {
  const double dx = std::max(std::fabs(x) - hx, 0.0), dy = std::max(std::fabs(y) - hy, 0.0);
  const double d = std::sqrt(dx * dx + dy * dy);
  if (d == 0.0) return 1.0;
  if (!(extent > 0.0) || !(d < extent)) return 0.0;
  const double a = std::sqrt(4.0 * hx * hy / 3.141592653589793);
  return (2.0 / 3.141592653589793) * std::asin(a / (a + d)) * raised_cosine_profile(d, extent);
}

/// Contact of the tip with the skin: the force and the depth of the dimple it makes.
struct Indentation {
  double force = 0.0;  ///< normal force on the probe [N] (>= 0)
  double depth = 0.0;  ///< dimple depth at the tip, force / stiffness [m] (>= 0)
};

/// The one place the indentation is computed: F = max(0, k p + c dp/dt) for a penetration p [m]
/// of the tip into the undeformed skin (<= 0: no contact) changing at `rate` [m/s]; the dimple is
/// F / k deep (p itself in static contact: the skin follows the probe face).
inline Indentation indentation(double penetration, double rate, double stiffness, double damping) {
  Indentation c;
  if (!(penetration > 0.0) || !(stiffness > 0.0)) return c;
  c.force = std::max(0.0, stiffness * penetration + damping * rate);
  c.depth = c.force / stiffness;
  return c;
}

enum class DimpleProfile { kQuartic, kRaisedCosine, kFlatPunch };

inline const char* to_string(DimpleProfile p) {
  switch (p) {
    case DimpleProfile::kQuartic: return "(1-s^2)^2";
    case DimpleProfile::kRaisedCosine: return "raised cosine";
    case DimpleProfile::kFlatPunch: return "flat punch";
  }
  return "?";
}

/// Where the skin is indented: each point of the undeformed skin moves by at(x, y) along `axis`,
/// (x, y) its place across that axis, in the axis frame (world_T_axis(): origin at the tip, z
/// along the axis).
struct Dimple {
  Eigen::Isometry3d world_T_probe = Eigen::Isometry3d::Identity();
  double depth = 0.0;        ///< at the dimple's centre [m] (0: rigid skin)
  double radius = 0.015;     ///< extent: where it has faded to 0, from the axis (flat punch: beyond the face) [m]
  int probe_surface = -1;    ///< the probe body's index in the Scene (not skin; -1: none)
  DimpleProfile profile = DimpleProfile::kQuartic;
  Eigen::Vector3d axis_probe = Eigen::Vector3d::UnitZ();  ///< the direction the skin moves, probe frame (unit, z > 0)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< the dimple's centre off the axis (friction's drag), axis frame [m]
  Eigen::Vector2d face_half = Eigen::Vector2d(0.030, 0.010);  ///< the probe face's half extents, probe x, y [m]

  /// The axis frame's orientation in the probe frame: z onto axis_probe by the least rotation.
  Eigen::Matrix3d probe_R_axis() const {
    return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis_probe).toRotationMatrix();
  }
  /// Origin at the tip, z along axis_probe.
  Eigen::Isometry3d world_T_axis() const {
    Eigen::Isometry3d probe_T_axis = Eigen::Isometry3d::Identity();
    probe_T_axis.linear() = probe_R_axis();
    return world_T_probe * probe_T_axis;
  }
  /// Displacement along the axis at (x, y) across it, axis frame [m].
  double at(double x, double y) const { return at(x, y, probe_R_axis()); }
  /// The same with probe_R_axis() given (a ray caster computes it once per image).
  double at(double x, double y, const Eigen::Matrix3d& probe_R_axis) const {
    const double u = x - centre.x(), v = y - centre.y();
    switch (profile) {
      case DimpleProfile::kQuartic: return depth * dimple_profile(std::hypot(u, v), radius);
      case DimpleProfile::kRaisedCosine: return depth * raised_cosine_profile(std::hypot(u, v), radius);
      case DimpleProfile::kFlatPunch: {
        const Eigen::Vector3d p = probe_R_axis * Eigen::Vector3d(u, v, 0.0);  // in the probe frame
        return depth * flat_punch_profile(p.x(), p.y(), face_half.x(), face_half.y(), radius);
      }
    }
    return 0.0;
  }
  /// No point farther than this from the axis moves [m].
  double support_radius() const {
    const double reach = profile == DimpleProfile::kFlatPunch ? face_half.norm() / std::max(axis_probe.z(), 0.5) + radius
                                                              : radius;
    return reach + centre.norm();
  }
  bool active() const { return depth > 0.0 && radius > 0.0; }
};

/// What a ray caster needs of a Dimple, computed once per image rather than once per ray.
struct DimpleFrame {
  Eigen::Matrix3d probe_R_axis;
  Eigen::Isometry3d world_T_axis, axis_T_world;
  double support_radius = 0.0;  ///< [m]

  explicit DimpleFrame(const Dimple& d)
      : probe_R_axis(d.probe_R_axis()),
        world_T_axis(d.world_T_axis()),
        axis_T_world(world_T_axis.inverse()),
        support_radius(d.support_radius()) {}
};

}  // namespace asee::sim
