// SPDX-License-Identifier: MIT
// The JSON type the tools write (asee_normal's last line, asee_handeye's result, the reference
// app's summaries). With nlohmann_json 3.9 or newer it is nlohmann::ordered_json, whose objects
// keep their keys in the order the tool sets them, the order the docs give. 3.7 and 3.8 (Ubuntu
// 20.04 / ROS Noetic: 3.7.3) have no ordered_json (it came in 3.9.0): there it is nlohmann::json,
// the same values with each object's keys in sorted order. A reader that looks keys up, as the
// tests do, sees no difference.
#pragma once

#include <nlohmann/json.hpp>

namespace asee::tool {

#if NLOHMANN_JSON_VERSION_MAJOR > 3 || (NLOHMANN_JSON_VERSION_MAJOR == 3 && NLOHMANN_JSON_VERSION_MINOR >= 9)
using Json = nlohmann::ordered_json;
#else
using Json = nlohmann::json;
#endif

}  // namespace asee::tool
