// SPDX-License-Identifier: MIT
// asee::instances: the one translation unit that compiles what include/asee/core/instances.hpp
// takes out of its consumers' (the surface fits' bodies, guard_tip_twist<double> and
// ScanSession's member functions).
#define ASEE_BUILDING_INSTANCES
#include "asee/control/joint_guard.hpp"
#include "asee/perception/surface_fits.hpp"
#include "asee/session/scan_session.hpp"

#if !defined(ASEE_USE_INSTANCES)
#error "cmake/instances.cpp is compiled by the asee_instances target, which defines ASEE_USE_INSTANCES"
#endif

namespace asee {

template Status guard_tip_twist<double>(const RobotModel&, const JointGuardSettings&, const Eigen::Matrix<double, 6, 7>&,
                                        const Eigen::Matrix<double, 7, 1>&, const Eigen::Matrix<double, 6, 1>&, bool,
                                        Eigen::Matrix<double, 7, 1>&, Eigen::Matrix<double, 6, 1>&, JointGuardReport&,
                                        bool, const Eigen::Matrix<double, 6, 1>&, const Eigen::Matrix<double, 7, 1>*);

}  // namespace asee
