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

/// A unique quadric needs this gap between its two smallest generalized eigenvalues [1]: planar
/// data give a family of plane pairs (a ratio near 1); a torso's patch under D405 noise 4-9.
inline constexpr double kEigenGap = 3.0;

/// An implicit quadric F(p) = a . (phi(p / L) - mu) = 0, phi = [x^2 y^2 z^2 xy xz yz x y z], in
/// units of L [m] (for conditioning).
struct ImplicitQuadric {
  Eigen::Matrix<double, 9, 1> a = Eigen::Matrix<double, 9, 1>::Zero(), mu = Eigen::Matrix<double, 9, 1>::Zero();
  double L = 1.0;  ///< [m]
};

#if !ASEE_INSTANCE_BODIES
// Compiled in asee::instances; each is described at its definition below.
bool fit_height_field(const WeightedPoints& fit, HeightField& coef);
double height_field_rms(const WeightedPoints& fit, const HeightField& c);
float height_field_spread_deg(const WeightedPoints& fit, const HeightField& c);
Eigen::Vector3d camera_displacement(const WeightedPoints& fit, const std::vector<std::uint32_t>& fit_index,
                                    const std::vector<VoxelCameras>& cameras, const Eigen::Matrix3f& probe_R_cam1,
                                    const HeightField& c, std::size_t min_shared);
bool fit_implicit_quadric(const WeightedPoints& fit, double r2max, ImplicitQuadric& q);
double implicit_distance(const ImplicitQuadric& q, const Eigen::Vector3d& p);
bool implicit_axis_normal(const ImplicitQuadric& q, double z_guess, Eigen::Vector3d& g, double* z_axis);
double implicit_curvature(const ImplicitQuadric& q, const Eigen::Vector3d& p);
double height_field_curvature(const HeightField& c);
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

namespace detail {
inline Eigen::Matrix<double, 9, 1> quadric_phi(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 9, 1> f;
  f << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), p.x() * p.y(), p.x() * p.z(), p.y() * p.z(), p.x(), p.y(), p.z();
  return f;
}
inline Eigen::Matrix<double, 3, 9> quadric_grad_rows(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 3, 9> g;
  g << 2 * p.x(), 0, 0, p.y(), p.z(), 0, 1, 0, 0,  //
      0, 2 * p.y(), 0, p.x(), 0, p.z(), 0, 1, 0,   //
      0, 0, 2 * p.z(), 0, p.x(), p.y(), 0, 0, 1;
  return g;
}
}  // namespace detail

