// SPDX-License-Identifier: MIT
// ReadResult (what a file reader reports) and CloudData (the xyz cloud a reader fills).
// Readers never throw: every failure is ok = false with a one-line error naming the format.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace asee::io {

/// Outcome of a read. On failure `error` is one line (no '\n'), prefixed by the format,
/// e.g. "npy: shape (5, 4) is not N x 3 or H x W x 3".
struct ReadResult {
  bool ok = false;
  std::string error;

  explicit operator bool() const noexcept { return ok; }
  static ReadResult success() { return ReadResult{true, {}}; }
  static ReadResult failure(std::string message);
};

/// A cloud as read from a file. Organized (image-grid) when height > 1: index = v * width + u.
/// Unorganized clouds have height 1 and width = number of points. Points are xyz [m] as stored,
/// except that in organized clouds a point with any non-finite coordinate becomes all-NaN (the
/// "no depth" marker; some writers store e.g. (inf, 0, 0)). Unorganized clouds keep non-finite
/// points exactly as stored; callers filter if they wish.
struct CloudData {
  std::size_t width = 0;
  std::size_t height = 0;
  std::vector<Eigen::Vector3f> points;

  bool organized() const noexcept { return height > 1; }
  void clear() {
    width = 0;
    height = 0;
    points.clear();
  }
};

namespace detail {
/// Replace control characters (newlines included) so that an error stays on one line.
inline std::string one_line(std::string s) {
  for (char& c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  return s;
}

/// In an organized cloud, turn every point with a non-finite coordinate into all-NaN.
inline void mark_invalid_points(CloudData& c) {
  if (!c.organized()) return;
  for (Eigen::Vector3f& p : c.points)
    if (!p.allFinite()) p.setConstant(std::numeric_limits<float>::quiet_NaN());
}

/// Gives a read cloud its layout, width x height [points], and marks its invalid points. A cloud
/// with no points always comes back as width 0, height 1, whatever the file declared for the
/// other side (a header of 0 x 10^18 must not become a loop bound for the caller).
inline void set_layout(CloudData& c, std::size_t width, std::size_t height) {
  c.width = c.points.empty() ? 0 : width;
  c.height = c.points.empty() ? 1 : height;
  mark_invalid_points(c);
}
}  // namespace detail

inline ReadResult ReadResult::failure(std::string message) {
  if (message.empty()) message = "unknown error";
  return ReadResult{false, detail::one_line(std::move(message))};
}

namespace detail {
/// Run `body()` and turn std::bad_alloc into a failure, so no exception escapes a reader.
template <class Body>
ReadResult guarded(const char* format, Body body) {
#if defined(__cpp_exceptions)
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return ReadResult::failure(std::string(format) + ": out of memory");
  } catch (...) {
    return ReadResult::failure(std::string(format) + ": internal error");
  }
#else
  (void)format;
  return body();
#endif
}
}  // namespace detail

}  // namespace asee::io
