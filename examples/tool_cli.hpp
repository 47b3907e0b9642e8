// SPDX-License-Identifier: MIT
// The command-line contract of the asee tools, on CLI11: --help (-h) prints the help on stdout
// and exits 0; anything wrong on the command line prints ONE line "<tool>: <what is wrong> (see
// --help)" on stderr and exits 1. An unknown option is reported before anything it may have
// caused (a typo in --cam1 would otherwise read as "--cam1 is required").
#pragma once

#include <asee/core/setting.hpp>
#include <asee/robot/robot_model.hpp>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace asee::tool {

using asee::Range;

/// Prints "<tool>: <what>" as one line on stderr and exits 1.
[[noreturn]] inline void fail(const std::string& tool, std::string what) {
  for (char& c : what)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "%s: %s\n", tool.c_str(), what.c_str());
  std::exit(1);
}

/// A number as the user typed it, shown back in messages and help ("1e-05", "0.25").
inline std::string show(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// A vector's components as show() prints them, space separated ("-0.035 -0.015 -0.25").
template <class Derived>
std::string show(const Eigen::DenseBase<Derived>& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? " " : "") + show(static_cast<double>(v(i)));
  return s;
}

/// Accepts a whole-token finite number in `range` (NaN and trailing text refused); with
/// `integer`, only whole numbers ("3", not "3.7" or "1e3").
inline CLI::Validator number_in(const Range& range, bool integer = false) {
  const std::string where = "in " + to_string(range);
  const std::string what = std::string(integer ? "an integer " : "a number ") + where;
  return CLI::Validator(
      [range, integer, what](std::string& s) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool whole = s.find_first_not_of("+-0123456789") == std::string::npos;
        if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !range.contains(v) || (integer && !whole))
          return "expects " + what + ", got '" + s + "'";
        return {};
      },
      where, "number_in");
}

/// number_in over the closed interval [lo, hi].
inline CLI::Validator number_in(double lo, double hi, bool integer = false) {
  return number_in(Range::closed(lo, hi), integer);
}

/// number_in for an option of type T: integers for integral T.
template <class T>
CLI::Validator number_in_for(const Range& range) {
  return number_in(range, std::is_integral_v<T>);
}

/// Accepts exactly the names `parse` accepts (the library's own parse_normal_method,
/// find_robot_model, ...); `names` lists them for the message ("'tip' or 'paper'"). The help
/// shows the choices through the option's type name (e.g. type_name("tip|paper")).
template <class T>
CLI::Validator one_of(bool (*parse)(const char*, T&), const std::string& names) {
  return CLI::Validator(
      [parse, names](std::string& s) -> std::string {
        T out{};
        if (!parse(s.c_str(), out)) return "must be " + names + ", got '" + s + "'";
        return {};
      },
      "", "one_of");
}

/// The two Franka arms by name ("panda", "fr3") into m: what the Franka example and the
/// reference app, whose poses are the Franka's, can drive. False (m unchanged) otherwise.
inline bool parse_franka_model(const char* s, RobotModel& m) {
  return s != nullptr && (std::strcmp(s, "panda") == 0 || std::strcmp(s, "fr3") == 0) && find_robot_model(s, m);
}

/// A CLI11 app with the tools' settings: a repeated option takes its last value, as the tools
/// always did, and unknown arguments are collected so that parse() names them.
inline void configure(CLI::App& app) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.allow_extras();
}

/// The first argument the parse left over, named ("unknown option '--x'", "unexpected argument
/// 'x'"), or "" when there is none.
inline std::string unparsed(const CLI::App& app) {
  const std::vector<std::string> rest = app.remaining();
  if (rest.empty()) return {};
  const std::string& a = rest.front();
  return (a.size() > 1 && a[0] == '-' ? "unknown option '" : "unexpected argument '") + a + "'";
}

/// Parses argv: returns normally on success; exits 0 after --help, 1 after one stderr line.
inline void parse(CLI::App& app, int argc, char** argv) {
  const std::string tool = app.get_name();
  auto unknown = [&app] { return unparsed(app); };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    std::exit(0);
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    std::exit(0);
  } catch (const CLI::ParseError& e) {
    const std::string u = unknown();
    fail(tool, (u.empty() ? std::string(e.what()) : u) + " (see --help)");
  }
  if (const std::string u = unknown(); !u.empty()) fail(tool, u + " (see --help)");
}

/// One option per described setting that has a flag (core/setting.hpp), in `group`: --<flag>
/// with the setting's text, unit, range and default. Numbers are checked against the range,
/// names against the library's parser, switches take true/false, vectors as many numbers as
/// they have components. `visit` is a settings visitor bound to the values the flags fill.
template <class Visit>
void add_settings(CLI::App& app, Visit&& visit, const std::string& group) {
  visit([&app, &group](const SettingInfo& info, auto&& field) {
    if (info.flag == nullptr) return;
    const std::string flag = std::string("--") + info.flag;
    const std::string unit = *info.unit ? std::string(" [") + info.unit + "]" : std::string();
    const std::string text = std::string(info.what) + unit;
    using T = std::remove_cv_t<std::remove_reference_t<decltype(field)>>;
    if constexpr (std::is_same_v<T, bool>) {
      app.add_option(flag, field, text)->type_name("true|false")->default_str(field ? "true" : "false")->group(group);
    } else if constexpr (std::is_arithmetic_v<T>) {
      app.add_option(flag, field, text)->check(number_in_for<T>(info.range))->capture_default_str()->group(group);
    } else if constexpr (std::is_base_of_v<Eigen::DenseBase<T>, T>) {
      auto* v = &field;
      app.add_option_function<std::vector<double>>(
             flag,
             [v, flag](const std::vector<double>& x) {
               if (x.size() != static_cast<std::size_t>(v->size()))
                 throw CLI::ValidationError(flag, "expects " + std::to_string(v->size()) + " numbers, got " +
                                                      std::to_string(x.size()));
               for (Eigen::Index i = 0; i < v->size(); ++i) (*v)(i) = static_cast<typename T::Scalar>(x[static_cast<std::size_t>(i)]);
             },
             text)
          ->expected(static_cast<int>(T::SizeAtCompileTime))
          ->check(number_in(info.range))
          ->default_str(show(field))
          ->type_name("X Y Z")
          ->group(group);
    } else {  // asee::Choice<E>
      auto choice = field;
      app.add_option_function<std::string>(
             flag, [choice](const std::string& s) mutable { choice.parse(s.c_str(), choice.value); }, text)
          ->check(one_of(choice.parse, choice.names))
          ->default_str(choice.name(choice.value))
          ->type_name("NAME")
          ->group(group);
    }
  });
}

}  // namespace asee::tool
