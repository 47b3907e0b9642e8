// SPDX-License-Identifier: MIT
// Stage e: probe exclusion (the paper, Sec. II-C: "the points corresponding to the US probe were
// box-cropped"). Removes the points inside an oriented box given in the probe frame, as
// pcl::CropBox with setNegative(true) does (bounds inclusive). Optionally (the pipeline's ROI
// pre-crop) also the points outside a prism |x| <= keep.x(), |y| <= keep.y() of the probe frame,
// in the same pass.
#pragma once

#include "asee/core/simd.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

#include <limits>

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

  /// No prism: every point outside the box is kept.
  static Eigen::Vector2f keep_all() { return Eigen::Vector2f::Constant(std::numeric_limits<float>::infinity()); }

  /// Filters cloud_cam1 in place (order kept, camera tags kept in step): removes the box and
  /// whatever lies outside the prism of half extents keep_half_xy_probe [m] (>= 0, may be inf).
  StageResult apply(FusedCloud& cloud_cam1, const Eigen::Vector2f& keep_half_xy_probe = keep_all()) const {
    StageResult r;
    r.points_in = cloud_cam1.size();
    if (!settings.cam1_T_probe.matrix().allFinite() ||
        !(settings.box_min_probe.array() <= settings.box_max_probe.array()).all() ||
        !(keep_half_xy_probe.array() >= 0.0f).all()) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const Eigen::Isometry3f probe_T_cam1 = settings.cam1_T_probe.inverse();
    const Eigen::Matrix3f R = probe_T_cam1.linear();
    const Eigen::Vector3f t = probe_T_cam1.translation();
    const Eigen::Array3f lo = settings.box_min_probe.array(), hi = settings.box_max_probe.array();
    std::size_t m = 0;
    // Plain scalars: the camera-tag stores (bytes) may alias anything, which would make the
    // compiler reload Eigen objects from memory every point.
    const float r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
    const float r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2), tx = t.x(), ty = t.y(), tz = t.z();
    const float lx = lo.x(), ly = lo.y(), lz = lo.z(), hx = hi.x(), hy = hi.y(), hz = hi.z();
    const float kx = keep_half_xy_probe.x(), ky = keep_half_xy_probe.y();
    Eigen::Vector3f* P = cloud_cam1.points.data();
    std::uint8_t* C = cloud_cam1.camera.data();
    const std::size_t n = cloud_cam1.size();
    std::size_t i = 0;
#ifdef ASEE_SSE2
    // Four points (three registers: x y z x | y z x y | z x y z) deinterleaved to x, y, z lanes,
    // the same sums and tests as the loop below, then the kept ones moved down in order.
    const __m128 vr00 = _mm_set1_ps(r00), vr01 = _mm_set1_ps(r01), vr02 = _mm_set1_ps(r02);
    const __m128 vr10 = _mm_set1_ps(r10), vr11 = _mm_set1_ps(r11), vr12 = _mm_set1_ps(r12);
    const __m128 vr20 = _mm_set1_ps(r20), vr21 = _mm_set1_ps(r21), vr22 = _mm_set1_ps(r22);
    const __m128 vtx = _mm_set1_ps(tx), vty = _mm_set1_ps(ty), vtz = _mm_set1_ps(tz);
    const __m128 vlx = _mm_set1_ps(lx), vly = _mm_set1_ps(ly), vlz = _mm_set1_ps(lz);
    const __m128 vhx = _mm_set1_ps(hx), vhy = _mm_set1_ps(hy), vhz = _mm_set1_ps(hz);
    const __m128 vkx = _mm_set1_ps(kx), vky = _mm_set1_ps(ky), vmkx = _mm_set1_ps(-kx), vmky = _mm_set1_ps(-ky);
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed xyz");
    const auto row = [](__m128 r0, __m128 r1, __m128 r2, __m128 t, __m128 x, __m128 y, __m128 z) {
      return _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(r0, x), _mm_mul_ps(r1, y)), _mm_mul_ps(r2, z)), t);
    };
    const auto within = [](__m128 v, __m128 l, __m128 h) { return _mm_and_ps(_mm_cmpge_ps(v, l), _mm_cmple_ps(v, h)); };
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      load_xyz4_packed(P[i].data(), x, y, z);
      const __m128 qx = row(vr00, vr01, vr02, vtx, x, y, z), qy = row(vr10, vr11, vr12, vty, x, y, z);
      const __m128 in = _mm_and_ps(_mm_and_ps(within(qx, vlx, vhx), within(qy, vly, vhy)),
                                   within(row(vr20, vr21, vr22, vtz, x, y, z), vlz, vhz));
      // Beyond the prism (a NaN coordinate is not: the stage keeps non-finite points as before).
      const __m128 out = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(qx, vkx), _mm_cmplt_ps(qx, vmkx)),
                                   _mm_or_ps(_mm_cmpgt_ps(qy, vky), _mm_cmplt_ps(qy, vmky)));
      const int drop = _mm_movemask_ps(_mm_or_ps(in, out));
      if (drop == 0 && m == i) {  // none removed so far and none here: already in place
        m += 4;
        continue;
      }
      for (std::size_t l = 0; l < 4; ++l) {
        const Eigen::Vector3f p = P[i + l];
        const std::uint8_t cam = C[i + l];
        P[m] = p;
        C[m] = cam;
        m += ((drop >> l) & 1) ^ 1;
      }
    }
#endif
    for (; i < n; ++i) {
      const float x = P[i].x(), y = P[i].y(), z = P[i].z();
      const float qx = r00 * x + r01 * y + r02 * z + tx;
      const float qy = r10 * x + r11 * y + r12 * z + ty;
      const float qz = r20 * x + r21 * y + r22 * z + tz;
      // Tests combined with & and | (not && and ||): no branch to mispredict at an edge.
      const bool drop = ((qx >= lx) & (qx <= hx) & (qy >= ly) & (qy <= hy) & (qz >= lz) & (qz <= hz)) |
                          (qx > kx) | (qx < -kx) | (qy > ky) | (qy < -ky);
      const std::uint8_t cam = C[i];
      P[m] = Eigen::Vector3f(x, y, z);
      C[m] = cam;
      m += !drop;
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
