// SPDX-License-Identifier: MIT
// asee/state's text for one ScanSession tick, written into a fixed buffer (no allocation):
//   "<state> status=<status> fault=<cause> perception=<last status> flags=<a,b|none>"
// with the session's state and fault cause (asee::to_string) and the tick's flags.
#pragma once

#include <asee/session/scan_session.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstring>

namespace asee_ros {

/// Writes the text into buf (always NUL-terminated, cut at n - 1 characters).
inline void session_state_text(const asee::SessionOutput& o, const char* perception, char* buf, std::size_t n) {
  char flags[160] = "";
  std::size_t len = 0;
  auto add = [&](bool on, const char* name) {
    if (!on) return;
    const int w = std::snprintf(flags + len, sizeof flags - len, "%s%s", len ? "," : "", name);
    if (w > 0) len = std::min(sizeof flags - 1, len + static_cast<std::size_t>(w));
  };
  const asee::SessionFlags& f = o.flags;
  add(f.force_cap, "force_cap");
  add(f.force_stale, "force_stale");
  add(f.perception_hold, "perception_hold");
  add(f.tilt_limited, "tilt_limited");
  add(f.frame_rejected, "frame_rejected");
  add(f.start_refused, "start_refused");
  add(o.guard.near_singular, "near_singular");
  add(o.guard.joint_limit, "joint_limit");
  std::snprintf(buf, n, "%s status=%s fault=%s perception=%s flags=%s", asee::to_string(o.state),
                asee::to_string(o.status), asee::to_string(o.fault), perception, len ? flags : "none");
}

}  // namespace asee_ros
