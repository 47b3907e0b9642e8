// SPDX-License-Identifier: MIT
// Hand-over of the latest perception result from the perception thread to the 1 kHz control
// tick (ScanSession): a triple buffer. One writer and one reader, each wait-free (one atomic exchange per
// call, no lock, no allocation, no retry loop): the writer fills its own slot and swaps it with
// the shared middle slot; the reader swaps the middle slot with its own only when it holds
// something newer. No slot is ever touched by both threads at once, so there is no data race on
// the payload, and the payload need not be trivially copyable (PerceptionResult is not:
// Eigen 3.4's fixed-size matrices have a user-provided copy constructor). It must own no heap
// memory, so that a copy allocates nothing: checked as "trivially destructible".
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "asee/pipeline/perception_result.hpp"

namespace asee {

/// What the control loop needs from one perception frame.
struct PerceptionSnapshot {
  PerceptionResult result{};  ///< normal, min(d_z), stage counts and timings
  /// Capture times [s] on the control loop's clock; NaN when that camera gave no frame.
  double cam1_stamp = std::numeric_limits<double>::quiet_NaN();
  double cam2_stamp = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t frame = 0;  ///< running count of published frames (1, 2, ...)
};
static_assert(std::is_trivially_destructible<PerceptionSnapshot>::value, "the snapshot must own no heap memory");

template <class T>
class TripleBuffer {
  static_assert(std::is_trivially_destructible<T>::value, "a slot must own no heap memory: copies must not allocate");

 public:
  TripleBuffer() = default;
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer thread only: publishes `v` (overwrites an unread older value).
  void publish(const T& v) {
    slots_[back_] = v;
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }

  /// Reader thread only: true and the newest value in `out` when something was published since
  /// the last successful read; false (out unchanged) otherwise.
  bool read(T& out) {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3, kFresh = 0x4;
  // Each slot on its own cache line: the threads write different slots.
  struct alignas(64) Slot {
    T value{};
    Slot& operator=(const T& v) {
      value = v;
      return *this;
    }
    operator const T&() const { return value; }
  };
  Slot slots_[3];
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;   // writer's slot
  alignas(64) std::uint8_t front_ = 2;  // reader's slot
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free, "the hand-over must not take a lock");
};

using PerceptionMailbox = TripleBuffer<PerceptionSnapshot>;

}  // namespace asee
