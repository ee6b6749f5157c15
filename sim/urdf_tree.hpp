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

/// The robot's name in a URDF (its <robot name=...>); "robot" when it has none.
std::string UrdfRobotName(const std::string& xml, const std::string& name);

/// `xml` (a URDF that ParseUrdfTree read as a tree of the same joints) with every joint's
/// origin replaced by `tree`'s (written to 17 significant digits, so that reading it back
/// gives the same transforms to ~1e-16), the joints and links `tree` has beyond it appended
/// (e.g. measured frames as fixed links), and `comment` as an XML comment after the
/// <robot> tag; everything else (visuals, collisions, inertials, limits, transmissions,
/// comments) kept as it was. Throws UrdfError naming `name` when the XML cannot be read or
/// a joint of it is not in `tree`.
std::string RewriteUrdf(const std::string& xml, const std::string& name, const KinematicTree& tree,
                        const std::string& comment);

}  // namespace twinbench
