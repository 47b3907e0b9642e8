// SPDX-License-Identifier: MIT
// Stage h, part 1: local normals by PCA over neighbours (as pcl::NormalEstimation): the normal of
// point i is the eigenvector of the smallest eigenvalue of the covariance of its neighbours
// within `radius` (the point itself included), and its curvature PCL's surface variation
// lambda_0 / (lambda_0 + lambda_1 + lambda_2). Needs >= min_neighbours neighbours and a
// non-collinear neighbourhood, else the point has no normal.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/search/grid_index.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

namespace asee {

/// Running first and second moments of a point set, in double, about a reference point.
struct CovarianceAccumulator {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  double w = 0.0;

  void reset(const Eigen::Vector3f& reference) {
    ref = reference.cast<double>();
    s1.setZero();
    s2.setZero();
    w = 0.0;
  }
  void add(const Eigen::Vector3f& p, double weight = 1.0) {
    const Eigen::Vector3d d = p.cast<double>() - ref;
    s1 += weight * d;
    s2.noalias() += weight * d * d.transpose();
    w += weight;
  }
  Eigen::Vector3d mean() const { return ref + s1 / w; }
  Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d m = s1 / w;
    return s2 / w - m * m.transpose();
  }
};

/// Smallest-eigenvalue eigenvector of a covariance; false when the neighbourhood is collinear
/// (middle eigenvalue below rel_tol times the largest) or not finite. `curvature`, when given,
/// receives lambda_0 / trace (pcl::solvePlaneParameters' definition) [1].
inline bool pca_normal(const Eigen::Matrix3d& cov, Eigen::Vector3d& normal, double rel_tol = 1e-8,
                       double* curvature = nullptr) {
  if (!cov.allFinite()) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev(2) > 0.0) || ev(1) <= rel_tol * ev(2)) return false;
  if (curvature != nullptr) *curvature = std::abs(ev(0)) / ev.sum();  // ev(2) > 0: the sum is > 0
  normal = es.eigenvectors().col(0);
  const double nn = normal.norm();
  if (!(nn > 0.5)) return false;
  normal /= nn;
  return normal.allFinite();
}

class LocalNormals {
 public:
  struct Settings {
    float radius = 0.012f;            ///< neighbourhood radius [m]; this library's choice (3 voxels)
    std::size_t min_neighbours = 5;   ///< fewer neighbours give no normal [points]
  } settings;

  /// Builds the search grid over `points` (finite, in one frame). Call before normal_at().
  Status index(const std::vector<Eigen::Vector3f>& points) {
    if (!(settings.radius > 0.0f) || !std::isfinite(settings.radius)) return Status::kInvalidArgument;
    return grid_.build(points, settings.radius);
  }

  /// Normal at q from the points indexed by the last index(points) call, within radius; false
  /// when there is none, or before any index(). The sign is arbitrary (the caller applies its
  /// sign rule). `curvature`, when given, receives the surface variation [1].
  template <class Points>
  bool normal_at(const Points& points, const Eigen::Vector3f& q, Eigen::Vector3d& normal, double* curvature = nullptr) {
    if (grid_.size() == 0) return false;
    acc_.reset(q);
    std::size_t count = 0;
    grid_.for_each_in_radius(q, settings.radius, [&](std::uint32_t id, float) {
      acc_.add(points[id]);
      ++count;
    });
    if (count < settings.min_neighbours || count < 3) return false;
    return pca_normal(acc_.covariance(), normal, 1e-8, curvature);
  }

  /// Normals for every point (NaN where none), flipped towards `viewpoint` like PCL's.
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals,
                    const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero()) {
    return apply(points, normals, nullptr, viewpoint);
  }

  /// The same, and each point's curvature as pcl::NormalEstimation gives it (NaN where no normal).
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals,
                    std::vector<float>& curvatures, const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero()) {
    return apply(points, normals, &curvatures, viewpoint);
  }

  const GridIndex& grid() const { return grid_; }

 private:
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals,
                    std::vector<float>* curvatures, const Eigen::Vector3f& viewpoint) {
    StageResult r;
    r.points_in = points.size();
    normals.resize(points.size());
    if (curvatures != nullptr) curvatures->resize(points.size());
    const Status s = index(points);
    if (s != Status::kOk) {
      r.status = s;
      return r;
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector3d n;
      double c = 0.0;
      if (!normal_at(points, points[i], n, &c)) {
        normals[i] = Eigen::Vector3f::Constant(nan);
        if (curvatures != nullptr) (*curvatures)[i] = nan;
        continue;
      }
      if (n.dot((viewpoint - points[i]).cast<double>()) < 0.0) n = -n;
      normals[i] = n.cast<float>();
      if (curvatures != nullptr) (*curvatures)[i] = static_cast<float>(c);
      ++r.points_out;
    }
    r.status = r.points_out > 0 ? Status::kOk : Status::kTooFewPoints;
    return r;
  }

  GridIndex grid_;
  CovarianceAccumulator acc_;
};

}  // namespace asee
