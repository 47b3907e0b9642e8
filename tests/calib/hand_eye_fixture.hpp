// SPDX-License-Identifier: MIT
// Test helper: synthetic eye-in-hand calibration data from a known flange_T_cam, seeded, with
// optional noise on the camera poses; and a writer for asee_handeye's input format.
#pragma once

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace asee_test {

struct HandEyeCase {
  Eigen::Isometry3d flange_T_cam = Eigen::Isometry3d::Identity();   // the X to recover
  Eigen::Isometry3d base_T_target = Eigen::Isometry3d::Identity();  // checkerboard in the base
  std::vector<Eigen::Isometry3d> base_T_flange;
  std::vector<Eigen::Isometry3d> cam_T_target;  // noisy when sigma_r or sigma_t > 0
};

/// The known X used by every test: 0.4 rad about (1, 2, 3)/|.|, t = (0.05, -0.03, 0.08) [m].
inline Eigen::Isometry3d known_flange_T_cam() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.05, -0.03, 0.08);
  return X;
}

/// Left perturbation in the given frame: exp([sigma_r xi]x) and sigma_t eta, xi, eta ~ N(0, I3).
inline Eigen::Isometry3d random_perturbation(std::mt19937& rng, double sigma_r, double sigma_t) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d w(sigma_r * g(rng), sigma_r * g(rng), sigma_r * g(rng));
  const Eigen::Vector3d v(sigma_t * g(rng), sigma_t * g(rng), sigma_t * g(rng));
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  if (w.norm() > 0.0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  D.translation() = v;
  return D;
}

/// n flange poses above a checkerboard (camera 0.3-0.6 m away, tilts of 0.3-0.6 rad about varied
/// axes), cam_T_target = X^-1 base_T_flange^-1 base_T_target, then (if sigma > 0) perturbed in the
/// camera frame: cam_T_target <- D cam_T_target with D = random_perturbation(sigma_r [rad], sigma_t [m]).
inline HandEyeCase make_hand_eye_case(std::uint32_t seed, std::size_t n, double sigma_r = 0.0, double sigma_t = 0.0,
                                      const Eigen::Isometry3d& X = known_flange_T_cam()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HandEyeCase c;
  c.flange_T_cam = X;
  c.base_T_target.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    // Looking down (flange z towards -z of the base), tilted about random axes.
    const Eigen::Matrix3d down = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    // Tilt axis near base axis i % 3, angle 0.3-0.6 rad of random sign: consecutive poses rotate
    // about clearly different axes, so even n = 3 is well conditioned.
    const Eigen::Vector3d axis =
        (Eigen::Vector3d::Unit(static_cast<Eigen::Index>(i % 3)) + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng)))
            .normalized();
    const double a = u(rng);
    F.linear() = Eigen::AngleAxisd((a < 0 ? -1.0 : 1.0) * (0.3 + 0.3 * std::abs(a)), axis).toRotationMatrix() * down;
    F.translation() = Eigen::Vector3d(0.5 + 0.15 * u(rng), 0.15 * u(rng), 0.45 + 0.1 * u(rng));
    c.base_T_flange.push_back(F);
    Eigen::Isometry3d C = X.inverse(Eigen::Isometry) * F.inverse(Eigen::Isometry) * c.base_T_target;
    if (sigma_r > 0.0 || sigma_t > 0.0) C = random_perturbation(rng, sigma_r, sigma_t) * C;
    c.cam_T_target.push_back(C);
  }
  return c;
}

/// n poses whose rotations are all about the base z axis (parallel motion axes: degenerate).
inline HandEyeCase make_parallel_axes_case(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HandEyeCase c;
  c.flange_T_cam = known_flange_T_cam();
  c.base_T_target.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = Eigen::AngleAxisd(1.2 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    F.translation() = Eigen::Vector3d(0.5 + 0.15 * u(rng), 0.15 * u(rng), 0.45 + 0.1 * u(rng));
    c.base_T_flange.push_back(F);
    c.cam_T_target.push_back(c.flange_T_cam.inverse(Eigen::Isometry) * F.inverse(Eigen::Isometry) *
                             c.base_T_target);
  }
  return c;
}

/// Writes one matrix row-major, 16 numbers, full precision.
inline void write_matrix(std::FILE* f, const Eigen::Matrix4d& M) {
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) std::fprintf(f, " %.17g", M(r, col));
}

/// asee_handeye's input: "# comment" header, then per line base_T_flange (16) and cam_T_target (16).
inline bool write_hand_eye_file(const std::string& path, const HandEyeCase& c, const char* comment = nullptr) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "# asee_handeye input: base_T_flange (16, row-major) then cam_T_target (16, row-major)\n");
  if (comment != nullptr) std::fprintf(f, "# %s\n", comment);
  for (std::size_t i = 0; i < c.base_T_flange.size(); ++i) {
    write_matrix(f, c.base_T_flange[i].matrix());
    std::fprintf(f, "   ");
    write_matrix(f, c.cam_T_target[i].matrix());
    std::fprintf(f, "\n");
  }
  return std::fclose(f) == 0;
}

}  // namespace asee_test
