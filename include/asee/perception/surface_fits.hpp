// SPDX-License-Identifier: MIT
// The tip estimator's surface fits (steps 3-5), over weighted points in the probe frame (x, y,
// z [m], weight): a height field z = a + b x + c y + d x^2 + e x y + f y^2 by weighted least
// squares, with a plane fallback; its residual and normal spread; and an implicit quadric
// (Taubin), exact for planes, cylinders and ellipsoids; and camera 2's displacement against
// camera 1 from the voxels both cameras see. Every input and output is explicit. With
// asee::instances (core/instances.hpp) the bodies are compiled once, in the library.
#pragma once

#include "asee/core/constants.hpp"
#include "asee/core/instances.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/StdVector>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace asee::surface_fit {

/// Points to fit: x, y, z [m] in the probe frame and a weight [1].
using WeightedPoints = std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>>;
/// Height-field coefficients a, b, c, d, e, f [m, 1, 1, 1/m, 1/m, 1/m].
using HeightField = Eigen::Matrix<double, 6, 1>;

/// Ridge on camera 2's sideways displacement, as a share of the offset's own weight [1].
inline constexpr double kDisplacementRidge = 0.05;

/// A unique quadric needs this gap between its two smallest generalized eigenvalues [1].
inline constexpr double kEigenGap = 10.0;

#if !ASEE_INSTANCE_BODIES
// Compiled in asee::instances; each is described at its definition below.
bool fit_height_field(const WeightedPoints& fit, HeightField& coef);
double height_field_rms(const WeightedPoints& fit, const HeightField& c);
float height_field_spread_deg(const WeightedPoints& fit, const HeightField& c);
Eigen::Vector3d camera_displacement(const WeightedPoints& fit, const std::vector<std::uint32_t>& fit_index,
                                    const std::vector<VoxelCameras>& cameras, const Eigen::Matrix3f& probe_R_cam1,
                                    const HeightField& c, std::size_t min_shared);
bool implicit_quadric_normal(const WeightedPoints& fit, double r2max, double z_guess, Eigen::Vector3d& n, double& rms);
#else

/// Fits the height field; false when even the plane fallback (a + b x + c y, d = e = f = 0) is
/// ill-conditioned. Columns are scaled so the Gram matrix is well conditioned ([m] vs [m^2]).
ASEE_INSTANCE_INLINE bool fit_height_field(const WeightedPoints& fit, HeightField& coef) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  HeightField rhs = HeightField::Zero();
  for (const Eigen::Vector4d& f : fit) {
    const Eigen::Vector3d q = f.head<3>();
    const double w = f.w();
    HeightField phi;
    phi << 1.0, q.x(), q.y(), q.x() * q.x(), q.x() * q.y(), q.y() * q.y();
    A.noalias() += w * phi * phi.transpose();
    rhs.noalias() += w * q.z() * phi;
  }
  const HeightField d = A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, 6, 6> As = d.asDiagonal() * A * d.asDiagonal();
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(As);
  const HeightField D = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() == Eigen::Success && D.minCoeff() > 1e-9 * D.maxCoeff()) {
    coef = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
    if (coef.allFinite()) return true;
  }
  const Eigen::Matrix3d P = As.topLeftCorner<3, 3>();
  Eigen::LDLT<Eigen::Matrix3d> l3(P);
  const Eigen::Vector3d D3 = l3.vectorD().cwiseAbs();
  if (l3.info() != Eigen::Success || !(D3.minCoeff() > 1e-9 * D3.maxCoeff())) return false;
  const Eigen::Vector3d c3 = d.head<3>().asDiagonal() * l3.solve(d.head<3>().asDiagonal() * rhs.head<3>());
  coef.setZero();
  coef.head<3>() = c3;
  return c3.allFinite();
}

/// Weighted RMS of the height field's vertical residual scaled to a distance [m].
ASEE_INSTANCE_INLINE double height_field_rms(const WeightedPoints& fit, const HeightField& c) {
  double num = 0.0, den = 0.0;
  for (const Eigen::Vector4d& pt : fit) {
    const Eigen::Vector3d q = pt.head<3>();
    const double w = pt.w();
    const double f = c(0) + c(1) * q.x() + c(2) * q.y() + c(3) * q.x() * q.x() + c(4) * q.x() * q.y() + c(5) * q.y() * q.y();
    const double fx = c(1) + 2 * c(3) * q.x() + c(4) * q.y();
    const double fy = c(2) + c(4) * q.x() + 2 * c(5) * q.y();
    const double e = (q.z() - f) / std::sqrt(1.0 + fx * fx + fy * fy);
    num += w * e * e;
    den += w;
  }
  return den > 0.0 ? std::sqrt(num / den) : std::numeric_limits<double>::infinity();
}

