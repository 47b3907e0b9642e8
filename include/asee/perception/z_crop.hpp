// SPDX-License-Identifier: MIT
// Stage b: z-range crop in each camera's own frame (the paper, Sec. II-C: [0.02, 0.25]; the paper
// writes "cm", but the D405's range is 7-50 cm, so metres are meant). Keeps finite points with
// z_min <= z <= z_max, as pcl::PassThrough on "z" does, and returns their indices. The kernels
// and their plain reference: detail/z_crop_kernels.hpp.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/perception/detail/z_crop_kernels.hpp"
#include "asee/points/traits.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace asee {

class ZCrop {
 public:
  struct Settings {
    float z_min = 0.02f;  ///< nearest kept depth [m]
    float z_max = 0.25f;  ///< farthest kept depth [m]
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"z_crop/z_min", "z-min", "m", "z-crop: nearest kept depth (paper, Sec. II-C)", Range::closed(0, 10)},
      self.settings.z_min);
    f(SettingInfo{"z_crop/z_max", "z-max", "m", "z-crop: farthest kept depth (paper, Sec. II-C)", Range::closed(0, 10)},
      self.settings.z_max);
  }
  /// The rule between its settings: "" when it holds.
  std::string check_settings() const {
    return settings.z_min < settings.z_max ? std::string() : "z_crop/z_min must be below z_crop/z_max";
  }

  /// kept receives the indices of the kept points, in input order (capacity is reused).
  template <class Cloud>
  StageResult apply(const Cloud& cloud, std::vector<std::uint32_t>& kept) {
    kept.clear();
    StageResult r;
    const std::size_t n = cloud_size(cloud);
    r.points_in = n;
    if (!(settings.z_min <= settings.z_max) || !std::isfinite(settings.z_min) || !std::isfinite(settings.z_max)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n > 0xffffffffu) {
      r.status = Status::kCapacityExceeded;
      return r;
    }
    // Written into a scratch buffer that keeps its size (+8: slack of the SIMD store), then
    // copied out: resizing `kept` up to n each frame would zero-fill what the last frame left.
    if (scratch_.size() < n + 8) scratch_.resize(n + 8);
    std::uint32_t* out = scratch_.data();
    std::size_t m = 0, i = 0;
    const float lo = settings.z_min, hi = settings.z_max;
    const FloatXyz xyz = cloud_xyz(cloud);
    if (xyz.data != nullptr && xyz.stride >= 3) m = detail::z_crop(xyz, n, lo, hi, out, i);
    for (; i < n; ++i) {  // the rest, and clouds without float coordinates, point by point
      const Eigen::Vector3f p = cloud_point(cloud, i);
      out[m] = static_cast<std::uint32_t>(i);
      m += detail::z_kept(p.x(), p.y(), p.z(), lo, hi);
    }
    kept.assign(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(m));
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }

 private:
  std::vector<std::uint32_t> scratch_;
};

}  // namespace asee
