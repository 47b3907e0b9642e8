// SPDX-License-Identifier: MIT
// A robot's own URDF, read by urdfdom (Debian's liburdfdom-dev), as a KDL chain from one link to
// another: per joint a fixed segment to its origin and a segment turning about its axis.
#pragma once

#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <urdf_parser/urdf_parser.h>

namespace asee_test {

/// The chain root -> tip of the URDF file at `path` into `chain`; false with `error` when the
/// file does not parse, a link is missing, or a joint on the way is neither fixed nor revolute.
inline bool urdf_chain(const std::string& path, const std::string& root, const std::string& tip, KDL::Chain& chain,
                       std::string& error) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) {
    error = "urdfdom could not parse '" + path + "'";
    return false;
  }
  std::vector<urdf::JointConstSharedPtr> joints;  // tip to root
  for (urdf::LinkConstSharedPtr link = model->getLink(tip); link && link->name != root; link = link->getParent()) {
    if (!link->parent_joint) {
      error = "link '" + link->name + "' has no parent joint on the way to '" + root + "'";
      return false;
    }
    joints.push_back(link->parent_joint);
  }
  if (!model->getLink(tip) || !model->getLink(root)) {
    error = "no link '" + tip + "' or '" + root + "' in '" + path + "'";
    return false;
  }
  chain = KDL::Chain();
  for (auto it = joints.rbegin(); it != joints.rend(); ++it) {
    const urdf::Joint& j = **it;
    const urdf::Pose& o = j.parent_to_joint_origin_transform;
    const KDL::Frame origin(KDL::Rotation::Quaternion(o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w),
                            KDL::Vector(o.position.x, o.position.y, o.position.z));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), origin));
    if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
      const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
      chain.addSegment(KDL::Segment(KDL::Joint(j.name, KDL::Vector::Zero(), axis, KDL::Joint::RotAxis)));
    } else if (j.type != urdf::Joint::FIXED) {
      error = "joint '" + j.name + "' is neither fixed nor revolute";
      return false;
    }
  }
  return true;
}

}  // namespace asee_test