/// How much the height field's normals turn over the fitted points [deg].
ASEE_INSTANCE_INLINE float height_field_spread_deg(const WeightedPoints& fit, const HeightField& c) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector4d& f : fit) {
    const Eigen::Vector3d q = f.head<3>();
    sum += Eigen::Vector3d(-(c(1) + 2 * c(3) * q.x() + c(4) * q.y()), -(c(2) + c(4) * q.x() + 2 * c(5) * q.y()), 1.0)
               .normalized();
  }
  return static_cast<float>(std::acos(std::min(1.0, sum.norm() / static_cast<double>(fit.size()))) * kDegPerRad<double>);
}

/// Camera 2's displacement against camera 1 near the tip, in the probe frame [m], from the
/// fitted points (fit; fit_index: each one's index into cameras) whose voxel holds at least two
/// points of each camera; probe_R_cam1 turns the voxels' gaps into the probe frame, c is the
/// height field fitted to the points. In such a voxel the gap g between the cameras' means, less
/// what the slope makes of its sideways part, is the displaced surface's local offset:
/// g_z - grad h . g_xy = D_z - grad h . D_xy. D is the weighted least-squares fit of that over
/// the voxels (weights: the fit's, times n1 n2 / (n1 + n2), the gap's inverse variance); a small
/// ridge on D_xy keeps what the slopes cannot tell (along a plane) at 0. Zero with fewer than
/// min_shared such voxels.
ASEE_INSTANCE_INLINE Eigen::Vector3d camera_displacement(const WeightedPoints& fit,
                                                         const std::vector<std::uint32_t>& fit_index,
                                                         const std::vector<VoxelCameras>& cameras,
                                                         const Eigen::Matrix3f& probe_R_cam1, const HeightField& c,
                                                         std::size_t min_shared) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::size_t shared = 0;
  for (std::size_t k = 0; k < fit.size(); ++k) {
    const VoxelCameras& vc = cameras[fit_index[k]];
    if (vc.n1 < 2 || vc.n2 < 2) continue;
    const Eigen::Vector3d g = (probe_R_cam1 * vc.gap_cam1).cast<double>();
    const double x = fit[k].x(), y = fit[k].y();
    const double hx = c(1) + 2 * c(3) * x + c(4) * y, hy = c(2) + c(4) * x + 2 * c(5) * y;
    const Eigen::Vector3d a(-hx, -hy, 1.0);
    const double w = fit[k].w() * vc.n1 * vc.n2 / static_cast<double>(vc.n1 + vc.n2);
    A.noalias() += w * a * a.transpose();
    b.noalias() += w * (g.z() - hx * g.x() - hy * g.y()) * a;
    ++shared;
  }
  if (shared < min_shared || !(A(2, 2) > 0.0)) return Eigen::Vector3d::Zero();
  A(0, 0) += kDisplacementRidge * A(2, 2);
  A(1, 1) += kDisplacementRidge * A(2, 2);
  const Eigen::Vector3d D = A.ldlt().solve(b);
  return D.allFinite() ? D : Eigen::Vector3d::Zero();
}

