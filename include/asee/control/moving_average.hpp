// SPDX-License-Identifier: MIT
// Moving average of the last W surface normals (paper Sec. II-C, after eq. (1): W = 7), per
// component, then renormalized to unit length.
#pragma once

#include <Eigen/Core>

#include "asee/core/status.hpp"

namespace asee {

/// Settings of NormalMovingAverage.
struct MovingAverageSettings {
  /// Window length W [samples]; paper Sec. II-C: 7. Must be in [1, kMaxWindow] of the filter.
  int window = 7;
};

/// Moving average of unit normals over the last `window` accepted samples.
///
/// Each push() adds one sample to a fixed ring buffer (no heap); the output is the
/// component-wise mean of the samples held, renormalized to unit length.
/// Start-up: with n < W samples held, the mean is over those n samples only (the first output
/// equals the first sample, normalized). After reset() the filter is empty again and
/// value() returns kNotInitialized until the next accepted push.
/// A non-finite or zero-length sample is rejected (kNonFiniteInput / kDegenerate) and not stored.
/// If the mean of the stored samples has (near) zero length (opposite normals), push() returns
/// kDegenerate and leaves `out` untouched.
template <class Scalar, int kMaxWindow = 64>
class NormalMovingAverage {
 public:
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  explicit NormalMovingAverage(MovingAverageSettings s = {}) { configure(s); }

  /// Sets the window (clears the buffer). kInvalidArgument if window is not in [1, kMaxWindow];
  /// the filter then keeps its previous window.
  Status configure(MovingAverageSettings s) {
    if (s.window < 1 || s.window > kMaxWindow) return Status::kInvalidArgument;
    settings_ = s;
    reset();
    return Status::kOk;
  }

  /// Empties the buffer.
  void reset() {
    count_ = 0;
    head_ = 0;
  }

  /// Adds a normal (any length > 0, it is normalized first) and writes the unit mean to `out`.
  Status push(const Vector3& n, Vector3& out) {
    if (!n.allFinite()) return Status::kNonFiniteInput;
    const Scalar len = n.norm();
    if (!(len > Scalar(0))) return Status::kDegenerate;
    buf_[head_] = n / len;
    head_ = (head_ + 1) % settings_.window;
    if (count_ < settings_.window) ++count_;
    return value(out);
  }

  /// The current unit mean of the samples held.
  Status value(Vector3& out) const {
    if (count_ == 0) return Status::kNotInitialized;
    Vector3 sum = Vector3::Zero();
    for (int i = 0; i < count_; ++i) sum += buf_[i];
    const Scalar len = sum.norm();
    // Renormalization needs a mean of non-negligible length (at least 1e-3 of one sample).
    if (!(len > Scalar(1e-3) * Scalar(count_))) return Status::kDegenerate;
    out = sum / len;
    return Status::kOk;
  }

  /// Number of samples held [samples], in [0, window].
  int size() const { return count_; }
  const MovingAverageSettings& settings() const { return settings_; }

 private:
  MovingAverageSettings settings_{};
  Vector3 buf_[kMaxWindow];
  int count_ = 0;
  int head_ = 0;
};

}  // namespace asee
