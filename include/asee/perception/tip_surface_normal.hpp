// SPDX-License-Identifier: MIT
// Beyond the paper: the normal of the skin where the probe axis meets it, for narrow and curved
// anatomy. The paper's 10 x 10 cm average (roi_normal.hpp) is biased where the body is narrower
// than the ROI (a forearm: the table shows through) or strongly curved (off the arm's ridge).
// This estimator
//   1. seeds on the surface the probe touches: the point nearest the probe along +z (smallest
//      z_probe) among those within seed_radius of the probe axis, or, when none is (flat on
//      the skin, the probe's own footprint hides and the probe exclusion removes what lies
//      under it, and a sparse frame may leave nothing in the thin strip beside it), among
//      those within seed_fallback_radius,
//   2. grows the connected surface from the seed (neighbours within connect_radius, so a depth
//      step such as arm -> table ends the region), restricted to the ROI,
//   3. fits z = a + b x + c y + d x^2 + e x y + f y^2 in the probe frame by weighted least
//      squares (Gaussian weights of width fit_sigma, points within fit_radius of the axis),
//   4. evaluates the normal at the tip's x-y: n = normalize(-b, -c, 1), so z >= 0 as eq. (1),
//   5. also fits an implicit quadric (Taubin), exact for planes, cylinders and ellipsoids, and
//      keeps its normal where the probe axis meets it when it fits the points better.
// It falls back to a plane (a + b x + c y) when the quadric is ill-conditioned.
#pragma once

#include "asee/perception/normal_estimate.hpp"
#include "asee/perception/roi_normal.hpp"
#include "asee/search/grid_index.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <limits>

namespace asee {

class TipSurfaceNormal {
 public:
  struct Settings {
    Eigen::Isometry3f cam1_T_probe = Eigen::Isometry3f::Identity();  ///< probe tip in cam1 [m]
    RoiSettings roi;                  ///< search region (min_points applies to the fit here)
    float seed_radius = 0.02f;        ///< seeds within this distance of the probe axis [m]
    float seed_fallback_radius = 0.03f;  ///< ... or within this one when none is [m]
    float connect_radius = 0.009f;    ///< region-growing neighbour distance [m] (>= 2 voxels)
    float fit_radius = 0.045f;        ///< points within this distance of the axis are fitted [m]
    float fit_sigma = 0.0225f;        ///< Gaussian weight width over the distance to the axis [m]
    std::size_t min_fit_points = 30;  ///< fewer fitted points give kTooFewPoints [points]
  } settings;

