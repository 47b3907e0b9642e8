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
#include "asee/calib/hand_eye.hpp"
#include "asee/metrics/angle.hpp"
#include "asee/metrics/chamfer.hpp"
#include "asee/metrics/cnr.hpp"
#include "asee/metrics/kd_tree.hpp"
#include "asee/metrics/response_time.hpp"
#include "asee/metrics/stats.hpp"
