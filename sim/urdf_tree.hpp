#pragma once
// Any robot's URDF as a core KinematicTree (urdfdom): links with their inertials, revolute,
// continuous, prismatic and fixed joints with origins, axes, limits and mimics.

#include <stdexcept>
#include <string>

#include "core/kinematics/kinematic_tree.hpp"

namespace twinbench {

/// A URDF that cannot be used; the message names the file and the problem (urdfdom's own
/// message for a parse error).
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads and checks a URDF file. Throws UrdfError naming the file: unreadable, not a URDF,
/// a joint type the bench does not model (floating, planar), or a tree KinematicTree
/// rejects (a mimic cycle, a mimic of an unknown joint, two roots, ...).
KinematicTree LoadUrdfTree(const std::string& path);
/// The same from URDF text; `name` stands for the file in messages.
KinematicTree ParseUrdfTree(const std::string& xml, const std::string& name);

}  // namespace twinbench
