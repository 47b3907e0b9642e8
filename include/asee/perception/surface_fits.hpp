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
#include <array>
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

/// Weighted moments sum w x^a y^b z^c of points in units of L, for a + b + c <= 4: all that the
/// implicit quadric's fit and the height field's need (every entry of their matrices is one of
/// them). Adding a point is 35 products; sums of sectors are sums of their moments. Stored in
/// order of total degree, within a degree a descending, then b descending: 1, x, y, z, x^2, xy,
/// xz, y^2, yz, z^2, x^3, ...
class QuadricMoments {
 public:
  static constexpr int kCount = 35;
  explicit QuadricMoments(double L = 1.0) : L_(L) {}
  void clear(double L) {
    L_ = L;
    m_.fill(0.0);
  }
  /// p [m], w >= 0.
  void add(const Eigen::Vector3d& p, double w) {
    // Written out in the stored order: each degree from the one below, one product a term.
    const double x = p.x() / L_, y = p.y() / L_, z = p.z() / L_;
    double t[kCount];
    t[0] = w;
    t[1] = w * x, t[2] = w * y, t[3] = w * z;
    t[4] = t[1] * x, t[5] = t[1] * y, t[6] = t[1] * z, t[7] = t[2] * y, t[8] = t[2] * z, t[9] = t[3] * z;
    t[10] = t[4] * x, t[11] = t[4] * y, t[12] = t[4] * z, t[13] = t[5] * y, t[14] = t[5] * z, t[15] = t[6] * z;
    t[16] = t[7] * y, t[17] = t[7] * z, t[18] = t[8] * z, t[19] = t[9] * z;
    t[20] = t[10] * x, t[21] = t[10] * y, t[22] = t[10] * z, t[23] = t[11] * y, t[24] = t[11] * z;
    t[25] = t[12] * z, t[26] = t[13] * y, t[27] = t[13] * z, t[28] = t[14] * z, t[29] = t[15] * z;
    t[30] = t[16] * y, t[31] = t[16] * z, t[32] = t[17] * z, t[33] = t[18] * z, t[34] = t[19] * z;
    for (int k = 0; k < kCount; ++k) m_[k] += t[k];
  }
  /// Every point of positive weight.
  void add(const WeightedPoints& fit) {
    for (const Eigen::Vector4d& f : fit)
      if (f.w() > 0.0) add(f.head<3>(), f.w());
  }
  QuadricMoments& operator+=(const QuadricMoments& o) {
    for (int k = 0; k < kCount; ++k) m_[k] += o.m_[k];
    return *this;
  }
  QuadricMoments& operator-=(const QuadricMoments& o) {
    for (int k = 0; k < kCount; ++k) m_[k] -= o.m_[k];
    return *this;
  }
  /// sum w x^a y^b z^c (units of L), a + b + c <= 4.
  double operator()(int a, int b, int c) const { return m_[index(a, b, c)]; }
  double L() const { return L_; }

 private:
  static int index(int a, int b, int c) {
    // Degree d starts at C(d + 2, 3); within it, the r = b + c = d - a before come first.
    const int d = a + b + c, r = d - a;
    return d * (d + 1) * (d + 2) / 6 + r * (r + 1) / 2 + (r - b);
  }
  std::array<double, kCount> m_{};
  double L_ = 1.0;
};

/// The height field's geometric distance of q from it, > 0 deeper (probe +z is into the body)
/// [m]: the vertical residual over the slope's length.
inline double height_field_distance(const HeightField& c, const Eigen::Vector3d& q) {
  const double x = q.x(), y = q.y();
  const double h = c(0) + c(1) * x + c(2) * y + c(3) * x * x + c(4) * x * y + c(5) * y * y;
  const double hx = c(1) + 2 * c(3) * x + c(4) * y, hy = c(2) + c(4) * x + 2 * c(5) * y;
  return (q.z() - h) / std::sqrt(1.0 + hx * hx + hy * hy);
}

