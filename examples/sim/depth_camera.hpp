// SPDX-License-Identifier: MIT
// A simulated Intel RealSense D405: renders an organized depth image of a Scene by ray casting,
// with the D405's noise (sim/d405_noise.hpp: Intel's stereo depth RMS, correlated over a few
// pixels), random dropouts, flying pixels at depth edges, and the 7-50 cm working range.
// Example-side code, not part of the library.
#pragma once

#include "sim/d405_noise.hpp"
#include "sim/surfaces.hpp"

#include <asee/perception/depth_to_cloud.hpp>
#include <asee/points/organized_cloud.hpp>

#include <asee/perception/downsample.hpp>

#include <cmath>
#include <cstdint>
#include <random>

namespace asee::sim {

/// D405 intrinsics at 848x480 (fx ~ 426 px, 87 x 58 deg FOV), scaled to other resolutions.
inline Intrinsics d405_intrinsics(int width = 848, int height = 480) {
  Intrinsics in;
  in.width = width;
  in.height = height;
  const double s = static_cast<double>(width) / 848.0;
  in.fx = static_cast<float>(426.0 * s);
  in.fy = static_cast<float>(426.0 * s);
  in.ppx = static_cast<float>(0.5 * (width - 1));
  in.ppy = static_cast<float>(0.5 * (height - 1));
  in.depth_unit = 0.0001f;
  return in;
}

class DepthCamera {
 public:
  Intrinsics intrinsics = d405_intrinsics();
  D405Noise noise;

