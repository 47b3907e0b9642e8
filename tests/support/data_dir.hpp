// SPDX-License-Identifier: MIT
// Locating the shared real-data folder in tests: ASEE_DATA_DIR (relative paths resolve against
// ASEE_SOURCE_DIR). Tests skip with a message when it is unset or a file is missing:
//   auto p = asee_data_path("pcl/bun0.pcd");
//   if (!p) GTEST_SKIP() << asee_data_skip_reason("pcl/bun0.pcd");
#pragma once

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

/// The data folder named by ASEE_DATA_DIR, made absolute; nullopt when the variable is unset or empty.
inline std::optional<std::string> asee_data_dir() {
  const char* env = std::getenv("ASEE_DATA_DIR");
  if (env == nullptr || *env == '\0') return std::nullopt;
  std::filesystem::path p(env);
#ifdef ASEE_SOURCE_DIR
  if (p.is_relative()) p = std::filesystem::path(ASEE_SOURCE_DIR) / p;
#endif
  std::error_code ec;
  const std::filesystem::path n = std::filesystem::weakly_canonical(p, ec);
  return (ec ? p : n).string();
}

/// Absolute path of `relative` inside the data folder, if the folder is set and the file exists.
inline std::optional<std::string> asee_data_path(const std::string& relative) {
  const auto dir = asee_data_dir();
  if (!dir) return std::nullopt;
  const std::filesystem::path p = std::filesystem::path(*dir) / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
  return p.string();
}

/// Why asee_data_path(relative) gave nothing, for GTEST_SKIP().
inline std::string asee_data_skip_reason(const std::string& relative) {
  const auto dir = asee_data_dir();
  if (!dir) return "ASEE_DATA_DIR not set: skipping the real-data test on " + relative;
  return "ASEE_DATA_DIR=" + *dir + " has no " + relative + ": skipping";
}
