// SPDX-License-Identifier: MIT
// asee_settings: prints every library setting from its one description (perception, controller,
// workflow) as the Markdown of docs/settings.md, or checks a launch file's values against the
// defaults (--check-launch: docs.launch_defaults).
// `cmake --build build --target settings_doc` rewrites docs/settings.md; the test
// docs.settings_current fails when the committed file differs from this output.
#include "tool_cli.hpp"

#include <asee/control/controller_settings.hpp>
#include <asee/pipeline/perception_settings.hpp>
#include <asee/pipeline/workflow_settings.hpp>
#include <asee/session/session_settings.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using asee::SettingInfo;

/// A setting's default as the docs print it: "0.004", "true", "tip", "-0.035 -0.015 -0.25".
template <class T>
std::string show_value(const T& v) {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_arithmetic_v<U>) {
    return asee::tool::show(static_cast<double>(v));
  } else if constexpr (std::is_base_of_v<Eigen::DenseBase<U>, U>) {
    return asee::tool::show(v);
  } else {
    return v.name(v.value);
  }
}

template <class T>
std::string show_range(const SettingInfo& info, const T& v) {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, bool>) {
    return "true, false";
  } else if constexpr (std::is_arithmetic_v<U> || std::is_base_of_v<Eigen::DenseBase<U>, U>) {
    return to_string(info.range);
  } else {
    return v.names;
  }
}

/// Markdown table cell text: '|' escaped.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

struct Markdown {
  template <class T>
  void operator()(const SettingInfo& info, const T& v) const {
    const std::string flag = info.flag ? "`--" + std::string(info.flag) + "`" : "";
    std::printf("| `%s` | %s | %s | %s | %s | %s |\n", info.key, flag.c_str(), cell(show_value(v)).c_str(), info.unit,
                cell(show_range(info, v)).c_str(), cell(info.what).c_str());
  }
};

/// Compares a launch file's <param name= value=> and <rosparam param=>[...]</rosparam> entries
/// with the defaults of the settings they name (a value from $(arg ...) is the caller's and is
/// skipped). Prints one line per difference and counts them.
struct LaunchCheck {
  std::map<std::string, std::string> values;  // key -> value as written (lists without brackets)
  int differences = 0;
  int compared = 0;

  static std::vector<double> numbers(const std::string& text) {
    std::vector<double> out;
    std::string t = text;
    for (char& c : t)
      if (c == ',' || c == '[' || c == ']') c = ' ';
    std::istringstream in(t);
    double v = 0;
    while (in >> v) out.push_back(v);
    return out;
  }

  template <class T>
  void operator()(const SettingInfo& info, const T& v) {
    const auto it = values.find(info.key);
    if (it == values.end() || it->second.find("$(") != std::string::npos) return;
    ++compared;
    using U = std::remove_cv_t<T>;
    bool same = true;
    if constexpr (std::is_same_v<U, bool>) {
      same = it->second == (v ? "true" : "false");
    } else if constexpr (std::is_arithmetic_v<U> || std::is_base_of_v<Eigen::DenseBase<U>, U>) {
      const std::vector<double> got = numbers(it->second);
      std::vector<double> want;
      if constexpr (std::is_arithmetic_v<U>) {
        want.push_back(static_cast<double>(v));
      } else {
        for (Eigen::Index i = 0; i < v.size(); ++i) want.push_back(static_cast<double>(v(i)));
      }
      same = got.size() == want.size();
      // Written to about 7 digits (a float default printed as the launch file gives it).
      for (std::size_t i = 0; same && i < want.size(); ++i)
        same = std::fabs(got[i] - want[i]) <= 1e-6 * std::max(1.0, std::fabs(want[i]));
    } else {
      same = it->second == v.name(v.value);
    }
    if (!same) {
      ++differences;
      std::printf("%s: the launch file says %s, the library's default is %s\n", info.key, it->second.c_str(),
                  show_value(v).c_str());
    }
  }
};

bool read_launch(const std::string& path, LaunchCheck& check, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::regex param(R"re(<param\s+name="([^"]+)"\s+value="([^"]*)")re");
  const std::regex rosparam(R"re(<rosparam\s+param="([^"]+)"\s*>([^<]*)</rosparam>)re");
  for (std::sregex_iterator i(text.begin(), text.end(), param), e; i != e; ++i) check.values[(*i)[1]] = (*i)[2];
  for (std::sregex_iterator i(text.begin(), text.end(), rosparam), e; i != e; ++i) check.values[(*i)[1]] = (*i)[2];
  return true;
}

/// Hands every setting of the four tables, at its default, to `row`; with `titles`, each table
/// is headed as docs/settings.md heads it.
template <class Row>
void tables(Row& row, bool titles) {
  const asee::PerceptionPipeline<> perception;
  const asee::ProbeControllerSettings<double> controller;
  const asee::WorkflowSettings workflow;
  const asee::SessionSettings session;
  auto head = [titles](const char* title, const char* where) {
    if (!titles) return;
    std::printf("\n## %s\n\n%s\n\n", title, where);
    std::printf("| key (ROS ~param) | flag | default | unit | valid | what (source) |\n|---|---|---|---|---|---|\n");
  };
  head("Perception", "`visit_perception_settings` (`include/asee/pipeline/perception_settings.hpp`); "
                     "flags: `asee_normal`; ROS: `asee_perception_node`.");
  asee::visit_perception_settings(perception, row);
  head("Control", "`visit_controller_settings` (`include/asee/control/controller_settings.hpp`); "
                  "ROS: `asee_control_node`.");
  asee::visit_controller_settings(controller, row);
  head("Workflow", "`visit_workflow_settings` (`include/asee/pipeline/workflow_settings.hpp`); "
                   "`asee::Pipeline`'s workflow at the frame rate (the ROS control node runs the scan session).");
  asee::visit_workflow_settings(workflow, row);
  head("Scan session", "`visit_session_settings` (`include/asee/session/session_settings.hpp`); "
                       "flags: `asee_franka`; ROS: `asee_control_node`.");
  asee::visit_session_settings(session, row);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"asee_settings: every asee setting from its one description", "asee_settings"};
  asee::tool::configure(app);
  std::string check_launch;
  app.add_option("--check-launch", check_launch,
                 "compare a launch file's parameters with the library's defaults; exit 1 on any difference")
      ->type_name("FILE");
  asee::tool::parse(app, argc, argv);
  if (!check_launch.empty()) {
    LaunchCheck check;
    std::string error;
    if (!read_launch(check_launch, check, error)) asee::tool::fail("asee_settings", error);
    tables(check, false);
    std::printf("%s: %d setting(s) compared, %d differ from the library's defaults\n", check_launch.c_str(),
                check.compared, check.differences);
    return check.differences == 0 && check.compared > 0 ? 0 : 1;
  }
  std::printf("# Settings\n\n"
              "Generated by `asee_settings` from the settings' one description: each setting's key, flag, "
              "default, unit and valid range as the library declares it (`cmake --build build --target "
              "settings_doc` rewrites this file; the test `docs.settings_current` fails when it is stale). "
              "`validate_perception`, `validate` (controller), `validate_workflow` and `validate_session` (the "
              "1 kHz session's, with the controller's) check the ranges and the rules between settings; the tools and the ROS nodes refuse settings they reject, with its "
              "one-line message. The rig's transforms are not settings: see "
              "[perception.md](perception.md) and `rig.json`.\n");
  Markdown markdown;
  tables(markdown, true);
  return 0;
}