/// The height field's normal on the axis (x = y = 0): normalize(-b, -c, 1), z > 0 as eq. (1).
inline Eigen::Vector3d height_field_normal(const HeightField& c) { return Eigen::Vector3d(-c(1), -c(2), 1.0).normalized(); }

#if !ASEE_INSTANCE_BODIES
// Compiled in asee::instances; each is described at its definition below.
bool fit_height_field(const QuadricMoments& m, HeightField& coef);
bool fit_height_field(const WeightedPoints& fit, HeightField& coef);
double height_field_rms(const WeightedPoints& fit, const HeightField& c);
float height_field_spread_deg(const WeightedPoints& fit, const HeightField& c);
Eigen::Vector3d camera_displacement(const WeightedPoints& fit, const std::vector<std::uint32_t>& fit_index,
                                    const std::vector<VoxelCameras>& cameras, const Eigen::Matrix3f& probe_R_cam1,
                                    const HeightField& c, std::size_t min_shared);
bool fit_implicit_quadric(const QuadricMoments& m, ImplicitQuadric& q);
bool fit_implicit_quadric(const WeightedPoints& fit, double r2max, ImplicitQuadric& q);
double implicit_distance(const ImplicitQuadric& q, const Eigen::Vector3d& p);
bool implicit_axis_normal(const ImplicitQuadric& q, double z_guess, Eigen::Vector3d& g, double* z_axis);
double implicit_curvature(const ImplicitQuadric& q, const Eigen::Vector3d& p);
double height_field_curvature(const HeightField& c);
#else

namespace detail {
// The normal equations A c = rhs of the height field, columns scaled so the Gram matrix is well
// conditioned; the plane (a + b x + c y) when the quadric terms are not determined.
inline bool solve_height_field(const Eigen::Matrix<double, 6, 6>& A, const HeightField& rhs, HeightField& coef) {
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
}  // namespace detail

/// Fits the height field from the points' moments: its normal equations are sums of
/// w x^a y^b (a + b <= 4) and w z x^a y^b (a + b <= 2), solved in units of L and scaled back.
/// False when even the plane fallback (a + b x + c y, d = e = f = 0) is ill-conditioned.
ASEE_INSTANCE_INLINE bool fit_height_field(const QuadricMoments& mo, HeightField& coef) {
  static constexpr int e[6][2] = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}};  // 1 x y x^2 xy y^2
  Eigen::Matrix<double, 6, 6> A;
  HeightField rhs;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) A(i, j) = mo(e[i][0] + e[j][0], e[i][1] + e[j][1], 0);
    rhs(i) = mo(e[i][0], e[i][1], 1);
  }
  HeightField c;
  if (!detail::solve_height_field(A, rhs, c)) return false;
  // z / L = a' + b' x / L + ... : a = L a', b = b', d = d' / L.
  const double L = mo.L();
  coef << L * c(0), c(1), c(2), c(3) / L, c(4) / L, c(5) / L;
  return coef.allFinite();
}

/// The same from the points.
ASEE_INSTANCE_INLINE bool fit_height_field(const WeightedPoints& fit, HeightField& coef) {
  double L = 0.0;
  for (const Eigen::Vector4d& f : fit) L = std::max(L, std::max(std::fabs(f.x()), std::fabs(f.y())));
  QuadricMoments mo(L > 0.0 ? L : 1.0);
  mo.add(fit);
  return fit_height_field(mo, coef);
}