  NormalEstimate apply(const std::vector<Eigen::Vector3f>& cloud_cam1) {
    NormalEstimate est;
    const Settings& s = settings;
    if (!s.roi.valid() || !s.cam1_T_probe.matrix().allFinite() || !(s.connect_radius > 0.0f) ||
        !(s.fit_radius > 0.0f) || !(s.fit_sigma > 0.0f) || !(s.seed_radius > 0.0f) ||
        !(s.seed_fallback_radius >= 0.0f)) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    if (cloud_cam1.empty()) {
      est.status = Status::kEmptyInput;
      return est;
    }
    const Eigen::Isometry3f probe_T_cam1 = s.cam1_T_probe.inverse();
    // The ROI's points in the probe frame: the region grows inside the ROI only, so the search
    // grid holds just these (a tenth of the cloud), not the whole cloud.
    roi_pts_.clear();
    roi_idx_.clear();
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::size_t seed = kNone, wide_seed = kNone;  // indices into roi_pts_
    float seed_z = std::numeric_limits<float>::infinity(), wide_z = seed_z;
    const float wide_radius = std::max(s.seed_radius, s.seed_fallback_radius);
    for (std::size_t i = 0; i < cloud_cam1.size(); ++i) {
      if (!cloud_cam1[i].allFinite()) {
        est.status = Status::kNonFiniteInput;
        return est;
      }
      const Eigen::Vector3f q = probe_T_cam1 * cloud_cam1[i];
      if (!s.roi.contains(q)) continue;
      const float r2 = q.head<2>().squaredNorm();
      if (r2 <= s.seed_radius * s.seed_radius && q.z() < seed_z) {
        seed_z = q.z();
        seed = roi_pts_.size();
      }
      if (r2 <= wide_radius * wide_radius && q.z() < wide_z) {
        wide_z = q.z();
        wide_seed = roi_pts_.size();
      }
      roi_pts_.push_back(q);
      roi_idx_.push_back(static_cast<std::uint32_t>(i));
    }
    est.points_in_roi = roi_pts_.size();
    if (est.points_in_roi == 0) {
      est.status = Status::kEmptyRoi;
      return est;
    }
    if (seed == kNone) seed = wide_seed;
    if (seed == kNone) {
      est.status = Status::kTooFewPoints;  // nothing near the probe axis
      return est;
    }
    // Region growing over the connected surface (breadth first, each point visited once).
    const Status gs = grid_.build(roi_pts_, s.connect_radius);
    if (gs != Status::kOk) {
      est.status = gs;
      return est;
    }
    grow_region(static_cast<std::uint32_t>(seed), s.connect_radius);
    queue_.clear();
    for (std::uint32_t j : local_) queue_.push_back(roi_idx_[j]);
    // Weighted least squares of the height field over the region near the axis.
    const double r2max = static_cast<double>(s.fit_radius) * s.fit_radius;
    const double inv2s2 = 1.0 / (2.0 * static_cast<double>(s.fit_sigma) * s.fit_sigma);
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    fit_.clear();  // the region's points near the axis, with their weights: every fit below uses them
    for (std::uint32_t j : local_) {
      const Eigen::Vector3d q = roi_pts_[j].cast<double>();
      const double r2 = q.x() * q.x() + q.y() * q.y();
      if (r2 <= r2max) fit_.push_back(Eigen::Vector4d(q.x(), q.y(), q.z(), std::exp(-r2 * inv2s2)));
    }
    const std::size_t used = fit_.size();
    for (const Eigen::Vector4d& f : fit_) {
      const Eigen::Vector3d q = f.head<3>();
      const double w = f.w();
      Eigen::Matrix<double, 6, 1> phi;
      phi << 1.0, q.x(), q.y(), q.x() * q.x(), q.x() * q.y(), q.y() * q.y();
      A.noalias() += w * phi * phi.transpose();
      rhs.noalias() += w * q.z() * phi;
    }
    est.points_used = used;
    if (used < s.min_fit_points) {
      est.status = Status::kTooFewPoints;
      return est;
    }
    double gx = 0.0, gy = 0.0;
    if (!solve_gradient(A, rhs, gx, gy)) {
      est.status = Status::kDegenerate;
      return est;
    }
    Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1.0).normalized();  // height field; z > 0: eq. (1)
    // An implicit quadric (Taubin fit) is exact for planes, cylinders and ellipsoids, where the
    // height field is not (a forearm's flanks are steep); take whichever fits the points better.
    const double rms_height = height_field_rms();
    Eigen::Vector3d n_implicit;
    double rms_implicit = 0.0;
    // It must fit clearly better (its 9 parameters absorb some noise, and on a plane it is
    // degenerate), so a margin keeps the height field where both explain the points.
    if (implicit_quadric_normal(r2max, coef_(0), n_implicit, rms_implicit) &&
        rms_implicit < kImplicitMargin * rms_height) {
      n = n_implicit;
    }
    // Spread: how much the local normals of the surface turn over the points used.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector4d& f : fit_) {
      const Eigen::Vector3d q = f.head<3>();
      sum += Eigen::Vector3d(-(coef_(1) + 2 * coef_(3) * q.x() + coef_(4) * q.y()),
                             -(coef_(2) + coef_(4) * q.x() + 2 * coef_(5) * q.y()), 1.0)
                 .normalized();
    }
    est.spread_deg = static_cast<float>(std::acos(std::min(1.0, sum.norm() / static_cast<double>(used))) *
                                        kDegPerRad<double>);
    if (!n.allFinite()) {
      est.status = Status::kDegenerate;
      return est;
    }
    est.normal_probe = n.cast<float>();
    est.normal_cam1 = s.cam1_T_probe.linear() * est.normal_probe;
    est.status = Status::kOk;
    return est;
  }

  /// Indices (into the last input) of the grown surface region.
  const std::vector<std::uint32_t>& region() const { return queue_; }

 private:
  // Breadth-first growth from `seed` over neighbours within r [m] into local_ (ROI indices, in
  // the order found). Branch-free: whether a candidate is near and new follows no pattern the
  // CPU could predict, so each candidate is written and the region's length advances by 0 or 1.
  void grow_region(std::uint32_t seed, float r) {
    const std::size_t n = roi_pts_.size();
    in_region_.assign(n, 0);
    local_.resize(n + 1);  // each point enters once; the extra slot takes the last unused write
    local_[0] = seed;
    in_region_[seed] = 1;
    std::size_t len = 1;
    const float r2 = r * r;
    const float *X = grid_.xs(), *Y = grid_.ys(), *Z = grid_.zs();
    const std::uint32_t* id = grid_.ids();
    std::uint8_t* in = in_region_.data();
    std::uint32_t* out = local_.data();
    for (std::size_t head = 0; head < len; ++head) {
      const Eigen::Vector3f p = roi_pts_[out[head]];
      const Eigen::Vector3i c0 = grid_.cell_coords(p - Eigen::Vector3f::Constant(r));
      const Eigen::Vector3i c1 = grid_.cell_coords(p + Eigen::Vector3f::Constant(r));
      grid_.for_each_run(c0, c1, [&](std::uint32_t b, std::uint32_t e) {
        for (std::uint32_t j = b; j < e; ++j) {
          const float ex = X[j] - p.x(), ey = Y[j] - p.y(), ez = Z[j] - p.z();
          const std::uint8_t near = ex * ex + ey * ey + ez * ez <= r2;
          const std::uint32_t k = id[j];
          const std::uint8_t fresh = near & static_cast<std::uint8_t>(in[k] ^ 1u);
          in[k] |= near;
          out[len] = k;
          len += fresh;
        }
      });
    }
    local_.resize(len);
  }

  // Weighted RMS of the height field's vertical residual scaled to a distance [m].
  double height_field_rms() const {
    double num = 0.0, den = 0.0;
    for (const Eigen::Vector4d& pt : fit_) {
      const Eigen::Vector3d q = pt.head<3>();
      const double w = pt.w();
      const double f = coef_(0) + coef_(1) * q.x() + coef_(2) * q.y() + coef_(3) * q.x() * q.x() +
                       coef_(4) * q.x() * q.y() + coef_(5) * q.y() * q.y();
      const double fx = coef_(1) + 2 * coef_(3) * q.x() + coef_(4) * q.y();
      const double fy = coef_(2) + coef_(4) * q.x() + 2 * coef_(5) * q.y();
      const double e = (q.z() - f) / std::sqrt(1.0 + fx * fx + fy * fy);
      num += w * e * e;
      den += w;
    }
    return den > 0.0 ? std::sqrt(num / den) : std::numeric_limits<double>::infinity();
  }

  // Taubin's fit of F(p) = a . (phi(p) - mu) = 0, phi = [x^2 y^2 z^2 xy xz yz x y z] in units of
  // fit_radius: minimise sum w F^2 / sum w |grad F|^2 (a generalized eigenproblem). The normal is
  // grad F where the probe axis meets the surface (the root of F(0, 0, z) nearest z_guess).
  bool implicit_quadric_normal(double r2max, double z_guess, Eigen::Vector3d& n, double& rms) const {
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
    for (const Eigen::Vector4d& f : fit_) {
      const Eigen::Vector3d q = f.head<3>();
      const double w = f.w();
      mu += w * phi(q / L);
      wsum += w;
    }
    if (!(wsum > 0.0)) return false;
    mu /= wsum;
    M9 M = M9::Zero(), N = M9::Zero();
    for (const Eigen::Vector4d& f : fit_) {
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
    for (const Eigen::Vector4d& f : fit_) {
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

  // Gradient of the fitted height field at the tip (x = y = 0); plane fallback if needed.
  bool solve_gradient(const Eigen::Matrix<double, 6, 6>& A, const Eigen::Matrix<double, 6, 1>& rhs, double& gx,
                      double& gy) {
    // Scale columns so the Gram matrix is well conditioned ([m] vs [m^2] terms).
    const Eigen::Matrix<double, 6, 1> d = A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::Matrix<double, 6, 6> As = d.asDiagonal() * A * d.asDiagonal();
    Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(As);
    const Eigen::Matrix<double, 6, 1> D = ldlt.vectorD().cwiseAbs();
    if (ldlt.info() == Eigen::Success && D.minCoeff() > 1e-9 * D.maxCoeff()) {
      coef_ = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
      if (coef_.allFinite()) {
        gx = coef_(1);
        gy = coef_(2);
        return true;
      }
    }
    const Eigen::Matrix3d P = As.topLeftCorner<3, 3>();
    Eigen::LDLT<Eigen::Matrix3d> l3(P);
    const Eigen::Vector3d D3 = l3.vectorD().cwiseAbs();
    if (l3.info() != Eigen::Success || !(D3.minCoeff() > 1e-9 * D3.maxCoeff())) return false;
    const Eigen::Vector3d c3 = d.head<3>().asDiagonal() * l3.solve(d.head<3>().asDiagonal() * rhs.head<3>());
    coef_.setZero();
    coef_.head<3>() = c3;
    gx = c3(1);
    gy = c3(2);
    return c3.allFinite();
  }

  static constexpr double kImplicitMargin = 0.7;
  static constexpr double kEigenGap = 10.0;
  std::vector<Eigen::Vector3f> roi_pts_;  // the ROI's points in the probe frame [m]
  std::vector<std::uint8_t> in_region_;
  std::vector<std::uint32_t> roi_idx_, local_, queue_;  // ROI -> cloud index; region (ROI, cloud indices)
  std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> fit_;  ///< x, y, z [m], weight
  GridIndex grid_;
  Eigen::Matrix<double, 6, 1> coef_ = Eigen::Matrix<double, 6, 1>::Zero();
};

}  // namespace asee
