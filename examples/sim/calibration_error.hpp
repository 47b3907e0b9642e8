// SPDX-License-Identifier: MIT
// Calibration error: the rig the pipeline is told about differs from the simulated truth as a
// real calibration does. Defaults: 0.5 mm and 0.3 deg on cam1_T_cam2 and on cam1_T_probe, about
// what Park-Martin hand-eye calibration (calib/hand_eye.hpp) gives from a few poses with a few mm
// of tracking noise; 0.5 mm on the probe length (a tip measured with calipers); 0.1 N on the
// force sensor's zero (a drifting strain-gauge offset). Each error has exactly its stated size,
// in a seeded random direction (sign). Example-side code, not part of the library.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace asee::sim {

struct CalibrationErrorSettings {
  bool enabled = true;
  double translation = 0.0005;   ///< |t| of each transform's error [m]
  double rotation_deg = 0.3;     ///< rotation angle of each transform's error [deg]
  double probe_length = 0.0005;  ///< tip offset along the probe axis [m]
  double force_offset = 0.1;     ///< the force sensor's zero offset [N]
  std::uint64_t seed = 11;
};

/// The rig as the pipeline knows it (the truth plus the calibration error).
struct CalibratedRig {
  Eigen::Isometry3d cam1_T_cam2 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d cam1_T_probe = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_T_probe = Eigen::Isometry3d::Identity();
  double force_zero_offset = 0.0;  ///< the sensor reads true force + this [N]; the pipeline assumes 0
};

/// A rigid error of exactly `translation` [m] and `angle` [rad], in uniformly random directions.
inline Eigen::Isometry3d random_rigid_error(double translation, double angle, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto unit = [&] {
    Eigen::Vector3d v(g(rng), g(rng), g(rng));
    const double n = v.norm();
    return n > 1e-12 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitX();
  };
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(angle, unit()).toRotationMatrix();
  E.translation() = translation * unit();
  return E;
}

/// The pipeline's rig from the true one: est = truth * E, E the error in the transform's source
/// frame (truth^-1 * est = E: |t| and angle exactly as set); the probe tip moved along its axis
/// by +-probe_length; the force zero offset +-force_offset. Disabled: the truth, zero offset.
inline CalibratedRig calibrated_rig(const Eigen::Isometry3d& cam1_T_cam2, const Eigen::Isometry3d& cam1_T_probe,
                                    const Eigen::Isometry3d& flange_T_probe, const CalibrationErrorSettings& e) {
  CalibratedRig r;
  r.cam1_T_cam2 = cam1_T_cam2;
  r.cam1_T_probe = cam1_T_probe;
  r.flange_T_probe = flange_T_probe;
  if (!e.enabled) return r;
  std::mt19937_64 rng(e.seed);
  const double angle = e.rotation_deg * 0.017453292519943295;
  r.cam1_T_cam2 = cam1_T_cam2 * random_rigid_error(e.translation, angle, rng);
  r.cam1_T_probe = cam1_T_probe * random_rigid_error(e.translation, angle, rng);
  std::bernoulli_distribution coin(0.5);
  const double length = coin(rng) ? e.probe_length : -e.probe_length;
  r.flange_T_probe = flange_T_probe * Eigen::Translation3d(0.0, 0.0, length);
  r.force_zero_offset = coin(rng) ? e.force_offset : -e.force_offset;
  return r;
}

/// The angle between the axes z of two frames given in a common one [deg]: for the true and the
/// calibrated cam1_T_probe, how far the probe axis the pipeline believes in is off the true one.
/// Aligning the believed axis with the normal leaves the true axis off by this much, and nothing
/// the cameras see can reveal it: a floor under A1's residual.
inline double z_axis_angle_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double c = a.linear().col(2).dot(b.linear().col(2));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 57.29577951308232;
}

}  // namespace asee::sim
