// SPDX-License-Identifier: MIT
// What every perception stage returns: a status and the points that went in and came out.
#pragma once

#include "asee/core/status.hpp"

#include <cstddef>

namespace asee {

struct StageResult {
  Status status = Status::kOk;  ///< kOk, or why the output must not be used
  std::size_t points_in = 0;    ///< points offered to the stage (invalid pixels included)
  std::size_t points_out = 0;   ///< points the stage kept or produced
};

}  // namespace asee
