// SPDX-License-Identifier: MIT
// Mean and standard deviation for the evaluation tables (the paper reports every metric as
// mean ± std, e.g. "2.47 ± 1.25 degrees", "3.34 ± 0.56 seconds", CNR "3.91 ± 0.57").
// The std is the SAMPLE standard deviation (divides by N - 1). Two-pass, in double.
#pragma once

#include "asee/core/status.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <iterator>
#include <string>

namespace asee {

/// mean ± std of a set of values, in the values' unit. Use only when status == kOk.
struct MeanStd {
  Status status = Status::kNotInitialized;
  double mean = 0.0;       ///< arithmetic mean [unit of the values]
  double std = 0.0;        ///< sample standard deviation, sqrt(sum (x - mean)^2 / (N - 1)) [unit]
  std::size_t count = 0;   ///< N, number of values
};

/// Mean and sample std (N - 1) of any range of doubles (anything with std::begin / std::end whose
/// elements convert to double: std::vector, std::array, C arrays, Eigen vectors).
/// Statuses: kEmptyInput (N = 0; mean = std = 0), kNonFiniteInput (a NaN or Inf; mean = std = 0),
/// kTooFewSamples (N = 1: mean is the value, std = 0 because the sample std is undefined).
template <class Range>
MeanStd mean_std(const Range& values) {
  MeanStd r;
  double sum = 0.0;
  std::size_t n = 0;
  for (auto it = std::begin(values); it != std::end(values); ++it) {
    const double x = static_cast<double>(*it);
    if (!std::isfinite(x)) {
      r.status = Status::kNonFiniteInput;
      return r;
    }
    sum += x;
    ++n;
  }
  r.count = n;
  if (n == 0) {
    r.status = Status::kEmptyInput;
    return r;
  }
  r.mean = sum / static_cast<double>(n);
  if (n == 1) {
    r.status = Status::kTooFewSamples;
    return r;
  }
  double ss = 0.0;
  for (auto it = std::begin(values); it != std::end(values); ++it) {
    const double dx = static_cast<double>(*it) - r.mean;
    ss += dx * dx;
  }
  r.std = std::sqrt(ss / static_cast<double>(n - 1));
  r.status = Status::kOk;
  return r;
}

/// "mean ± std" with the given number of decimals, e.g. format_mean_std(m, 2) == "2.47 ± 1.25".
/// A status other than kOk is printed instead of the numbers ("n/a (empty_input)").
inline std::string format_mean_std(const MeanStd& m, int decimals = 2) {
  if (!ok(m.status)) return std::string("n/a (") + to_string(m.status) + ")";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f \xC2\xB1 %.*f", decimals, m.mean, decimals, m.std);
  return buf;
}

}  // namespace asee
