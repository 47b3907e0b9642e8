// SPDX-License-Identifier: MIT
// Force-sensor tare. A strain-gauge sensor, or the Franka's external-force estimate
// K_F_ext_hat_K, reads the true force plus a zero offset that drifts between sessions. While
// the probe is in the air (landing, the skin farther than eq. (4)'s d~) the true contact force
// is zero, so those readings are the offset plus noise. Their median is the tare: subtracted
// from every reading the force law (eq. (3)) and the force cap see, and frozen at the first
// sign of contact. Nothing is allocated: the last kCapacity readings are kept.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace asee {

struct ForceTareSettings {
  bool enabled = true;
  /// Readings in the air before the tare is used [1]; fewer give no tare (offset 0).
  int min_samples = 10;
  /// A median beyond this is not a zero offset (the probe touches something, or the sensor is
  /// faulty): no tare is used, and ControlFlags::tare_rejected says so [N].
  double max_offset = 0.5;
};

template <class Scalar>
class ForceTare {
 public:
  static constexpr std::size_t kCapacity = 128;  ///< readings kept (the most recent) [1]

  explicit ForceTare(const ForceTareSettings& s = ForceTareSettings()) : settings_(s) {}

  /// Forgets every reading; the next landing tares again.
  void reset() {
    count_ = 0;
    next_ = 0;
    frozen_ = false;
    offset_ = 0;
    rejected_ = false;
  }

  /// One reading taken with the probe in the air [N]; ignored once frozen.
  void push_in_air(Scalar force) {
    if (!settings_.enabled || frozen_ || !std::isfinite(force)) return;
    samples_[next_] = force;
    next_ = (next_ + 1) % kCapacity;
    count_ = std::min(count_ + 1, kCapacity);
    update_offset();
  }

  /// Contact: the tare keeps its value until reset().
  void freeze() { frozen_ = true; }

  /// The offset to subtract from a reading [N]: 0 until min_samples readings, or rejected.
  Scalar offset() const { return offset_; }
  /// The readings' median exceeded max_offset, so no tare is used.
  bool rejected() const { return rejected_; }
  bool frozen() const { return frozen_; }

 private:
  void update_offset() {
    offset_ = 0;
    rejected_ = false;
    if (static_cast<int>(count_) < settings_.min_samples) return;
    std::array<Scalar, kCapacity> work = samples_;
    const auto mid = work.begin() + static_cast<std::ptrdiff_t>(count_ / 2);
    std::nth_element(work.begin(), mid, work.begin() + static_cast<std::ptrdiff_t>(count_));
    Scalar median = *mid;
    if (count_ % 2 == 0) {  // the mean of the two middle readings
      const Scalar below = *std::max_element(work.begin(), mid);
      median = Scalar(0.5) * (median + below);
    }
    if (std::fabs(median) > Scalar(settings_.max_offset)) {
      rejected_ = true;
      return;
    }
    offset_ = median;
  }

  ForceTareSettings settings_;
  std::array<Scalar, kCapacity> samples_{};
  std::size_t count_ = 0, next_ = 0;
  bool frozen_ = false;
  Scalar offset_ = 0;
  bool rejected_ = false;
};

}  // namespace asee
