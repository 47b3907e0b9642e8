// SPDX-License-Identifier: MIT
// Stage e: probe exclusion (the paper, Sec. II-C: "the points corresponding to the US probe were
// box-cropped"). Removes the points inside an oriented box given in the probe frame, as
// pcl::CropBox with setNegative(true) does (bounds inclusive).
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

namespace asee {

class ProbeExclusion {
 public:
  struct Settings {
    /// Maps points from the probe (tip) frame into cam1 [m] (rig.json's cam1_T_probe).
    Eigen::Isometry3f cam1_T_probe = Eigen::Isometry3f::Identity();
    /// Box corners in the probe frame [m]. The default covers a C1-6-sized probe head (6 x 2 cm
    /// face) with a 5 mm margin, from 1 mm beyond the tip face back to 25 cm behind it (z points
    /// into the body, so the probe is at z <= 0).
    Eigen::Vector3f box_min_probe = Eigen::Vector3f(-0.035f, -0.015f, -0.25f);
    Eigen::Vector3f box_max_probe = Eigen::Vector3f(0.035f, 0.015f, 0.001f);
  } settings;

  /// Filters cloud_cam1 in place (order kept, camera tags kept in step).
  StageResult apply(FusedCloud& cloud_cam1) const {
    StageResult r;
    r.points_in = cloud_cam1.size();
    if (!settings.cam1_T_probe.matrix().allFinite() ||
        !(settings.box_min_probe.array() <= settings.box_max_probe.array()).all()) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const Eigen::Isometry3f probe_T_cam1 = settings.cam1_T_probe.inverse();
    const Eigen::Matrix3f R = probe_T_cam1.linear();
    const Eigen::Vector3f t = probe_T_cam1.translation();
    const Eigen::Array3f lo = settings.box_min_probe.array(), hi = settings.box_max_probe.array();
    std::size_t m = 0;
    for (std::size_t i = 0; i < cloud_cam1.size(); ++i) {
      const Eigen::Array3f q = (R * cloud_cam1.points[i] + t).array();
      const bool inside = (q >= lo).all() && (q <= hi).all();
      cloud_cam1.points[m] = cloud_cam1.points[i];
      cloud_cam1.camera[m] = cloud_cam1.camera[i];
      m += !inside;
    }
    cloud_cam1.points.resize(m);
    cloud_cam1.camera.resize(m);
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }

  /// True when p_cam1 lies inside the exclusion box.
  bool inside(const Eigen::Vector3f& p_cam1) const {
    const Eigen::Array3f q = (settings.cam1_T_probe.inverse() * p_cam1).array();
    return (q >= settings.box_min_probe.array()).all() && (q <= settings.box_max_probe.array()).all();
  }
};

}  // namespace asee