// Taubin's fit of F(p) = a . (phi(p) - mu) = 0 in units of fit_radius: minimise sum w F^2 /
// sum w |grad F|^2 (a generalized eigenproblem). False when there is no unique quadric.
ASEE_INSTANCE_INLINE bool fit_implicit_quadric(const WeightedPoints& fit, double r2max, ImplicitQuadric& q) {
  using V9 = Eigen::Matrix<double, 9, 1>;
  using M9 = Eigen::Matrix<double, 9, 9>;
  const double L = std::sqrt(r2max);  // length unit for conditioning
  V9 mu = V9::Zero();
  double wsum = 0.0;
  for (const Eigen::Vector4d& f : fit) {
    mu += f.w() * detail::quadric_phi(f.head<3>() / L);
    wsum += f.w();
  }
  if (!(wsum > 0.0) || !(L > 0.0)) return false;
  mu /= wsum;
  M9 M = M9::Zero(), N = M9::Zero();
  for (const Eigen::Vector4d& f : fit) {
    if (!(f.w() > 0.0)) continue;
    const Eigen::Vector3d u = f.head<3>() / L;
    const V9 d = detail::quadric_phi(u) - mu;
    M.noalias() += f.w() * d * d.transpose();
    const Eigen::Matrix<double, 3, 9> g = detail::quadric_grad_rows(u);
    N.noalias() += f.w() * g.transpose() * g;
  }
  // Planar data leave N singular (no z^2 gradient); a tiny ridge keeps the problem definite,
  // and the residual comparison then prefers the height field's answer.
  N.diagonal().array() += 1e-9 * N.trace();
  Eigen::GeneralizedSelfAdjointEigenSolver<M9> ges(M, N, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (ges.info() != Eigen::Success) return false;
  // A unique quadric needs a clear gap to the next eigenvalue; planar data admit a whole family
  // (plane pairs) with near-equal eigenvalues, whose gradient at the tip is arbitrary.
  const V9 lam = ges.eigenvalues();
  if (!(lam(1) > kEigenGap * std::max(lam(0), 0.0))) return false;
  const V9 a = ges.eigenvectors().col(0);
  if (!a.allFinite()) return false;
  q.a = a;
  q.mu = mu;
  q.L = L;
  return true;
}

/// The geometric distance |F| / |grad F| with F's sign [m]; NaN where the gradient vanishes.
ASEE_INSTANCE_INLINE double implicit_distance(const ImplicitQuadric& q, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u = p / q.L;
  const double F = q.a.dot(detail::quadric_phi(u) - q.mu);
  const double G = (detail::quadric_grad_rows(u) * q.a).norm();
  return G > 1e-12 ? F / G * q.L : std::numeric_limits<double>::quiet_NaN();
}

/// grad F (unit, F's own sign) where the probe axis meets the surface: the root of F(0, 0, z)
/// nearest z_guess [m] (z_axis, when given, receives it [m]). False when there is no root near it.
ASEE_INSTANCE_INLINE bool implicit_axis_normal(const ImplicitQuadric& q, double z_guess, Eigen::Vector3d& g_out,
                                               double* z_axis) {
  const double c0 = -q.a.dot(q.mu);
  // F(0, 0, z) = a2 z^2 + a8 z + c0 (units of L).
  const double A2 = q.a(2), B = q.a(8);
  const double zg = z_guess / q.L;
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
  const Eigen::Vector3d g = detail::quadric_grad_rows(Eigen::Vector3d(0.0, 0.0, z)) * q.a;
  const double gn = g.norm();
  if (!(gn > 1e-9) || !g.allFinite()) return false;
  g_out = g / gn;
  if (z_axis) *z_axis = z * q.L;
  return true;
}

/// The largest principal curvature |kappa| of the quadric at its point p [1/m]: the Hessian of F
/// across the normal over |grad F|.
ASEE_INSTANCE_INLINE double implicit_curvature(const ImplicitQuadric& q, const Eigen::Vector3d& p) {
  const Eigen::Matrix<double, 9, 1>& a = q.a;
  Eigen::Matrix3d H;
  H << 2 * a(0), a(3), a(4), a(3), 2 * a(1), a(5), a(4), a(5), 2 * a(2);
  const Eigen::Vector3d g = detail::quadric_grad_rows(p / q.L) * a;
  if (!(g.norm() > 1e-12)) return 0.0;
  const Eigen::Vector3d n = g.normalized(), t1 = n.unitOrthogonal(), t2 = n.cross(t1);
  Eigen::Matrix2d T;
  T << t1.dot(H * t1), t1.dot(H * t2), t2.dot(H * t1), t2.dot(H * t2);
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(T).eigenvalues().cwiseAbs().maxCoeff() / (q.L * g.norm());
}

/// The largest principal curvature |kappa| of the height field on the axis (x = y = 0) [1/m].
ASEE_INSTANCE_INLINE double height_field_curvature(const HeightField& c) {
  Eigen::Matrix2d H;
  H << 2 * c(3), c(4), c(4), 2 * c(5);
  const double g2 = c(1) * c(1) + c(2) * c(2);
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(H).eigenvalues().cwiseAbs().maxCoeff() / (1.0 + g2);
}

// The implicit quadric's normal where the probe axis meets it, with z >= 0 (eq. 1); rms is the
// weighted geometric residual [m]. False when there is no unique quadric or no root near z_guess.
ASEE_INSTANCE_INLINE bool implicit_quadric_normal(const WeightedPoints& fit, double r2max, double z_guess,
                                                  Eigen::Vector3d& n, double& rms) {
  ImplicitQuadric q;
  if (!fit_implicit_quadric(fit, r2max, q) || !implicit_axis_normal(q, z_guess, n, nullptr)) return false;
  if (n.z() < 0.0) n = -n;  // eq. (1)
  double num = 0.0, den = 0.0;
  for (const Eigen::Vector4d& f : fit) {
    const double e = implicit_distance(q, f.head<3>());
    if (!std::isfinite(e)) return false;
    num += f.w() * e * e;
    den += f.w();
  }
  rms = std::sqrt(num / den);
  return std::isfinite(rms);
}

#endif  // ASEE_INSTANCE_BODIES

}  // namespace asee::surface_fit
