// SPDX-License-Identifier: MIT
// The D405's depth error, as Intel states it for the D4xx stereo cameras, and the correlated
// noise field that carries it. Example-side code, not part of the library.
//
// Sources:
//  - Intel, "Tuning depth cameras for best performance" (D4xx depth tuning guide), depth RMS
//    error: sigma_z = z^2 * subpixel / (f_x * B), subpixel ~ 0.08 px typical.
//  - Intel RealSense D400 series data sheet, D405: baseline B = 18 mm, ideal range 7-50 cm
//    (no depth below the minimum Z), depth unit 0.1 mm.
// With f_x = 426 px (848x480) sigma_z = 0.0104 z^2: 0.34 mm at 18 cm (the old k_z = 0.002 model
// gave 0.06 mm). f_x is the stream's own: a 424x240 stream (f_x = 213 px) has twice the error.
//
// Correlation: the D4xx matches a census window a few pixels wide and aggregates costs over it,
// so neighbouring pixels share most of their matching error. The field is white noise filtered
// by a Gaussian of correlation_px = 1.5 px (a kernel 11 px wide): correlation exp(-d^2 / 9) at
// d px, 0.9 between neighbours, 1/e at 3 px, gone (< 2 %) at 6 px, about a 7 px window. Each
// pass is normalized so the field has unit variance everywhere (the field is padded by the
// kernel's radius, so border pixels see a full kernel too); the camera scales it by sigma_z.
#pragma once

#include <asee/perception/downsample.hpp>  // SplitMix64

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace asee::sim {

struct D405Noise {
  bool stereo = true;            ///< Intel's stereo RMS model (false: the old sigma = k_z z^2, white)
  double subpixel = 0.08;        ///< subpixel disparity RMS [px] (tuning guide, typical)
  double baseline = 0.018;       ///< stereo baseline B [m] (D405 data sheet)
  double correlation_px = 1.5;   ///< std of the Gaussian that correlates the noise [px] (0: white)
  double k_z = 0.002;            ///< old model only: sigma = k_z z^2 [1/m]
  double dropout = 0.01;         ///< probability a pixel reads no depth [1]
  double flying = 0.5;           ///< probability an edge pixel takes a depth between its neighbours [1]
  double edge_jump = 0.01;       ///< depth step that counts as an edge [m]
  double z_min = 0.07, z_max = 0.50;  ///< working range [m] (data sheet); outside it the pixel reads 0
  bool enabled = true;

  /// sigma_z / z^2 at focal length fx [1/m]: subpixel / (fx B), or k_z in the old model.
  double k(double fx) const { return stereo ? subpixel / (std::max(fx, 1e-9) * std::max(baseline, 1e-9)) : k_z; }

  /// The simulator before this model: white k_z = 0.002 noise.
  static D405Noise legacy() {
    D405Noise n;
    n.stereo = false;
    return n;
  }
};

/// A unit-variance Gaussian-correlated noise field, w x h, regenerated per frame into the same
/// buffers (nothing allocated once the size is set).
class CorrelatedNoiseField {
 public:
  /// Builds the kernel for `sigma_px` [px] (> 0); each 1-D pass has sum k^2 = 1.
  void set_kernel(double sigma_px) {
    if (sigma_px == sigma_) return;
    sigma_ = sigma_px;
    radius_ = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_px)));
    kernel_.assign(2 * radius_ + 1, 0.0f);
    double ss = 0.0;
    for (int i = -radius_; i <= radius_; ++i) {
      const double v = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
      kernel_[i + radius_] = static_cast<float>(v);
      ss += v * v;
    }
    for (float& k : kernel_) k = static_cast<float>(k / std::sqrt(ss));
  }

  /// Correlation of the field between pixels `d` apart along a row or column [1].
  double correlation(int d) const {
    double c = 0.0;
    for (int i = 0; i + d < static_cast<int>(kernel_.size()); ++i) c += double(kernel_[i]) * kernel_[i + d];
    return c;
  }

  /// Fills the field for a w x h image (row-major) from `seed`.
  void generate(int w, int h, std::uint64_t seed) {
    const int r = radius_, pw = w + 2 * r, ph = h + 2 * r;
    white_.resize(static_cast<std::size_t>(pw) * ph);
    rows_.resize(static_cast<std::size_t>(w) * ph);
    field_.resize(static_cast<std::size_t>(w) * h);
    // Uniform on [-sqrt 3, sqrt 3] (unit variance); after the 2-D filter the field is a weighted
    // sum of ~28 effective samples: Gaussian to an excess kurtosis of -0.09, at a tenth of
    // Box-Muller's cost.
    SplitMix64 g(seed);
    constexpr float kScale = 3.4641016f / 4294967296.0f;  // 2 sqrt 3 / 2^32
    for (std::size_t i = 0; i + 1 < white_.size(); i += 2) {
      const std::uint64_t b = g.next();
      white_[i] = static_cast<float>(b & 0xffffffffu) * kScale - 1.7320508f;
      white_[i + 1] = static_cast<float>(b >> 32) * kScale - 1.7320508f;
    }
    if (white_.size() % 2) white_.back() = 0.0f;
    const float* k = kernel_.data();
    const int n = 2 * r + 1;
    for (int y = 0; y < ph; ++y) {  // horizontal pass: padded rows -> w columns, a tap at a time
      const float* in = white_.data() + static_cast<std::size_t>(y) * pw;
      float* out = rows_.data() + static_cast<std::size_t>(y) * w;
      std::fill(out, out + w, 0.0f);
      for (int j = 0; j < n; ++j) {
        const float kj = k[j];
        for (int x = 0; x < w; ++x) out[x] += kj * in[x + j];
      }
    }
    for (int y = 0; y < h; ++y) {  // vertical pass, a row at a time (contiguous)
      float* out = field_.data() + static_cast<std::size_t>(y) * w;
      std::fill(out, out + w, 0.0f);
      for (int j = 0; j < n; ++j) {
        const float* in = rows_.data() + static_cast<std::size_t>(y + j) * w;
        const float kj = k[j];
        for (int x = 0; x < w; ++x) out[x] += kj * in[x];
      }
    }
  }

  const float* data() const { return field_.data(); }

 private:
  double sigma_ = -1.0;
  int radius_ = 0;
  std::vector<float> kernel_, white_, rows_, field_;
};

}  // namespace asee::sim
