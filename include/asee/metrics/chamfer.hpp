// SPDX-License-Identifier: MIT
// Chamfer distance between two point clouds (the paper's expt. A3: fused A-SEE2.0 cloud vs. the
// scanned phantom surface, its ref. [25]).
//
// Definition used here (symmetric mean of nearest-neighbour distances, UNSQUARED Euclidean, MEAN
// not sum):
//   CD(A, B) = 1/2 * ( mean_{a in A} min_{b in B} |a - b|  +  mean_{b in B} min_{a in A} |b - a| )  [m]
// The two one-sided means are reported too. With ChamferSettings::squared = true every |.| is
// replaced by |.|^2 and the results are in [m^2].
// Any cloud type with asee::traits::Traits works (see points/traits.hpp); non-finite points (e.g.
// invalid organized pixels) are skipped. Nearest neighbours are exact (KdTree3, O(N log N)).
#pragma once

#include "asee/core/status.hpp"
#include "asee/search/kd_tree.hpp"
#include "asee/points/traits.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <vector>

namespace asee {

struct ChamferSettings {
  bool squared = false;  ///< false: |a - b| [m] (the definition above); true: |a - b|^2 [m^2]
};

/// Result of chamfer_distance(). Use the numbers only when status == kOk.
struct ChamferResult {
  Status status = Status::kNotInitialized;
  double distance = 0.0;   ///< CD(A, B) = (mean_a_to_b + mean_b_to_a) / 2 [m] ([m^2] if squared)
  double mean_a_to_b = 0.0;  ///< mean over finite a of min_b |a - b| [m] ([m^2] if squared)
  double mean_b_to_a = 0.0;  ///< mean over finite b of min_a |b - a| [m] ([m^2] if squared)
  std::size_t count_a = 0;   ///< finite points of A used
  std::size_t count_b = 0;   ///< finite points of B used
};

/// The finite points of any cloud as doubles [m].
template <class Cloud>
std::vector<Eigen::Vector3d> finite_points_d(const Cloud& cloud) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t n = cloud_size(cloud);
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p = cloud_point(cloud, i);
    if (is_finite_point(p)) out.push_back(p.cast<double>());
  }
  return out;
}

/// Mean over the query points of the distance to their nearest neighbour in the tree [m]
/// (squared: [m^2]). Returns 0 for no queries or an empty tree; callers check both.
inline double mean_nearest_distance(const std::vector<Eigen::Vector3d>& queries, const KdTree3& tree,
                                    bool squared = false) {
  if (queries.empty() || tree.size() == 0) return 0.0;
  double sum = 0.0;
  for (const Eigen::Vector3d& q : queries) {
    double d2 = 0.0;
    tree.nearest(q, nullptr, &d2);
    sum += squared ? d2 : std::sqrt(d2);
  }
  return sum / static_cast<double>(queries.size());
}

/// Chamfer distance CD(A, B) as defined at the top of this file [m] (or [m^2] if squared).
/// Symmetric in A and B. Status kEmptyInput when A or B has no finite point.
template <class CloudA, class CloudB>
ChamferResult chamfer_distance(const CloudA& a, const CloudB& b, const ChamferSettings& settings = {}) {
  ChamferResult r;
  std::vector<Eigen::Vector3d> pa = finite_points_d(a);
  std::vector<Eigen::Vector3d> pb = finite_points_d(b);
  r.count_a = pa.size();
  r.count_b = pb.size();
  if (pa.empty() || pb.empty()) {
    r.status = Status::kEmptyInput;
    return r;
  }
  const KdTree3 tree_b(pb);
  r.mean_a_to_b = mean_nearest_distance(pa, tree_b, settings.squared);
  const KdTree3 tree_a(std::move(pa));
  r.mean_b_to_a = mean_nearest_distance(pb, tree_a, settings.squared);
  r.distance = 0.5 * (r.mean_a_to_b + r.mean_b_to_a);
  r.status = Status::kOk;
  return r;
}

}  // namespace asee
