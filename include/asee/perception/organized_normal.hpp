// SPDX-License-Identifier: MIT
// Stage h, organized fast path: the same ROI average (eq. 1) with local normals from image-space
// neighbours of organized clouds: n = (p(u+s,v) - p(u-s,v)) x (p(u,v+s) - p(u,v-s)), skipping
// pixels whose neighbours are missing or jump in depth (edges, flying pixels) and pixels inside
// the probe exclusion box. Same output contract as RoiNormal.
#pragma once

#include "asee/perception/normal_estimate.hpp"
#include "asee/perception/probe_exclusion.hpp"
#include "asee/perception/roi_normal.hpp"
#include "asee/points/traits.hpp"

namespace asee {

class OrganizedRoiNormal {
 public:
  struct Settings {
    RoiSettings roi;
    int step = 3;                ///< neighbour offset s [px]
    int stride = 2;              ///< pixel subsampling of the ROI scan [px]
    float max_depth_jump = 0.006f;  ///< largest |z| difference across one step [m]
    /// Probe exclusion box in the probe frame [m] (stage e): pixels of the probe are skipped.
    Eigen::Vector3f box_min_probe = ProbeExclusion::Settings{}.box_min_probe;
    Eigen::Vector3f box_max_probe = ProbeExclusion::Settings{}.box_max_probe;
  } settings;

  /// Either cloud may be empty (a dropped camera). Clouds must be organized. The rig's
  /// transforms [m]: cam1_T_cam2 maps points from cam2 into cam1, cam1_T_probe from the probe.
  template <class Cloud1, class Cloud2>
  NormalEstimate apply(const Cloud1& cam1, const Cloud2& cam2, const Eigen::Isometry3f& cam1_T_cam2,
                       const Eigen::Isometry3f& cam1_T_probe) {
    NormalEstimate est;
    if (!settings.roi.valid() || settings.step < 1 || settings.stride < 1 || !cam1_T_probe.matrix().allFinite() ||
        !cam1_T_cam2.matrix().allFinite()) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    const bool has1 = cloud_size(cam1) > 0, has2 = cloud_size(cam2) > 0;
    if ((has1 && !is_organized(cam1)) || (has2 && !is_organized(cam2))) {
      est.status = Status::kInvalidArgument;
      return est;
    }
    if (!has1 && !has2) {
      est.status = Status::kEmptyInput;
      return est;
    }
    avg_.reset();
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    if (has1) accumulate(cam1, probe_T_cam1, est);
    if (has2) accumulate(cam2, probe_T_cam1 * cam1_T_cam2, est);
    avg_.finish(settings.roi.min_points, cam1_T_probe.linear(), est);
    return est;
  }

 private:
  template <class Cloud>
  void accumulate(const Cloud& cloud, const Eigen::Isometry3f& probe_T_cam, NormalEstimate& est) {
    const int w = static_cast<int>(cloud_width(cloud)), h = static_cast<int>(cloud_height(cloud));
    const int s = settings.step;
    const Eigen::Matrix3d R = probe_T_cam.linear().cast<double>();
    auto at = [&](int u, int v) { return cloud_point(cloud, static_cast<std::size_t>(v) * w + u); };
    for (int v = s; v < h - s; v += settings.stride) {
      for (int u = s; u < w - s; u += settings.stride) {
        const Eigen::Vector3f p = at(u, v);
        if (!p.allFinite()) continue;
        const Eigen::Vector3f q = probe_T_cam * p;
        if (!settings.roi.contains(q)) continue;
        if ((q.array() >= settings.box_min_probe.array()).all() && (q.array() <= settings.box_max_probe.array()).all())
          continue;  // the probe itself (stage e)
        ++est.points_in_roi;
        const Eigen::Vector3f l = at(u - s, v), r = at(u + s, v), t = at(u, v - s), b = at(u, v + s);
        if (!(l.allFinite() && r.allFinite() && t.allFinite() && b.allFinite())) continue;
        const float j = settings.max_depth_jump;
        if (std::fabs(l.z() - p.z()) > j || std::fabs(r.z() - p.z()) > j || std::fabs(t.z() - p.z()) > j ||
            std::fabs(b.z() - p.z()) > j)
          continue;
        const Eigen::Vector3d n = (r - l).cast<double>().cross((b - t).cast<double>());
        const double nn = n.norm();
        if (!(nn > 0.0) || !std::isfinite(nn)) continue;
        avg_.add(R * (n / nn));
      }
    }
  }

  NormalAverager avg_;
};

}  // namespace asee
