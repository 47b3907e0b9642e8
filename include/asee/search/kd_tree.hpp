// SPDX-License-Identifier: MIT
// KdTree3: a small exact nearest-neighbour kd-tree over 3-D points [m], for the Chamfer distance
// (chamfer.hpp). Median split on the widest axis, leaves of up to leaf_size points; build
// O(N log N), query O(log N) expected. Exact: tested against brute force. Distances are in double
// and SQUARED [m^2] where the name says so.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

namespace asee {

class KdTree3 {
 public:
  KdTree3() = default;

  /// Builds over the given points [m] (all finite; callers drop non-finite points first).
  explicit KdTree3(std::vector<Eigen::Vector3d> points, std::size_t leaf_size = 8)
      : leaf_size_(std::max<std::size_t>(1, leaf_size)) {
    const std::size_t n = points.size();
    std::vector<std::size_t> perm(n);
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    if (n > 0) {
      nodes_.reserve(2 * (n / leaf_size_ + 1));
      build(points, perm, 0, n);
    }
    points_.resize(n);
    index_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {  // store in tree order for locality
      points_[i] = points[perm[i]];
      index_[i] = perm[i];
    }
  }

  std::size_t size() const { return points_.size(); }

  /// Nearest point to q: its index in the constructor's vector and the squared distance [m^2].
  /// Returns false (outputs untouched) when the tree is empty.
  bool nearest(const Eigen::Vector3d& q, std::size_t* index, double* dist_sq) const {
    if (points_.empty()) return false;
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_i = 0;
    search(0, q, best, best_i);
    if (index != nullptr) *index = index_[best_i];
    if (dist_sq != nullptr) *dist_sq = best;
    return true;
  }

 private:
  struct Node {
    std::uint32_t begin = 0, end = 0;   // leaf range in tree order
    std::uint32_t left = 0, right = 0;  // children (inner nodes)
    int axis = -1;                      // -1: leaf
    double split = 0.0;                 // left holds coordinates <= split, right >= split [m]
  };

  std::uint32_t build(const std::vector<Eigen::Vector3d>& pts, std::vector<std::size_t>& perm, std::size_t begin,
                      std::size_t end) {
    const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    nodes_[id].begin = static_cast<std::uint32_t>(begin);
    nodes_[id].end = static_cast<std::uint32_t>(end);
    if (end - begin <= leaf_size_) return id;
    Eigen::Vector3d lo = pts[perm[begin]], hi = lo;
    for (std::size_t i = begin + 1; i < end; ++i) {
      lo = lo.cwiseMin(pts[perm[i]]);
      hi = hi.cwiseMax(pts[perm[i]]);
    }
    int axis = 0;
    const Eigen::Vector3d ext = hi - lo;
    ext.maxCoeff(&axis);
    if (!(ext(axis) > 0.0)) return id;  // all points equal: keep as one leaf
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(perm.begin() + static_cast<std::ptrdiff_t>(begin), perm.begin() + static_cast<std::ptrdiff_t>(mid),
                     perm.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](std::size_t a, std::size_t b) { return pts[a](axis) < pts[b](axis); });
    const double split = pts[perm[mid]](axis);
    const std::uint32_t l = build(pts, perm, begin, mid);
    const std::uint32_t r = build(pts, perm, mid, end);
    nodes_[id].axis = axis;
    nodes_[id].split = split;
    nodes_[id].left = l;
    nodes_[id].right = r;
    return id;
  }

  void search(std::uint32_t id, const Eigen::Vector3d& q, double& best, std::size_t& best_i) const {
    const Node& nd = nodes_[id];
    if (nd.axis < 0) {
      for (std::uint32_t i = nd.begin; i < nd.end; ++i) {
        const double d2 = (points_[i] - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          best_i = i;
        }
      }
      return;
    }
    const double diff = q(nd.axis) - nd.split;
    const std::uint32_t near = diff <= 0.0 ? nd.left : nd.right;
    const std::uint32_t far = diff <= 0.0 ? nd.right : nd.left;
    search(near, q, best, best_i);
    if (diff * diff < best) search(far, q, best, best_i);
  }

  std::size_t leaf_size_ = 8;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3d> points_;  // tree order
  std::vector<std::size_t> index_;       // tree order -> constructor index
};

}  // namespace asee
