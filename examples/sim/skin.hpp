// SPDX-License-Identifier: MIT
// Skin that gives: a probe pressing with force F indents the skin as a smooth dimple, F / k deep
// at the tip (k the skin stiffness of the force model), fading to 0 at `radius` from the probe
// axis. The force model and the ray caster read the same Indentation. Example-side code.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>

namespace asee::sim {

/// The dimple's shape: 1 on the axis, 0 from `radius` on, (1 - s^2)^2 with s = r / radius in
/// between: zero slope on the axis and at the rim (C1), so the skin has no crease [1].
inline double dimple_profile(double r, double radius) {
  if (!(radius > 0.0) || !(r < radius)) return 0.0;
  const double s2 = (r / radius) * (r / radius);
  return (1.0 - s2) * (1.0 - s2);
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

/// Where the skin is indented: along the probe axis (+z of world_T_probe), around its axis.
struct Dimple {
  Eigen::Isometry3d world_T_probe = Eigen::Isometry3d::Identity();
  double depth = 0.0;        ///< at the tip [m] (0: rigid skin)
  double radius = 0.015;     ///< where it has faded to 0 [m]
  int probe_surface = -1;    ///< the probe body's index in the Scene (not skin; -1: none)
  /// Displacement along the probe axis at distance r [m] from it [m].
  double at(double r) const { return depth * dimple_profile(r, radius); }
  bool active() const { return depth > 0.0 && radius > 0.0; }
};

}  // namespace asee::sim
