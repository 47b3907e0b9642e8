// SPDX-License-Identifier: MIT
// Kernels of the probe exclusion (ProbeExclusion): each point q = R p + t mapped into the probe
// frame is dropped when it lies in the box [l, h] (bounds inclusive) or beyond the prism
// |q.x| <= kx, |q.y| <= ky; the kept points and their camera tags move down in order, in place.
// probe_exclusion_plain is the reference; the SSE2 kernel keeps the same points. Each kernel
// goes on from point i with m kept so far, returns the new kept count and sets i to the points
// done (the plain one does them all).
#pragma once

#include "asee/core/simd.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

namespace asee::detail {

/// The probe-frame transform and bounds as plain floats.
struct ProbeCrop {
  float r00, r01, r02, r10, r11, r12, r20, r21, r22;  ///< R, probe_T_cam1's rotation
  float tx, ty, tz;                                   ///< t [m]
  float lx, ly, lz, hx, hy, hz;                       ///< box corners in the probe frame [m]
  float kx, ky;                                       ///< prism half extents [m] (may be inf)
};

/// Reference: one point at a time.
inline std::size_t probe_exclusion_plain(const ProbeCrop& b, Eigen::Vector3f* P, std::uint8_t* C, std::size_t n,
                                         std::size_t& i, std::size_t m) {
  // Plain scalars: the camera-tag stores (bytes) may alias anything, which would make the
  // compiler reload the settings from memory every point.
  const float r00 = b.r00, r01 = b.r01, r02 = b.r02, r10 = b.r10, r11 = b.r11, r12 = b.r12;
  const float r20 = b.r20, r21 = b.r21, r22 = b.r22, tx = b.tx, ty = b.ty, tz = b.tz;
  const float lx = b.lx, ly = b.ly, lz = b.lz, hx = b.hx, hy = b.hy, hz = b.hz, kx = b.kx, ky = b.ky;
  std::size_t j = i;
  for (; j < n; ++j) {
    const float x = P[j].x(), y = P[j].y(), z = P[j].z();
    const float qx = r00 * x + r01 * y + r02 * z + tx;
    const float qy = r10 * x + r11 * y + r12 * z + ty;
    const float qz = r20 * x + r21 * y + r22 * z + tz;
    // Tests combined with & and | (not && and ||): no branch to mispredict at an edge.
    const bool drop = ((qx >= lx) & (qx <= hx) & (qy >= ly) & (qy <= hy) & (qz >= lz) & (qz <= hz)) |
                      (qx > kx) | (qx < -kx) | (qy > ky) | (qy < -ky);
    const std::uint8_t cam = C[j];
    P[m] = Eigen::Vector3f(x, y, z);
    C[m] = cam;
    m += !drop;
  }
  i = j;
  return m;
}

#ifdef ASEE_SSE2
/// Four points at a time (three registers: x y z x | y z x y | z x y z) deinterleaved to x, y, z
/// lanes, the same sums and tests as the plain loop, then the kept ones moved down in order.
inline std::size_t probe_exclusion_sse2(const ProbeCrop& b, Eigen::Vector3f* P, std::uint8_t* C, std::size_t n,
                                        std::size_t& i, std::size_t m) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed xyz");
  const __m128 vr00 = _mm_set1_ps(b.r00), vr01 = _mm_set1_ps(b.r01), vr02 = _mm_set1_ps(b.r02);
  const __m128 vr10 = _mm_set1_ps(b.r10), vr11 = _mm_set1_ps(b.r11), vr12 = _mm_set1_ps(b.r12);
  const __m128 vr20 = _mm_set1_ps(b.r20), vr21 = _mm_set1_ps(b.r21), vr22 = _mm_set1_ps(b.r22);
  const __m128 vtx = _mm_set1_ps(b.tx), vty = _mm_set1_ps(b.ty), vtz = _mm_set1_ps(b.tz);
  const __m128 vlx = _mm_set1_ps(b.lx), vly = _mm_set1_ps(b.ly), vlz = _mm_set1_ps(b.lz);
  const __m128 vhx = _mm_set1_ps(b.hx), vhy = _mm_set1_ps(b.hy), vhz = _mm_set1_ps(b.hz);
  const __m128 vkx = _mm_set1_ps(b.kx), vky = _mm_set1_ps(b.ky), vmkx = _mm_set1_ps(-b.kx),
               vmky = _mm_set1_ps(-b.ky);
  const auto row = [](__m128 r0, __m128 r1, __m128 r2, __m128 t, __m128 x, __m128 y, __m128 z) {
    return _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(r0, x), _mm_mul_ps(r1, y)), _mm_mul_ps(r2, z)), t);
  };
  const auto within = [](__m128 v, __m128 l, __m128 h) { return _mm_and_ps(_mm_cmpge_ps(v, l), _mm_cmple_ps(v, h)); };
  std::size_t j = i;
  for (; j + 4 <= n; j += 4) {
    __m128 x, y, z;
    load_xyz4_packed(P[j].data(), x, y, z);
    const __m128 qx = row(vr00, vr01, vr02, vtx, x, y, z), qy = row(vr10, vr11, vr12, vty, x, y, z);
    const __m128 in = _mm_and_ps(_mm_and_ps(within(qx, vlx, vhx), within(qy, vly, vhy)),
                                 within(row(vr20, vr21, vr22, vtz, x, y, z), vlz, vhz));
    // Beyond the prism (a NaN coordinate is not: the stage keeps non-finite points as before).
    const __m128 out = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(qx, vkx), _mm_cmplt_ps(qx, vmkx)),
                                 _mm_or_ps(_mm_cmpgt_ps(qy, vky), _mm_cmplt_ps(qy, vmky)));
    const int drop = _mm_movemask_ps(_mm_or_ps(in, out));
    if (drop == 0 && m == j) {  // none removed so far and none here: already in place
      m += 4;
      continue;
    }
    for (std::size_t l = 0; l < 4; ++l) {
      const Eigen::Vector3f p = P[j + l];
      const std::uint8_t cam = C[j + l];
      P[m] = p;
      C[m] = cam;
      m += ((drop >> l) & 1) ^ 1;
    }
  }
  i = j;
  return m;
}
#endif

/// Every point from i on with the fastest kernel this build has, then the plain loop for the
/// rest.
inline std::size_t probe_exclusion(const ProbeCrop& b, Eigen::Vector3f* P, std::uint8_t* C, std::size_t n) {
  std::size_t i = 0, m = 0;
#ifdef ASEE_SSE2
  m = probe_exclusion_sse2(b, P, C, n, i, m);
#endif
  return probe_exclusion_plain(b, P, C, n, i, m);
}

}  // namespace asee::detail
