// SPDX-License-Identifier: MIT
// Moore-Penrose pseudoinverse of a wide Jacobian (paper eq. (5): q_dot = J^+ V) and damped
// least squares near singularities. Fixed-size only: no heap allocation.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "asee/core/status.hpp"

namespace asee {

namespace detail {
/// Inverse of a lower-triangular R x R matrix with positive diagonal, by forward substitution
/// (plain loops on fixed-size storage: no heap, no blocked kernels).
template <class Scalar, int R>
Eigen::Matrix<Scalar, R, R> lower_triangular_inverse(const Eigen::Matrix<Scalar, R, R>& L) {
  Eigen::Matrix<Scalar, R, R> X = Eigen::Matrix<Scalar, R, R>::Zero();
  for (int j = 0; j < R; ++j) {
    X(j, j) = Scalar(1) / L(j, j);
    for (int i = j + 1; i < R; ++i) {
      Scalar acc = 0;
      for (int k = j; k < i; ++k) acc += L(i, k) * X(k, j);
      X(i, j) = -acc / L(i, i);
    }
  }
  return X;
}
}  // namespace detail

/// Settings of the damped pseudoinverse. Library choices.
struct PseudoinverseSettings {
  /// Damping region: DLS is active when the smallest singular value sigma_min < this [-]
  /// (Jacobian in m/rad and rad/rad). Library choice.
  double singular_threshold = 0.04;
  /// Maximum damping lambda_max [-], reached at sigma_min = 0. Library choice.
  double max_damping = 0.04;
};

/// For eq. (5) the rows of J and the twist V in q_dot = J^+ V are linear first, [v; omega].
///
/// Exact Moore-Penrose pseudoinverse of a wide R x C matrix (R <= C) via J^+ = J^T (J J^T)^+,
/// with (J J^T)^+ from the symmetric eigen-decomposition of the R x R matrix J J^T; singular
/// values below rank_tolerance * sigma_max are dropped, so it is also exact for rank-deficient
/// J. rank_tolerance <= 0 (default) means 10 sqrt(machine epsilon): the eigenvalues of J J^T
/// carry an absolute rounding error of a few eps * sigma_max^2, so a smaller cut would keep noise.
/// Returns kNonFiniteInput (jp = 0) if J is not finite, kDegenerate (jp = 0) if J = 0.
template <class Scalar, int R, int C>
Status pseudoinverse(const Eigen::Matrix<Scalar, R, C>& J, Eigen::Matrix<Scalar, C, R>& jp,
                     Scalar rank_tolerance = Scalar(0)) {
  static_assert(R <= C, "pseudoinverse: wide matrices only (R <= C)");
  jp.setZero();
  if (!J.allFinite()) return Status::kNonFiniteInput;
  const Eigen::Matrix<Scalar, R, R> A = J.lazyProduct(J.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, R, R>> es(A);
  if (es.info() != Eigen::Success) return Status::kDegenerate;
  const auto& ev = es.eigenvalues();  // ascending
  const Scalar lmax = ev(R - 1);
  if (!(lmax > Scalar(0))) return Status::kDegenerate;
  if (!(rank_tolerance > Scalar(0))) {
    using std::sqrt;
    rank_tolerance = Scalar(10) * sqrt(Eigen::NumTraits<Scalar>::epsilon());
  }
  const Scalar cut = rank_tolerance * rank_tolerance * lmax;
  Eigen::Matrix<Scalar, R, 1> inv;
  for (int i = 0; i < R; ++i) inv(i) = ev(i) > cut ? Scalar(1) / ev(i) : Scalar(0);
  jp = J.transpose() * (es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose());
  return Status::kOk;
}

/// Damped least-squares inverse J^# = J^T (J J^T + lambda^2 I)^-1 (eq. (5) near singularities;
/// rows of J and twists linear first, [v; omega]).
/// lambda from the smallest singular value sigma_min = sqrt(lambda_min(J J^T)):
///   lambda^2 = 0                                          if sigma_min >= eps
///   lambda^2 = (1 - (sigma_min/eps)^2) lambda_max^2        otherwise
/// (Maciejewski & Klein / Nakamura), eps = singular_threshold, lambda_max = max_damping, so
/// J^# is the exact Moore-Penrose inverse J^T (J J^T)^-1 away from singularities and varies
/// continuously. Returns kOk (exact), kNearSingular (damped; jp valid), kNonFiniteInput /
/// kDegenerate / kInvalidArgument (jp = 0). `sigma_min` (optional) receives sigma_min when the
/// damping test needs it (computed from eig(J J^T), resolved to about sqrt(machine eps) *
/// sigma_max); when a cheap Cholesky bound already shows sigma_min >= eps it receives that
/// lower bound sqrt(1 / trace((J J^T)^-1)) instead (>= eps, and >= sigma_min / sqrt(R)).
template <class Scalar, int R, int C>
Status damped_pseudoinverse(const Eigen::Matrix<Scalar, R, C>& J, Eigen::Matrix<Scalar, C, R>& jp,
                            const PseudoinverseSettings& s = {}, Scalar* sigma_min = nullptr) {
  static_assert(R <= C, "damped_pseudoinverse: wide matrices only (R <= C)");
  using std::isfinite;
  using std::sqrt;
  jp.setZero();
  if (sigma_min) *sigma_min = 0;
  const Scalar eps = Scalar(s.singular_threshold), lam_max = Scalar(s.max_damping);
  if (!(isfinite(eps) && isfinite(lam_max)) || eps < 0 || lam_max < 0) return Status::kInvalidArgument;
  if (!J.allFinite()) return Status::kNonFiniteInput;
  const Eigen::Matrix<Scalar, R, R> A = J.lazyProduct(J.transpose());
  // Fast path (no eigen-solve): 1 / trace(A^-1) <= lambda_min(A) <= R / trace(A^-1), and
  // trace(A^-1) = ||L^-1||_F^2 from the Cholesky factor A = L L^T. When the lower bound
  // already clears eps^2, no damping is needed and J^# = J^T A^-1 exactly.
  // J^T A^-1 = (L^-1 J)^T L^-1.
  {
    const Eigen::LLT<Eigen::Matrix<Scalar, R, R>> llt0(A);
    if (llt0.info() == Eigen::Success) {
      const Eigen::Matrix<Scalar, R, R> Linv =
          detail::lower_triangular_inverse<Scalar, R>(Eigen::Matrix<Scalar, R, R>(llt0.matrixL()));
      const Scalar tr = Linv.squaredNorm();
      if (isfinite(tr) && tr > Scalar(0) && Scalar(1) / tr >= eps * eps) {
        const Eigen::Matrix<Scalar, R, C> M = Linv.lazyProduct(J);
        jp = M.transpose().lazyProduct(Linv);
        if (jp.allFinite()) {
          if (sigma_min) *sigma_min = sqrt(Scalar(1) / tr);
          return Status::kOk;
        }
        jp.setZero();
      }
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, R, R>> es(A, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return Status::kDegenerate;
  const Scalar lmin = es.eigenvalues()(0) > Scalar(0) ? es.eigenvalues()(0) : Scalar(0);
  const Scalar smin = sqrt(lmin);
  if (sigma_min) *sigma_min = smin;
  Scalar lambda2 = 0;
  if (smin < eps) {
    const Scalar r = smin / eps;
    lambda2 = (Scalar(1) - r * r) * lam_max * lam_max;
  }
  if (!(lmin + lambda2 > Scalar(0))) return Status::kDegenerate;  // singular and no damping
  Eigen::Matrix<Scalar, R, R> Ad = A;
  Ad.diagonal().array() += lambda2;
  const Eigen::LLT<Eigen::Matrix<Scalar, R, R>> llt(Ad);
  if (llt.info() != Eigen::Success) return Status::kDegenerate;
  // jp = J^T Ad^-1 = (L^-1 J)^T L^-1
  const Eigen::Matrix<Scalar, R, R> Linv =
      detail::lower_triangular_inverse<Scalar, R>(Eigen::Matrix<Scalar, R, R>(llt.matrixL()));
  const Eigen::Matrix<Scalar, R, C> M = Linv.lazyProduct(J);
  jp = M.transpose().lazyProduct(Linv);
  if (!jp.allFinite()) {
    jp.setZero();
    return Status::kDegenerate;
  }
  return lambda2 > Scalar(0) ? Status::kNearSingular : Status::kOk;
}

}  // namespace asee
