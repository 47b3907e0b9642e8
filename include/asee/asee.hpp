// SPDX-License-Identifier: MIT
// Umbrella header: everything in asee that needs only Eigen. PCL users also include
// <asee/pcl/point_traits.hpp> (and the other headers of include/asee/pcl/).
#pragma once

#include "asee/version.hpp"
#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"
#include "asee/points/traits.hpp"
#include "asee/points/point_view.hpp"
#include "asee/points/organized_cloud.hpp"
#include "asee/control/moving_average.hpp"
#include "asee/control/orientation_law.hpp"
#include "asee/control/force_law.hpp"
#include "asee/control/safety.hpp"
#include "asee/control/teleop.hpp"
#include "asee/control/twist.hpp"
#include "asee/control/pseudoinverse.hpp"
#include "asee/control/panda_kinematics.hpp"
#include "asee/control/command_shaper.hpp"
#include "asee/control/probe_controller.hpp"
