// SPDX-License-Identifier: MIT
// Small bounded parsing helpers shared by the file readers: tokens, numbers (locale-independent,
// std::from_chars), little/big-endian loads, overflow-checked size arithmetic, quoting for errors.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace asee::io::detail {

constexpr bool is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

/// Split [b, e) on whitespace into `out` (cleared first).
inline void split_ws(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// At most 40 characters of `s` in single quotes, control characters replaced: safe to echo.
inline std::string quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string q = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char u = static_cast<unsigned char>(s[i]);
    q += (u < 0x20 || u >= 0x7f) ? '?' : s[i];
  }
  if (s.size() > kMax) q += "...";
  q += "'";
  return q;
}

/// Whole-token unsigned decimal integer; false on sign, garbage or overflow.
inline bool parse_u64(std::string_view s, std::uint64_t& v) {
  if (s.empty() || s.front() == '+' || s.front() == '-') return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Whole-token signed decimal integer.
inline bool parse_i64(std::string_view s, std::int64_t& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

inline bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

/// Whole-token decimal floating-point number; also nan / inf / infinity (any case, optional sign).
/// Values beyond double's range are an error; the caller casts to float (which may give inf).
inline bool parse_double(std::string_view s, double& v) {
  bool neg = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    neg = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s.empty() || s.front() == '+' || s.front() == '-') return false;
  if (iequals(s, "nan") || iequals(s, "nan(ind)") || iequals(s, "1.#qnan")) {
    v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (iequals(s, "inf") || iequals(s, "infinity")) {
    v = neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return false;
  if (neg) v = -v;
  return true;
}

/// double to float without undefined behaviour: values beyond float's range become +-inf, NaN stays NaN.
inline float to_float(double v) noexcept {
  constexpr double kMax = static_cast<double>(std::numeric_limits<float>::max());
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

/// a * b without overflow; false if it would overflow.
inline bool mul_ok(std::size_t a, std::size_t b, std::size_t& r) noexcept {
  if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a) return false;
  r = a * b;
  return true;
}
inline bool add_ok(std::size_t a, std::size_t b, std::size_t& r) noexcept {
  if (b > std::numeric_limits<std::size_t>::max() - a) return false;
  r = a + b;
  return true;
}

/// Load a trivially copyable T stored little-endian (or big-endian when `big`) at p.
template <class T>
T load(const std::uint8_t* p, bool big = false) noexcept {
  std::uint8_t b[sizeof(T)];
  if (big) {
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
  } else {
    std::memcpy(b, p, sizeof(T));
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace asee::io::detail
