// SPDX-License-Identifier: MIT
// The command-line contract of the asee tools, on CLI11: --help (-h) prints the help on stdout
// and exits 0; anything wrong on the command line prints ONE line "<tool>: <what is wrong> (see
// --help)" on stderr and exits 1. An unknown option is reported before anything it may have
// caused (a typo in --cam1 would otherwise read as "--cam1 is required").
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

namespace asee::tool {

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

/// Accepts a whole-token finite number in [lo, hi] (NaN and trailing text refused); with
/// `integer`, only whole numbers ("3", not "3.7" or "1e3").
inline CLI::Validator number_in(double lo, double hi, bool integer = false) {
  const std::string what = std::string(integer ? "an integer" : "a number") + " in [" + show(lo) + ", " + show(hi) + "]";
  return CLI::Validator(
      [lo, hi, integer, what](std::string& s) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool whole = s.find_first_not_of("+-0123456789") == std::string::npos;
        if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !(v >= lo && v <= hi) || (integer && !whole))
          return "expects " + what + ", got '" + s + "'";
        return {};
      },
      what.substr(what.find("in [")), "number_in");
}

/// number_in for an option of type T: integers for integral T.
template <class T>
CLI::Validator number_in_for(double lo, double hi) {
  return number_in(lo, hi, std::is_integral_v<T>);
}

/// Accepts exactly the names `parse` accepts (the library's own parse_normal_method,
/// parse_robot_kind, ...); `names` lists them for the message ("'tip' or 'paper'"). The help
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

}  // namespace asee::tool
