// SPDX-License-Identifier: MIT
// One setting as every front end shows it: the key (the ROS parameter and the docs row), the
// command-line flag, the unit, one line of what it does and where its default comes from, and
// the valid range. Each setting is described once: a perception stage describes its own in its
// visit_settings (pipeline/stage_contract.hpp), which visit_perception_settings walks; the
// controller's and the workflow's have one table each (controller_settings.hpp,
// workflow_settings.hpp). The tools' flags, the ROS parameter reading, the generated
// docs/settings.md and validate() all come from them.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>

namespace asee {

/// A closed or half-open interval of valid values [the setting's unit].
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static constexpr Range above(double lo, double hi = std::numeric_limits<double>::infinity()) {
    return {lo, hi, true, false};
  }
  /// (lo, hi)
  static constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static constexpr Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

/// "[0, 1]", "(0, inf)": the interval as the docs and messages print it.
inline std::string to_string(const Range& r) {
  auto num = [](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    char b[32];
    std::snprintf(b, sizeof b, "%.12g", v);
    return std::string(b);
  };
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hi_open || std::isinf(r.hi) ? ")" : "]");
}

/// The upper end of a count's range ("as many as there are") [points].
inline constexpr double kMaxSettingCount = 1e8;

struct SettingInfo {
  const char* key;   ///< "group/name": the ROS parameter (~key) and the docs row
  const char* flag;  ///< command-line flag without "--", or nullptr when the tools do not offer it
  const char* unit;  ///< SI unit, "1" for a ratio, "points", "samples"; "" for names and switches
  const char* what;  ///< one line: what it does, and where the default comes from
  Range range{};     ///< valid values (each component of a vector); unused for bool and names
};

/// A setting that is one of a few names (NormalMethod, ...): the visitor sees the field through
/// this, with the library's own to_string / parse pair.
template <class E>  // E: the enum, const when the settings are only read
struct Choice {
  using Enum = std::remove_const_t<E>;
  E& value;
  const char* (*name)(Enum);
  bool (*parse)(const char*, Enum&);
  const char* names;  ///< "'tip' or 'paper'"
};

namespace setting_detail {
template <class T>
inline constexpr bool is_number = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
template <class T>
struct is_choice : std::false_type {};
template <class E>
struct is_choice<Choice<E>> : std::true_type {};
}  // namespace setting_detail

/// T (cv and references ignored) is a Choice<E>.
template <class T>
inline constexpr bool is_choice = setting_detail::is_choice<std::remove_cv_t<std::remove_reference_t<T>>>::value;

/// "<key> = <value> is outside <range> [<unit>]" for the first component of `v` outside
/// info.range, or "" when all are inside (numbers and Eigen vectors; other types pass).
template <class T>
std::string out_of_range(const SettingInfo& info, const T& v) {
  auto message = [&info](double x) {
    char b[48];
    std::snprintf(b, sizeof b, "%g", x);
    return std::string(info.key) + " = " + b + " is outside " + to_string(info.range) + " [" + info.unit + "]";
  };
  if constexpr (setting_detail::is_number<T>) {
    return info.range.contains(static_cast<double>(v)) ? std::string() : message(static_cast<double>(v));
  } else if constexpr (std::is_base_of_v<Eigen::DenseBase<T>, T>) {
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (!info.range.contains(static_cast<double>(v(i)))) return message(static_cast<double>(v(i)));
    return {};
  } else {
    return {};
  }
}

/// Calls g(field) with the field of the setting named `key` among those a visitor (a callable
/// taking the per-setting function) hands out; false when it hands out none of that key. g is
/// compiled for every setting's type, so it tests the type it is given (if constexpr).
template <class Visit, class G>
bool with_setting(Visit&& visit, const std::string& key, G&& g) {
  bool found = false;
  visit([&](const SettingInfo& info, auto&& field) {
    if (found || key != info.key) return;
    found = true;
    g(field);
  });
  return found;
}

/// out_of_range of the first setting a visitor (a callable taking the per-setting function)
/// hands out that lies outside its range; "" when none does.
template <class Visit>
std::string first_out_of_range(Visit&& visit) {
  std::string why;
  visit([&why](const SettingInfo& info, const auto& v) {
    if (why.empty()) why = out_of_range(info, v);
  });
  return why;
}

}  // namespace asee