// Taubin's fit of F(p) = a . (phi(p) - mu) = 0, phi = [x^2 y^2 z^2 xy xz yz x y z] in units of
// fit_radius: minimise sum w F^2 / sum w |grad F|^2 (a generalized eigenproblem). The normal is
// grad F where the probe axis meets the surface (the root of F(0, 0, z) nearest z_guess), with
// z >= 0 (eq. 1); rms is the geometric residual |F| / |grad F| [m]. False when there is no
// unique quadric or no root near z_guess.
ASEE_INSTANCE_INLINE bool implicit_quadric_normal(const WeightedPoints& fit, double r2max, double z_guess,
                                                  Eigen::Vector3d& n, double& rms) {
  using V9 = Eigen::Matrix<double, 9, 1>;
  using M9 = Eigen::Matrix<double, 9, 9>;
  const double L = std::sqrt(r2max);  // length unit for conditioning
  auto phi = [](const Eigen::Vector3d& p) {
    V9 f;
    f << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), p.x() * p.y(), p.x() * p.z(), p.y() * p.z(), p.x(), p.y(), p.z();
    return f;
  };
  auto grad_rows = [](const Eigen::Vector3d& p) {
    Eigen::Matrix<double, 3, 9> g;
    g << 2 * p.x(), 0, 0, p.y(), p.z(), 0, 1, 0, 0,  //
        0, 2 * p.y(), 0, p.x(), 0, p.z(), 0, 1, 0,   //
        0, 0, 2 * p.z(), 0, p.x(), p.y(), 0, 0, 1;
    return g;
  };
  V9 mu = V9::Zero();
  double wsum = 0.0;
  for (const Eigen::Vector4d& f : fit) {
    const Eigen::Vector3d q = f.head<3>();
    const double w = f.w();
    mu += w * phi(q / L);
    wsum += w;
  }
  if (!(wsum > 0.0)) return false;
  mu /= wsum;
  M9 M = M9::Zero(), N = M9::Zero();
  for (const Eigen::Vector4d& f : fit) {
    const Eigen::Vector3d q = f.head<3>();
    const double w = f.w();
    const Eigen::Vector3d u = q / L;
    const V9 d = phi(u) - mu;
    M.noalias() += w * d * d.transpose();
    const Eigen::Matrix<double, 3, 9> g = grad_rows(u);
    N.noalias() += w * g.transpose() * g;
  }
  // Planar data leave N singular (no z^2 gradient); a tiny ridge keeps the problem definite,
  // and the residual comparison then prefers the height field's answer.
  N.diagonal().array() += 1e-9 * N.trace();
  Eigen::GeneralizedSelfAdjointEigenSolver<M9> ges(M, N, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (ges.info() != Eigen::Success) return false;
  // A unique quadric needs a clear gap to the next eigenvalue; planar data admit a whole family
  // (plane pairs) with near-equal eigenvalues, whose gradient at the tip is arbitrary.
  const Eigen::Matrix<double, 9, 1> lam = ges.eigenvalues();
  if (!(lam(1) > kEigenGap * std::max(lam(0), 0.0))) return false;
  const V9 a = ges.eigenvectors().col(0);
  if (!a.allFinite()) return false;
  const double c0 = -a.dot(mu);
  // F(0, 0, z) = a2 z^2 + a8 z + c0 (units of L).
  const double A2 = a(2), B = a(8);
  const double zg = z_guess / L;
  double z = 0.0;
  if (std::fabs(A2) < 1e-12 * std::max(1.0, std::fabs(B))) {
    if (std::fabs(B) < 1e-12) return false;
    z = -c0 / B;
  } else {
    const double disc = B * B - 4.0 * A2 * c0;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    const double z1 = (-B - sq) / (2.0 * A2), z2 = (-B + sq) / (2.0 * A2);
    z = std::fabs(z1 - zg) < std::fabs(z2 - zg) ? z1 : z2;
  }
  if (std::fabs(z - zg) > 0.5) return false;  // the surface must pass near the height field's
  const Eigen::Vector3d g = grad_rows(Eigen::Vector3d(0.0, 0.0, z)) * a;
  const double gn = g.norm();
  if (!(gn > 1e-9) || !g.allFinite()) return false;
  n = g / gn;
  if (n.z() < 0.0) n = -n;  // eq. (1)
  // Geometric residual |F| / |grad F| [m].
  double num = 0.0, den = 0.0;
  for (const Eigen::Vector4d& f : fit) {
    const Eigen::Vector3d q = f.head<3>();
    const double w = f.w();
    const Eigen::Vector3d u = q / L;
    const double F = a.dot(phi(u) - mu);
    const double G = (grad_rows(u) * a).norm();
    if (!(G > 1e-12)) return false;
    const double e = F / G * L;
    num += w * e * e;
    den += w;
  }
  rms = std::sqrt(num / den);
  return std::isfinite(rms);
}

#endif  // ASEE_INSTANCE_BODIES

}  // namespace asee::surface_fit
