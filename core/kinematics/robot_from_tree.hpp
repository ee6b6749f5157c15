#pragma once
// A robot of the bench's structure read from any kinematic tree (a URDF): a torso joint, a
// pan-tilt head carrying the stereo sensor and a 7-joint arm carrying the TCP, each chain's
// joints modified DH rows (Eq. 4.3-4.4), named by the caller. What a dataset of a robot that
// is not the twin needs to run the campaign's per-pose evaluation and error model.

#include <array>
#include <string>

#include "core/kinematics/kinematic_tree.hpp"
#include "core/kinematics/robot_kinematics.hpp"

namespace twinbench {

/// Which of the tree's joints and links play which part.
struct RobotRoles {
  std::string torso_joint = "torso_yaw";
  std::array<std::string, kHeadDof> head_joints = {"head_pan", "head_tilt"};
  std::array<std::string, kArmDof> arm_joints = {"arm1", "arm2", "arm3", "arm4",
                                                 "arm5", "arm6", "arm7"};
  std::string camera_link = "sensor";  ///< the left camera's optical frame
  std::string tcp_link = "tcp";
};

/// The RobotKinematics of `tree`: each head and arm joint's origin as its DH row (its axis
/// must be its frame's +z, its parent the previous joint's child), the fixed transforms
/// torso -> head base, torso -> arm base, head -> camera and flange -> TCP from the link
/// poses at q = 0 (only fixed joints in between), the joint limits; `baseline` (m) as
/// given. Throws std::invalid_argument naming the joint or link and why the tree is not of
/// this structure (a joint or link missing, not revolute, off the chain, turning about
/// another axis, an origin that is no DH row, a moving joint where a fixed one must be).
RobotKinematics RobotKinematicsFromTree(const KinematicTree& tree, const RobotRoles& roles,
                                        double baseline);

}  // namespace twinbench
