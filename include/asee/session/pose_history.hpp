// SPDX-License-Identifier: MIT
// The probe's orientation over the last half second, one sample per 1 ms tick: a normal measured
// in the probe frame of its capture time is taken into the base frame with the orientation the
// probe had then (base_R_probe at the capture stamp), not the one it has when the frame arrives.
// A fixed ring: nothing is allocated.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include <Eigen/Core>

namespace asee {

/// Samples kept: 512 periods of 1 ms, more than SessionSettings::frame_max_age's upper end.
constexpr std::size_t kPoseHistory = 512;

class PoseHistory {
 public:
  void clear() { size_ = 0; }

  /// Appends base_R_probe at time t [s]; a t not after the newest sample replaces nothing and
  /// is dropped (a clock that stood still or stepped back).
  void push(double t, const Eigen::Matrix3d& base_R_probe) {
    if (!std::isfinite(t)) return;
    if (size_ > 0 && !(t > at(size_ - 1).t)) return;
    head_ = (head_ + 1) % kPoseHistory;
    ring_[head_] = Sample{t, base_R_probe};
    if (size_ < kPoseHistory) ++size_;
  }

  /// base_R_probe at time t [s]: the sample nearest t. False (R untouched) when t is before the
  /// oldest sample, more than `future` [s] after the newest, or the history is empty.
  bool lookup(double t, Eigen::Matrix3d& R, double future = 0.002) const {
    if (size_ == 0 || !std::isfinite(t)) return false;
    if (t < at(0).t || t > at(size_ - 1).t + future) return false;
    // Newest first: frames are a few tens of milliseconds old.
    std::size_t k = size_ - 1;
    while (k > 0 && at(k).t > t) --k;
    const bool later_nearer = k + 1 < size_ && (at(k + 1).t - t) < (t - at(k).t);
    R = at(later_nearer ? k + 1 : k).R;
    return true;
  }

  std::size_t size() const { return size_; }

 private:
  struct Sample {
    double t = 0;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  };
  // i-th oldest sample, 0 <= i < size_.
  const Sample& at(std::size_t i) const { return ring_[(head_ + kPoseHistory - (size_ - 1 - i)) % kPoseHistory]; }

  std::array<Sample, kPoseHistory> ring_{};
  std::size_t head_ = kPoseHistory - 1;
  std::size_t size_ = 0;
};

}  // namespace asee