  /// Renders world_T_cam's view into a depth image (counts of depth_unit; 0 = no depth).
  /// surface_id (optional) receives the index of the surface seen at each pixel (-1 = none).
  void render(const Scene& scene, const Eigen::Isometry3d& world_T_cam, std::vector<std::uint16_t>& depth,
              std::mt19937_64& rng, std::vector<int>* surface_id = nullptr) const {
    const int w = intrinsics.width, h = intrinsics.height;
    cache_rays();
    z_.assign(static_cast<std::size_t>(w) * h, 0.0);
    if (surface_id) surface_id->assign(z_.size(), -1);
    const Eigen::Matrix3d R = world_T_cam.linear();
    const Eigen::Vector3d o = world_T_cam.translation();
    Hit hit;
    const DimpleFrame frame(scene.dimple);
    for (std::size_t i = 0; i < z_.size(); ++i) {
      const Eigen::Vector4d& r = rays_[i];  // unit direction (camera frame), 1 / |ray with z = 1|
      if (!scene.intersect(frame, o, R * r.head<3>(), hit)) continue;
      z_[i] = hit.t * r.w();  // depth along the optical axis
      if (surface_id) (*surface_id)[i] = hit.surface;
    }
    depth.assign(z_.size(), 0);
    if (noise.enabled && noise.stereo) {
      add_stereo_noise(depth, rng());
      return;
    }
    SplitMix64 fast(rng());
    auto uni = [&fast]() { return fast.uniform(); };
    auto gauss = [&fast]() {  // Box-Muller
      const double u1 = std::max(fast.uniform(), 1e-300), u2 = fast.uniform();
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    };
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        double z = z_[i];
        if (z <= 0.0) continue;
        if (noise.enabled) {
          if (uni() < noise.dropout) continue;
          if (u + 1 < w && v + 1 < h && noise.flying > 0.0) {  // flying pixel across a depth edge
            const double zr = z_[i + 1], zd = z_[i + w];
            const double zn = std::fabs(zr - z) > std::fabs(zd - z) ? zr : zd;
            if (zn > 0.0 && std::fabs(zn - z) > noise.edge_jump && uni() < noise.flying) z += uni() * (zn - z);
          }
          z += noise.k_z * z * z * gauss();
          if (z < noise.z_min || z > noise.z_max) continue;
        }
        const double counts = std::round(z / intrinsics.depth_unit);
        if (counts >= 1.0 && counts < 65535.0) depth[i] = static_cast<std::uint16_t>(counts);
      }
    }
  }

  /// sigma_z / z^2 of this camera's noise [1/m] (0 when noise is off).
  double depth_noise_k() const { return noise.enabled ? noise.k(intrinsics.fx) : 0.0; }

  /// The noise field of the last stereo-noise frame (unit variance, row-major) [1].
  const CorrelatedNoiseField& noise_field() const { return field_; }

  /// Renders straight to an organized cloud in the camera frame (NaN = no depth).
  void render_cloud(const Scene& scene, const Eigen::Isometry3d& world_T_cam, OrganizedCloud& cloud,
                    std::mt19937_64& rng) const {
    render(scene, world_T_cam, depth_, rng);
    DepthToCloud<std::uint16_t> d2c;
    d2c.settings.intrinsics = intrinsics;
    d2c.apply(depth_.data(), depth_.size(), cloud);
  }

 private:
  // Intel's stereo model on z_: dropouts, flying pixels, sigma_z = k z^2 times the correlated
  // field (white Gaussian when correlation_px <= 0), nothing outside [z_min, z_max].
  void add_stereo_noise(std::vector<std::uint16_t>& depth, std::uint64_t seed) const {
    const int w = intrinsics.width, h = intrinsics.height;
    const double k = noise.k(intrinsics.fx);
    SplitMix64 fast(seed);
    const bool correlated = noise.correlation_px > 0.0;
    if (correlated) {
      field_.set_kernel(noise.correlation_px);
      field_.generate(w, h, fast.next());
    }
    const float* f = field_.data();
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        double z = z_[i];
        if (z < noise.z_min || z > noise.z_max) continue;  // also z = 0: no hit
        if (fast.uniform() < noise.dropout) continue;
        if (u + 1 < w && v + 1 < h && noise.flying > 0.0) {
          const double zr = z_[i + 1], zd = z_[i + w];
          const double zn = std::fabs(zr - z) > std::fabs(zd - z) ? zr : zd;
          if (zn > 0.0 && std::fabs(zn - z) > noise.edge_jump && fast.uniform() < noise.flying)
            z += fast.uniform() * (zn - z);
        }
        double e = 0.0;
        if (correlated) {
          e = f[i];
        } else {
          const double u1 = std::max(fast.uniform(), 1e-300), u2 = fast.uniform();
          e = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
        }
        z += k * z * z * e;
        if (z < noise.z_min || z > noise.z_max) continue;
        const double counts = std::round(z / intrinsics.depth_unit);
        if (counts >= 1.0 && counts < 65535.0) depth[i] = static_cast<std::uint16_t>(counts);
      }
    }
  }

  void cache_rays() const {
    const int w = intrinsics.width, h = intrinsics.height;
    if (rays_w_ == w && rays_h_ == h && rays_fx_ == intrinsics.fx && rays_fy_ == intrinsics.fy &&
        rays_px_ == intrinsics.ppx && rays_py_ == intrinsics.ppy)
      return;
    rays_.resize(static_cast<std::size_t>(w) * h);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d d((u - intrinsics.ppx) / intrinsics.fx, (v - intrinsics.ppy) / intrinsics.fy, 1.0);
        const double len = d.norm();
        rays_[static_cast<std::size_t>(v) * w + u] = Eigen::Vector4d(d.x() / len, d.y() / len, d.z() / len, 1.0 / len);
      }
    }
    rays_w_ = w;
    rays_h_ = h;
    rays_fx_ = intrinsics.fx;
    rays_fy_ = intrinsics.fy;
    rays_px_ = intrinsics.ppx;
    rays_py_ = intrinsics.ppy;
  }

  mutable std::vector<Eigen::Vector4d, Eigen::aligned_allocator<Eigen::Vector4d>> rays_;
  mutable int rays_w_ = 0, rays_h_ = 0;
  mutable float rays_fx_ = 0, rays_fy_ = 0, rays_px_ = 0, rays_py_ = 0;
  mutable std::vector<double> z_;
  mutable std::vector<std::uint16_t> depth_;
  mutable CorrelatedNoiseField field_;
};

}  // namespace asee::sim
