// SPDX-License-Identifier: MIT
// The example's names for the library's wait-free hand-over of the newest perception result
// (asee/session/perception_mailbox.hpp): the perception thread publishes, the 1 kHz callback reads.
#pragma once

#include "asee/session/perception_mailbox.hpp"

namespace asee_franka {

using asee::PerceptionMailbox;
using asee::PerceptionSnapshot;
using asee::TripleBuffer;

}  // namespace asee_franka
