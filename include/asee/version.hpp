// SPDX-License-Identifier: MIT
// Version of the asee library. CMake reads these three macros to set the package version.
#pragma once

#define ASEE_VERSION_MAJOR 0
#define ASEE_VERSION_MINOR 1
#define ASEE_VERSION_PATCH 0

#define ASEE_VERSION_STRING "0.1.0"

namespace asee {
/// Version as a single integer: major * 10000 + minor * 100 + patch.
inline constexpr int kVersion = ASEE_VERSION_MAJOR * 10000 + ASEE_VERSION_MINOR * 100 + ASEE_VERSION_PATCH;
}  // namespace asee
