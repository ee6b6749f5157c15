#pragma once
// Any robot's kinematics as a tree of links and joints (what a URDF describes): revolute,
// continuous, prismatic and fixed joints with limits, mimic joints (q = multiplier *
// q_master + offset), several chains from one root (two arms and a head on a torso), link
// inertials. Forward kinematics of every link, Jacobians of any point, the gravity load on
// every joint. Read from a URDF by sim/urdf_tree.hpp; the core never sees the file.

#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace twinbench {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };
/// fixed, revolute, continuous, prismatic (as in URDF).
const char* JointTypeName(JointType type);

struct Inertial {
  double mass = 0.0;                                  ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass in the link frame (m)
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the com, link axes (kg m^2)
};

struct TreeLink {
  std::string name;
  Inertial inertial;
};

/// A joint that follows another: q = multiplier * q_joint + offset.
struct Mimic {
  std::string joint;
  double multiplier = 1.0;
  double offset = 0.0;  ///< rad or m
};

struct TreeJoint {
  std::string name;
  JointType type = JointType::kFixed;
  std::string parent, child;  ///< link names
  /// T_parent_child at q = 0 (the URDF's joint origin).
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< in the child frame, unit
  double lower = -std::numeric_limits<double>::infinity();  ///< rad or m
  double upper = std::numeric_limits<double>::infinity();
  std::optional<Mimic> mimic;
};

class KinematicTree {
 public:
  /// Checks the tree: unique link and joint names, every joint's links known, one root (a
  /// link no joint has as child), no link with two parents, no loop, non-zero axes of
  /// movable joints, lower <= upper, mimics of known movable joints without a cycle.
  /// Throws std::invalid_argument naming the joint or link and the problem.
  KinematicTree(std::vector<TreeLink> links, std::vector<TreeJoint> joints);

  const std::vector<TreeLink>& links() const { return links_; }
  const std::vector<TreeJoint>& joints() const { return joints_; }
  int root() const { return root_; }
  /// The index of a link or joint by name; nullopt when there is none.
  std::optional<int> FindLink(const std::string& name) const;
  std::optional<int> FindJoint(const std::string& name) const;
  /// The same, throwing std::invalid_argument naming it when there is none.
  int LinkIndex(const std::string& name) const;
  int JointIndex(const std::string& name) const;

  /// The configuration's variables: the movable joints that are not mimics, in the order
  /// of the joints (joint indices).
  const std::vector<int>& variables() const { return variables_; }
  int NumVariables() const { return static_cast<int>(variables_.size()); }
  /// The variable of a joint; nullopt for a fixed or mimic joint.
  std::optional<int> VariableOf(int joint) const;

  /// Every joint's position for a configuration of NumVariables() values: mimic joints
  /// follow their master, fixed joints are 0. Throws std::invalid_argument on a wrong size.
  Eigen::VectorXd JointPositions(const Eigen::VectorXd& q) const;
  /// Every link's pose in the root frame.
  std::vector<Eigen::Isometry3d> LinkPoses(const Eigen::VectorXd& q) const;
  Eigen::Isometry3d LinkPose(int link, const Eigen::VectorXd& q) const;

  /// The joints from the root to `link`, root first.
  std::vector<int> Chain(int link) const;
  /// Geometric Jacobian (6 x NumVariables) of the point p fixed in `link` (in its frame):
  /// [v; w] in root coordinates, v the point's velocity, w the link's angular velocity. A
  /// mimic joint adds its multiplier times its column to its master's.
  Eigen::MatrixXd PointJacobian(int link, const Eigen::VectorXd& q,
                                const Eigen::Vector3d& p_link = Eigen::Vector3d::Zero()) const;
  /// The generalised force of gravity (`g_root`, m/s^2 in the root frame) on every variable
  /// from the links' masses, plus `extra_mass` kg at `p_extra` in link `extra_link` (-1:
  /// none): Q = sum J_v(com)^T m g. At rest the joints carry Q (Nm, N): the load tau of
  /// theta = delta + tau / K.
  Eigen::VectorXd GravityLoad(const Eigen::VectorXd& q, const Eigen::Vector3d& g_root,
                              int extra_link = -1, double extra_mass = 0.0,
                              const Eigen::Vector3d& p_extra = Eigen::Vector3d::Zero()) const;

  /// The joint's motion at position x: rotation about / translation along its axis (the
  /// identity for a fixed joint). T_parent_child = origin * Motion(x).
  Eigen::Isometry3d Motion(int joint, double x) const;

 private:
  std::vector<TreeLink> links_;
  std::vector<TreeJoint> joints_;
  int root_ = 0;
  std::vector<int> parent_joint_;              ///< per link, -1 for the root
  std::vector<int> parent_link_, child_link_;  ///< per joint
  std::vector<int> order_;                     ///< joints, every parent's before its children's
  std::vector<int> variables_;
  std::vector<int> variable_of_;  ///< per joint, -1 when none
  /// Per joint: the variable it moves with and the factor (itself 1, a mimic its chain's
  /// product), and the offset it adds.
  std::vector<int> driver_;
  std::vector<double> factor_, shift_;
};

}  // namespace twinbench
