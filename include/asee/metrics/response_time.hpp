// SPDX-License-Identifier: MIT
// Response time from an error time series (the paper's expt. A1, Fig. 4(a): "the time interval
// between the previous peak and the corresponding valley"; mean 3.34 ± 0.56 s over 16 planes).
//
// Definition, for one phase (the samples with t in [t_begin, t_end)):
//  - peak: the first sample holding the phase's maximum error e_peak (the max after the step that
//    starts the phase). It must be >= ResponseTimeSettings::min_peak, otherwise: no peak.
//  - valley: with e_min the minimum error over the samples after the peak (to the phase end), the
//    first sample after the peak with e <= e_min + settle_band. settle_band = 0 (default) gives the
//    first time the error reaches its minimum; settle_band > 0 gives the first time it settles
//    within that band above the minimum. It must lie strictly below the peak, otherwise: no valley.
//  - response time = t_valley - t_peak [s].
// Several phases: response_times() splits the series at given phase start times and returns one
// response time per phase (the reference app uses 16 phases).
#pragma once

#include "asee/core/status.hpp"

#include <cmath>
#include <cstddef>
#include <iterator>
#include <vector>

namespace asee {

struct ResponseTimeSettings {
  double min_peak = 0.0;     ///< a peak must reach at least this error [unit of e, e.g. deg]
  double settle_band = 0.0;  ///< valley = first sample within this band above the minimum [unit of e], >= 0
};

/// One phase's response time. Use the numbers only when status == kOk.
struct ResponseTime {
  Status status = Status::kNotInitialized;  ///< kDegenerate: no peak / no valley; kTooFewSamples: < 2 samples
  double response_time_s = 0.0;  ///< t_valley - t_peak [s]
  double t_peak = 0.0;           ///< [s]
  double t_valley = 0.0;         ///< [s]
  double e_peak = 0.0;           ///< error at the peak [unit of e]
  double e_valley = 0.0;         ///< error at the valley [unit of e]
  std::size_t i_peak = 0;        ///< sample index of the peak (into the whole series)
  std::size_t i_valley = 0;      ///< sample index of the valley (into the whole series)
};

/// Response times of several phases. status is about the input as a whole; each phase has its own.
struct ResponseTimeSeries {
  Status status = Status::kNotInitialized;  ///< kInvalidArgument / kNonFiniteInput / kEmptyInput or kOk
  std::vector<ResponseTime> phases;         ///< one per phase start, in order (empty unless status ok)
};

namespace response_time_detail {
// Peak and valley over samples [begin, end) of already validated t, e.
template <class Times, class Errors>
ResponseTime peak_to_valley(const Times& t, const Errors& e, std::size_t begin, std::size_t end,
                            const ResponseTimeSettings& s) {
  ResponseTime r;
  if (end < begin + 2) {
    r.status = Status::kTooFewSamples;
    return r;
  }
  std::size_t ip = begin;
  for (std::size_t i = begin + 1; i < end; ++i) {
    if (static_cast<double>(e[i]) > static_cast<double>(e[ip])) ip = i;
  }
  r.i_peak = ip;
  r.t_peak = static_cast<double>(t[ip]);
  r.e_peak = static_cast<double>(e[ip]);
  if (r.e_peak < s.min_peak || ip + 1 >= end) {  // below threshold, or nothing after it
    r.status = Status::kDegenerate;
    return r;
  }
  double e_min = static_cast<double>(e[ip + 1]);
  for (std::size_t i = ip + 2; i < end; ++i) e_min = std::fmin(e_min, static_cast<double>(e[i]));
  if (!(e_min < r.e_peak)) {
    r.status = Status::kDegenerate;
    return r;
  }
  const double level = e_min + s.settle_band;
  std::size_t iv = ip + 1;
  while (static_cast<double>(e[iv]) > level) ++iv;  // terminates: some sample equals e_min
  if (!(static_cast<double>(e[iv]) < r.e_peak)) {   // band reaches the peak: no distinct valley
    r.status = Status::kDegenerate;
    return r;
  }
  r.i_valley = iv;
  r.t_valley = static_cast<double>(t[iv]);
  r.e_valley = static_cast<double>(e[iv]);
  r.response_time_s = r.t_valley - r.t_peak;
  r.status = Status::kOk;
  return r;
}

template <class Times, class Errors>
Status validate(const Times& t, const Errors& e, const ResponseTimeSettings& s) {
  const std::size_t n = std::size(t);
  if (n != static_cast<std::size_t>(std::size(e)) || !(s.settle_band >= 0.0) || !std::isfinite(s.min_peak)) {
    return Status::kInvalidArgument;
  }
  if (n == 0) return Status::kEmptyInput;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(static_cast<double>(t[i])) || !std::isfinite(static_cast<double>(e[i]))) {
      return Status::kNonFiniteInput;
    }
    if (i > 0 && !(static_cast<double>(t[i]) > static_cast<double>(t[i - 1]))) return Status::kInvalidArgument;
  }
  return Status::kOk;
}
}  // namespace response_time_detail

/// Response time of one phase: the whole series t [s] (strictly increasing), e [any unit], as
/// defined at the top of this file. Times and Errors: random-access ranges of numbers (std::vector,
/// Eigen vectors, ...). Statuses: kInvalidArgument (sizes differ, t not increasing, settle_band < 0),
/// kEmptyInput, kNonFiniteInput, kTooFewSamples (< 2 samples), kDegenerate (no peak >= min_peak, or
/// no valley below the peak after it).
template <class Times, class Errors>
ResponseTime response_time(const Times& t, const Errors& e, const ResponseTimeSettings& settings = {}) {
  ResponseTime r;
  r.status = response_time_detail::validate(t, e, settings);
  if (!ok(r.status)) return r;
  return response_time_detail::peak_to_valley(t, e, 0, std::size(t), settings);
}

/// One response time per phase. Phase k holds the samples with phase_starts[k] <= t <
/// phase_starts[k + 1] (the last phase runs to the end of the series); phase_starts [s] must be
/// strictly increasing. Samples before phase_starts[0] are ignored. The result's status is about the
/// input (as response_time(), plus kInvalidArgument for no or non-increasing phase starts); each phase
/// has its own status (kTooFewSamples when it holds fewer than 2 samples).
template <class Times, class Errors>
ResponseTimeSeries response_times(const Times& t, const Errors& e, const std::vector<double>& phase_starts,
                                  const ResponseTimeSettings& settings = {}) {
  ResponseTimeSeries out;
  out.status = response_time_detail::validate(t, e, settings);
  if (!ok(out.status)) return out;
  if (phase_starts.empty()) {
    out.status = Status::kInvalidArgument;
    return out;
  }
  for (std::size_t k = 0; k < phase_starts.size(); ++k) {
    if (!std::isfinite(phase_starts[k]) || (k > 0 && !(phase_starts[k] > phase_starts[k - 1]))) {
      out.status = Status::kInvalidArgument;
      return out;
    }
  }
  const std::size_t n = std::size(t);
  std::size_t i = 0;
  out.phases.reserve(phase_starts.size());
  for (std::size_t k = 0; k < phase_starts.size(); ++k) {
    while (i < n && static_cast<double>(t[i]) < phase_starts[k]) ++i;
    std::size_t end = i;
    const bool last = k + 1 == phase_starts.size();
    while (end < n && (last || static_cast<double>(t[end]) < phase_starts[k + 1])) ++end;
    out.phases.push_back(response_time_detail::peak_to_valley(t, e, i, end, settings));
    i = end;
  }
  return out;
}

}  // namespace asee
