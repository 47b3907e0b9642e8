// SPDX-License-Identifier: MIT
// Contrast-to-noise ratio of a grayscale ultrasound image, the paper's eq. (8):
//   CNR = |mu_roi - mu_bg| / sqrt(sigma_roi^2 + sigma_bg^2)   [-]
// mu, sigma: mean and standard deviation of the pixel intensities in the ROI rectangle (the paper
// uses 10 x 10 px on the vessel wall) and in the background rectangle. sigma is the POPULATION
// standard deviation (divides by the pixel count N, not N - 1). Intensities in the image's own
// unit; CNR is dimensionless and does not change under intensity scaling or offset.
#pragma once

#include "asee/core/status.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace asee {

/// An axis-aligned pixel rectangle: columns x .. x+w-1, rows y .. y+h-1 [px].
struct PixelRect {
  int x = 0;  ///< first column [px]
  int y = 0;  ///< first row [px]
  int w = 0;  ///< width [px], >= 1
  int h = 0;  ///< height [px], >= 1
};

/// Result of contrast_to_noise_ratio(). Use cnr only when status == kOk.
struct CnrResult {
  Status status = Status::kNotInitialized;
  double cnr = 0.0;       ///< eq. (8) [-]
  double mean_roi = 0.0;  ///< mu_roi [intensity]
  double std_roi = 0.0;   ///< sigma_roi, population [intensity]
  double mean_bg = 0.0;   ///< mu_bg [intensity]
  double std_bg = 0.0;    ///< sigma_bg, population [intensity]
};

namespace cnr_detail {
inline bool rect_inside(const PixelRect& r, int width, int height) {
  return r.w >= 1 && r.h >= 1 && r.x >= 0 && r.y >= 0 && r.x <= width - r.w && r.y <= height - r.h;
}

// Two-pass mean and population std of a rectangle; false if a pixel is not finite.
template <class Pixel>
bool rect_mean_std(const Pixel* data, std::ptrdiff_t row_stride, const PixelRect& r, double& mean, double& sd) {
  double sum = 0.0;
  for (int v = r.y; v < r.y + r.h; ++v) {
    const Pixel* row = data + static_cast<std::ptrdiff_t>(v) * row_stride;
    for (int u = r.x; u < r.x + r.w; ++u) sum += static_cast<double>(row[u]);
  }
  const double n = static_cast<double>(r.w) * static_cast<double>(r.h);
  mean = sum / n;
  double ss = 0.0;
  for (int v = r.y; v < r.y + r.h; ++v) {
    const Pixel* row = data + static_cast<std::ptrdiff_t>(v) * row_stride;
    for (int u = r.x; u < r.x + r.w; ++u) {
      const double d = static_cast<double>(row[u]) - mean;
      ss += d * d;
    }
  }
  sd = std::sqrt(ss / n);
  return std::isfinite(mean) && std::isfinite(sd);
}
}  // namespace cnr_detail

/// CNR, eq. (8), of a row-major grayscale image: pixel (u, v) is data[v * row_stride + u], with
/// row_stride in PIXELS (elements of Pixel, >= width; for a cv::Mat: step / elemSize). Pixel is any
/// arithmetic type (uint8_t, uint16_t, float, double). Statuses: kInvalidArgument (null data,
/// width/height < 1, row_stride < width, a rectangle empty or not inside the image),
/// kNonFiniteInput (a NaN / Inf pixel), kDegenerate (sigma_roi = sigma_bg = 0: no noise to divide by).
template <class Pixel>
CnrResult contrast_to_noise_ratio(const Pixel* data, int width, int height, std::ptrdiff_t row_stride,
                                  const PixelRect& roi, const PixelRect& background) {
  CnrResult r;
  if (data == nullptr || width < 1 || height < 1 || row_stride < width ||
      !cnr_detail::rect_inside(roi, width, height) || !cnr_detail::rect_inside(background, width, height)) {
    r.status = Status::kInvalidArgument;
    return r;
  }
  if (!cnr_detail::rect_mean_std(data, row_stride, roi, r.mean_roi, r.std_roi) ||
      !cnr_detail::rect_mean_std(data, row_stride, background, r.mean_bg, r.std_bg)) {
    r.status = Status::kNonFiniteInput;
    return r;
  }
  const double noise = std::sqrt(r.std_roi * r.std_roi + r.std_bg * r.std_bg);
  if (!(noise > 0.0)) {
    r.status = Status::kDegenerate;
    return r;
  }
  r.cnr = std::abs(r.mean_roi - r.mean_bg) / noise;
  r.status = Status::kOk;
  return r;
}

/// CNR, eq. (8), of an Eigen image expression: rows = image height, columns = image width,
/// coefficient (v, u) is pixel (u, v). Evaluated into a row-major copy first (small images only
/// matter here). Same statuses as the pointer overload.
template <class Derived>
CnrResult contrast_to_noise_ratio(const Eigen::DenseBase<Derived>& image, const PixelRect& roi,
                                  const PixelRect& background) {
  using Pixel = typename Derived::Scalar;
  const Eigen::Matrix<Pixel, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> img = image;
  return contrast_to_noise_ratio(img.data(), static_cast<int>(img.cols()), static_cast<int>(img.rows()),
                                 static_cast<std::ptrdiff_t>(img.cols()), roi, background);
}

}  // namespace asee