/// Weighted RMS of the height field's vertical residual scaled to a distance [m].
ASEE_INSTANCE_INLINE double height_field_rms(const WeightedPoints& fit, const HeightField& c) {
  double num = 0.0, den = 0.0;
  for (const Eigen::Vector4d& pt : fit) {
    const double e = height_field_distance(c, pt.head<3>());
    num += pt.w() * e * e;
    den += pt.w();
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
inline Eigen::Matrix<double, 3, 9> quadric_grad_rows(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 3, 9> g;
  g << 2 * p.x(), 0, 0, p.y(), p.z(), 0, 1, 0, 0,  //
      0, 2 * p.y(), 0, p.x(), 0, p.z(), 0, 1, 0,   //
      0, 0, 2 * p.z(), 0, p.x(), p.y(), 0, 0, 1;
  return g;
}
}  // namespace detail

// Taubin's fit of F(p) = a . (phi(p) - mu) = 0 in units of L: minimise sum w F^2 / sum w
// |grad F|^2, a generalized eigenproblem M a = lambda N a with M = sum w (phi - mu)(phi - mu)^T
// and N = sum w J^T J (J = d phi / dp), both read off the moments: phi's entries are the
// monomials x^2 y^2 z^2 xy xz yz x y z, and so are, up to a factor, their derivatives. False when
// there is no unique quadric.
ASEE_INSTANCE_INLINE bool fit_implicit_quadric(const QuadricMoments& mo, ImplicitQuadric& q) {
  using V9 = Eigen::Matrix<double, 9, 1>;
  using M9 = Eigen::Matrix<double, 9, 9>;
  static constexpr int e[9][3] = {{2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {1, 1, 0}, {1, 0, 1},
                                  {0, 1, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const double W = mo(0, 0, 0);
  if (!(W > 0.0) || !(mo.L() > 0.0)) return false;
  V9 mu;
  for (int i = 0; i < 9; ++i) mu(i) = mo(e[i][0], e[i][1], e[i][2]) / W;
  M9 M, N;
  for (int i = 0; i < 9; ++i) {
    for (int j = i; j < 9; ++j) {
      M(i, j) = mo(e[i][0] + e[j][0], e[i][1] + e[j][1], e[i][2] + e[j][2]) - W * mu(i) * mu(j);
      double n = 0.0;
      for (int k = 0; k < 3; ++k) {  // d(x^a y^b z^c)/dx_k = e_k x^(e - unit_k)
        if (e[i][k] == 0 || e[j][k] == 0) continue;
        int x[3] = {e[i][0] + e[j][0], e[i][1] + e[j][1], e[i][2] + e[j][2]};
        x[k] -= 2;
        n += e[i][k] * e[j][k] * mo(x[0], x[1], x[2]);
      }
      N(i, j) = n;
      M(j, i) = M(i, j);
      N(j, i) = n;
    }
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
  q.L = mo.L();
  return true;
}

/// The same from the points, in units of sqrt(r2max).
ASEE_INSTANCE_INLINE bool fit_implicit_quadric(const WeightedPoints& fit, double r2max, ImplicitQuadric& q) {
  QuadricMoments mo(std::sqrt(r2max));
  mo.add(fit);
  return fit_implicit_quadric(mo, q);
}

/// The geometric distance |F| / |grad F| with F's sign [m]; NaN where the gradient vanishes.
ASEE_INSTANCE_INLINE double implicit_distance(const ImplicitQuadric& q, const Eigen::Vector3d& p) {
  // F and grad F written out (phi = [x^2 y^2 z^2 xy xz yz x y z]).
  const double x = p.x() / q.L, y = p.y() / q.L, z = p.z() / q.L;
  const Eigen::Matrix<double, 9, 1>& a = q.a;
  const double F = a(0) * x * x + a(1) * y * y + a(2) * z * z + a(3) * x * y + a(4) * x * z + a(5) * y * z +
                   a(6) * x + a(7) * y + a(8) * z - a.dot(q.mu);
  const double gx = 2 * a(0) * x + a(3) * y + a(4) * z + a(6);
  const double gy = 2 * a(1) * y + a(3) * x + a(5) * z + a(7);
  const double gz = 2 * a(2) * z + a(4) * x + a(5) * y + a(8);
  const double G = std::sqrt(gx * gx + gy * gy + gz * gz);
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

#endif  // ASEE_INSTANCE_BODIES

}  // namespace asee::surface_fit
