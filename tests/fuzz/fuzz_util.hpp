// SPDX-License-Identifier: MIT
// Shared helpers of the libFuzzer targets: a front-to-back byte reader that yields zeros once
// the input is exhausted (so every input is valid and short inputs mean "defaults"), and a
// check macro that names the failed property before trapping.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

/// Abort the fuzz run (libFuzzer records the input) when a property does not hold.
#define ASEE_FUZZ_CHECK(cond)                                                                 \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      std::fprintf(stderr, "asee fuzz check failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      __builtin_trap();                                                                       \
    }                                                                                         \
  } while (0)

namespace asee_fuzz {

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}

  bool empty() const { return i_ >= n_; }
  std::size_t remaining() const { return n_ - i_; }

  std::uint8_t u8() { return i_ < n_ ? p_[i_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(u16()) | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() { return static_cast<std::uint64_t>(u32()) | (static_cast<std::uint64_t>(u32()) << 32); }
  std::int8_t i8() { return static_cast<std::int8_t>(u8()); }
  float raw_f32() {
    const std::uint32_t b = u32();
    float f;
    std::memcpy(&f, &b, sizeof f);
    return f;
  }
  double raw_f64() {
    const std::uint64_t b = u64();
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t i_ = 0;
};

/// Hostile special values: NaN, infinities, zeros, extremes, denormals.
template <class T>
T special(std::uint8_t k) {
  using L = std::numeric_limits<T>;
  switch (k % 12) {
    case 0: return L::quiet_NaN();
    case 1: return L::infinity();
    case 2: return -L::infinity();
    case 3: return T(0);
    case 4: return -T(0);
    case 5: return L::max();
    case 6: return L::lowest();
    case 7: return L::min();
    case 8: return L::denorm_min();
    case 9: return -L::denorm_min();
    case 10: return L::epsilon();
    default: return T(1) / L::epsilon();
  }
}

}  // namespace asee_fuzz
