// SPDX-License-Identifier: MIT
// The reference scenes of the simulated rig, built in the probe frame of a fixed probe pose and
// expressed in any "world" frame through world_T_probe: a tilted plane through the tip, a forearm
// on a table with the probe off its ridge, a torso-like ellipsoid. Each returns the exact normal
// under the tip in the probe frame (z >= 0, eq. 1).
#pragma once

#include "sim/surfaces.hpp"

#include <asee/core/constants.hpp>

namespace asee::sim {

/// The probe head and body as a box behind the tip face (z <= 0 in the probe frame): it occludes
/// the skin under it and is itself seen by the cameras. Size of a C1-6-like curved array probe.
struct ProbeBody {
  Eigen::Vector3d half_extents = Eigen::Vector3d(0.030, 0.010, 0.060);  ///< [m] x (array), y, z
};

inline Box& add_probe_body(Scene& scene, const Eigen::Isometry3d& world_T_probe, const ProbeBody& b = {}) {
  Eigen::Isometry3d probe_T_box = Eigen::Isometry3d::Identity();
  probe_T_box.translation() = Eigen::Vector3d(0.0, 0.0, -b.half_extents.z());
  return scene.add<Box>(world_T_probe * probe_T_box, b.half_extents);
}

/// Plane through the tip; its normal in the probe frame is n_probe (into the body).
inline Eigen::Vector3d add_tilted_plane(Scene& scene, const Eigen::Isometry3d& world_T_probe,
                                        const Eigen::Vector3d& n_probe, double depth_m = 0.0) {
  const Eigen::Vector3d n = n_probe.normalized();
  scene.add<Plane>(world_T_probe * (depth_m * n), -(world_T_probe.linear() * n));
  return n;
}

struct ForearmGeometry {
  double half_width = 0.03;    ///< ry: half the arm's width [m] (6 cm arm)
  double half_height = 0.025;  ///< rz: half the arm's height [m]
  double length = 0.30;        ///< [m]
};

/// Forearm (elliptic cylinder along probe x) on a table, touching the tip, the probe `offset_m`
/// off the ridge along probe y, the probe axis normal to the table. Returns the true normal
/// under the tip in the probe frame.
inline Eigen::Vector3d add_forearm(Scene& scene, const Eigen::Isometry3d& world_T_probe, double offset_m,
                                   const ForearmGeometry& g = {}) {
  const double ry = g.half_width, rz = g.half_height, d = offset_m;
  const double zc = rz * std::sqrt(std::max(0.0, 1.0 - (d / ry) * (d / ry)));  // centre depth under the tip
  Eigen::Isometry3d probe_T_arm = Eigen::Isometry3d::Identity();
  probe_T_arm.translation() = Eigen::Vector3d(0.0, -d, zc);
  // Body frame of the cylinder: x along the arm, y across, z "down" into the table (= probe z).
  scene.add<EllipticCylinder>(world_T_probe * probe_T_arm, ry, rz, g.length);
  scene.add<Plane>(world_T_probe * Eigen::Vector3d(0.0, 0.0, zc + rz), -(world_T_probe.linear() * Eigen::Vector3d::UnitZ()));
  return Eigen::Vector3d(0.0, -d / (ry * ry), zc / (rz * rz)).normalized();
}

struct TorsoGeometry {
  Eigen::Vector3d semi_axes = Eigen::Vector3d(0.17, 0.13, 0.11);  ///< [m] left-right, up-down, front-back
};

/// Torso-like ellipsoid whose surface passes through the tip at the surface point with outward
/// normal direction given by (azimuth [rad] about the body's long axis, elevation [rad]); the
/// probe is tilted by `probe_tilt` [rad] about probe x relative to that normal. Returns the true
/// normal under the tip in the probe frame.
inline Eigen::Vector3d add_torso(Scene& scene, const Eigen::Isometry3d& world_T_probe, double azimuth,
                                 double elevation, double probe_tilt, const TorsoGeometry& g = {}) {
  const Eigen::Vector3d& r = g.semi_axes;
  // Surface point by its parametric angles; outward normal there.
  const Eigen::Vector3d u(std::cos(elevation) * std::sin(azimuth), std::sin(elevation), -std::cos(elevation) * std::cos(azimuth));
  const Eigen::Vector3d p_body = r.cwiseProduct(u);
  const Eigen::Vector3d n_body = p_body.cwiseQuotient(r.cwiseProduct(r)).normalized();
  // Orient the body so that the inward normal (-n) is the probe's tilted z axis.
  const Eigen::Vector3d z_probe_in_probe = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d want_probe = Eigen::AngleAxisd(probe_tilt, Eigen::Vector3d::UnitX()) * z_probe_in_probe;
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(-n_body, want_probe);
  Eigen::Isometry3d probe_T_body = Eigen::Isometry3d::Identity();
  probe_T_body.linear() = q.toRotationMatrix();
  probe_T_body.translation() = -(probe_T_body.linear() * p_body);  // the surface point sits at the tip
  scene.add<Ellipsoid>(world_T_probe * probe_T_body, r);
  return want_probe;
}

/// Normal of a disc of radius `radius` [m] on an ellipsoid around a surface point: the mean
/// outward normal over the surface patch above the disc in the tangent plane, each sample
/// projected onto the surface along the normal (the paper's A2 ground truth, Sec. III-A).
inline Eigen::Vector3d disc_normal(const Ellipsoid& e, const Eigen::Vector3d& centre_world, double radius, int n = 24) {
  const Eigen::Vector3d n0 = e.normal_at(centre_world);
  const Eigen::Vector3d a = n0.unitOrthogonal(), b = n0.cross(a);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const double x = radius * (2.0 * i / n - 1.0), y = radius * (2.0 * j / n - 1.0);
      if (x * x + y * y > radius * radius) continue;
      Hit hit;
      const Eigen::Vector3d from = centre_world + x * a + y * b + 0.05 * n0;
      if (e.intersect(from, -n0, 0.0, hit)) sum += hit.normal;
    }
  }
  return sum.normalized();
}

}  // namespace asee::sim
