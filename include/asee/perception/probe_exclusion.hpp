// SPDX-License-Identifier: MIT
// Stage e: probe exclusion (the paper, Sec. II-C: "the points corresponding to the US probe were
// box-cropped"). Removes the points inside an oriented box given in the probe frame, as
// pcl::CropBox with setNegative(true) does (bounds inclusive). Optionally (the pipeline's ROI
// pre-crop) also the points outside a prism |x| <= keep.x(), |y| <= keep.y() of the probe frame,
// in the same pass. The kernels and their plain reference: detail/probe_exclusion_kernels.hpp.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/perception/detail/probe_exclusion_kernels.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

#include <limits>
#include <string>

namespace asee {

class ProbeExclusion {
 public:
  struct Settings {
    /// Box corners in the probe frame [m]. The default covers a C1-6-sized probe head (6 x 2 cm
    /// face) with a 5 mm margin, from 1 mm beyond the tip face back to 25 cm behind it (z points
    /// into the body, so the probe is at z <= 0).
    Eigen::Vector3f box_min_probe = Eigen::Vector3f(-0.035f, -0.015f, -0.25f);
    Eigen::Vector3f box_max_probe = Eigen::Vector3f(0.035f, 0.015f, 0.001f);
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"probe_exclusion/box_min_probe", "box-min", "m",
                  "probe exclusion: box corner in the probe frame (a C1-6-sized head with a 5 mm margin)",
                  Range::closed(-1, 1)},
      self.settings.box_min_probe);
    f(SettingInfo{"probe_exclusion/box_max_probe", "box-max", "m", "probe exclusion: the opposite corner",
                  Range::closed(-1, 1)},
      self.settings.box_max_probe);
  }
  /// The rule between its settings: "" when it holds.
  std::string check_settings() const {
    return (settings.box_min_probe.array() <= settings.box_max_probe.array()).all()
               ? std::string()
               : "probe_exclusion/box_min_probe must not exceed box_max_probe in any axis";
  }

  /// No prism: every point outside the box is kept.
  static Eigen::Vector2f keep_all() { return Eigen::Vector2f::Constant(std::numeric_limits<float>::infinity()); }

  /// Filters cloud_cam1 in place (order kept, camera tags kept in step): removes the box and
  /// whatever lies outside the prism of half extents keep_half_xy_probe [m] (>= 0, may be inf).
  /// cam1_T_probe maps points from the probe (tip) frame into cam1 [m] (the rig's).
  StageResult apply(FusedCloud& cloud_cam1, const Eigen::Isometry3f& cam1_T_probe,
                    const Eigen::Vector2f& keep_half_xy_probe = keep_all()) const {
    StageResult r;
    r.points_in = cloud_cam1.size();
    if (!cam1_T_probe.matrix().allFinite() ||
        !(settings.box_min_probe.array() <= settings.box_max_probe.array()).all() ||
        !(keep_half_xy_probe.array() >= 0.0f).all()) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const Eigen::Isometry3f probe_T_cam1 = cam1_T_probe.inverse();
    const Eigen::Matrix3f R = probe_T_cam1.linear();
    const Eigen::Vector3f t = probe_T_cam1.translation();
    const Eigen::Array3f lo = settings.box_min_probe.array(), hi = settings.box_max_probe.array();
    const detail::ProbeCrop box{R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2),
                                t.x(),   t.y(),   t.z(),   lo.x(),  lo.y(),  lo.z(),  hi.x(),  hi.y(),  hi.z(),
                                keep_half_xy_probe.x(), keep_half_xy_probe.y()};
    const std::size_t m =
        detail::probe_exclusion(box, cloud_cam1.points.data(), cloud_cam1.camera.data(), cloud_cam1.size());
    cloud_cam1.points.resize(m);
    cloud_cam1.camera.resize(m);
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }

  /// True when p_cam1 lies inside the exclusion box.
  bool inside(const Eigen::Vector3f& p_cam1, const Eigen::Isometry3f& cam1_T_probe) const {
    const Eigen::Array3f q = (cam1_T_probe.inverse() * p_cam1).array();
    return (q >= settings.box_min_probe.array()).all() && (q <= settings.box_max_probe.array()).all();
  }
};

}  // namespace asee
