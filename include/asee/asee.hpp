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
