// SPDX-License-Identifier: MIT
// The contact force's rate of change [N/s], from the last fresh readings: the least-squares slope
// of force against stamp over a fixed window, so that the cap can act on where the force will be
// rather than where it is (ScanSession: the cap's lead). A slope over n readings of white noise
// sigma, 1 ms apart, has sd sigma sqrt(12 / (n (n^2 - 1))) / 1 ms: 7.8 N/s for the robot's
// 0.2 N at n = 20, against 280 N/s for a difference of two readings. Fixed storage, nothing
// allocated.
#pragma once

#include <array>
#include <cmath>

namespace asee {

class ForceRate {
 public:
  static constexpr int kWindow = 20;  ///< readings in the slope [1]: 20 ms at libfranka's 1 kHz

  /// Adds a fresh reading F [N] stamped t [s]; a stamp not after the newest is ignored.
  void push(double t, double F) {
    if (!std::isfinite(t) || !std::isfinite(F)) return;
    if (n_ > 0 && !(t > t_[newest()])) return;
    head_ = (head_ + 1) % kWindow;
    t_[head_] = t;
    f_[head_] = F;
    if (n_ < kWindow) ++n_;
  }
  /// Forgets every reading (after a gap in the stream the slope across it means nothing).
  void clear() {
    n_ = 0;
    head_ = kWindow - 1;
  }

  /// dF/dt [N/s] over the window; 0 until it holds half a window.
  double rate() const {
    if (n_ < kWindow / 2) return 0.0;
    const double t0 = t_[newest()];
    double st = 0, sf = 0;
    for (int i = 0; i < n_; ++i) st += t_[i] - t0, sf += f_[i];
    const double tm = st / n_, fm = sf / n_;
    double stt = 0, stf = 0;
    for (int i = 0; i < n_; ++i) {
      const double dt = t_[i] - t0 - tm;
      stt += dt * dt;
      stf += dt * (f_[i] - fm);
    }
    return stt > 0 ? stf / stt : 0.0;
  }

 private:
  int newest() const { return head_; }
  std::array<double, kWindow> t_{}, f_{};
  int n_ = 0, head_ = kWindow - 1;
};

}  // namespace asee
