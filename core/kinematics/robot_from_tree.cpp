// RobotKinematicsFromTree (core/kinematics/robot_from_tree.hpp).
#include "core/kinematics/robot_from_tree.hpp"

#include <algorithm>
#include <stdexcept>

namespace twinbench {
namespace {

[[noreturn]] void Fail(const std::string& what) { throw std::invalid_argument(what); }

int Joint(const KinematicTree& tree, const std::string& name, const char* role) {
  const std::optional<int> j = tree.FindJoint(name);
  if (!j) Fail(std::string(role) + " joint '" + name + "': not in the robot");
  const TreeJoint& t = tree.joints()[*j];
  if (t.type != JointType::kRevolute && t.type != JointType::kContinuous) {
    Fail(std::string(role) + " joint '" + name + "': " + JointTypeName(t.type) + ", not revolute");
  }
  if (t.mimic) Fail(std::string(role) + " joint '" + name + "': a mimic joint");
  return *j;
}

int Link(const KinematicTree& tree, const std::string& name, const char* role) {
  const std::optional<int> l = tree.FindLink(name);
  if (!l) Fail(std::string(role) + " link '" + name + "': not in the robot");
  return *l;
}

// The joints on the way from `from` (a joint index, or -1: the root) to `link`, after
// `from`; throws when `from` is not on the way.
std::vector<int> After(const KinematicTree& tree, int from, int link, const std::string& what) {
  const std::vector<int> chain = tree.Chain(link);
  if (from < 0) return chain;
  const auto at = std::find(chain.begin(), chain.end(), from);
  if (at == chain.end()) {
    Fail(what + ": '" + tree.joints()[from].name + "' is not on the way from the root to '" +
         tree.links()[link].name + "'");
  }
  return std::vector<int>(at + 1, chain.end());
}

// `joints` (a DH chain, in order) one after the other: each the next's parent; their rows.
template <std::size_t N>
std::array<DhRow, N> Rows(const KinematicTree& tree, const std::array<int, N>& joints,
                          const char* role) {
  std::array<DhRow, N> rows;
  for (std::size_t k = 0; k < N; ++k) {
    const TreeJoint& j = tree.joints()[joints[k]];
    if (k > 0 && j.parent != tree.joints()[joints[k - 1]].child) {
      Fail(std::string(role) + " joint '" + j.name + "': its parent link '" + j.parent +
           "' is not the child of '" + tree.joints()[joints[k - 1]].name + "'");
    }
    if ((j.axis - Eigen::Vector3d::UnitZ()).norm() > 1e-9) {
      Fail(std::string(role) + " joint '" + j.name + "': turns about (" +
           std::to_string(j.axis.x()) + ", " + std::to_string(j.axis.y()) + ", " +
           std::to_string(j.axis.z()) + "), not its frame's z (a DH joint)");
    }
    const std::optional<DhRow> row = DhRowOf(j.origin);
    if (!row) {
      Fail(std::string(role) + " joint '" + j.name +
           "': its origin is no modified DH row (Rx(alpha) Tx(a) Rz(theta) Tz(d))");
    }
    rows[k] = *row;
  }
  return rows;
}

// The link poses' relative transform, after checking only fixed joints lie in `between`.
Eigen::Isometry3d Fixed(const KinematicTree& tree, const std::vector<Eigen::Isometry3d>& poses,
                        int from_link, int to_link, const std::vector<int>& between,
                        const std::string& what) {
  for (int j : between) {
    if (tree.joints()[j].type != JointType::kFixed) {
      Fail(what + ": joint '" + tree.joints()[j].name + "' moves, where only fixed joints may be");
    }
  }
  return poses[from_link].inverse() * poses[to_link];
}

}  // namespace

RobotKinematics RobotKinematicsFromTree(const KinematicTree& tree, const RobotRoles& roles,
                                        double baseline) {
  const int torso = Joint(tree, roles.torso_joint, "torso");
  std::array<int, kHeadDof> head;
  std::array<int, kArmDof> arm;
  for (int k = 0; k < kHeadDof; ++k) head[k] = Joint(tree, roles.head_joints[k], "head");
  for (int k = 0; k < kArmDof; ++k) arm[k] = Joint(tree, roles.arm_joints[k], "arm");
  const int camera = Link(tree, roles.camera_link, "camera");
  const int tcp = Link(tree, roles.tcp_link, "TCP");
  const auto& joints = tree.joints();
  auto child = [&](int j) { return tree.LinkIndex(joints[j].child); };
  auto parent = [&](int j) { return tree.LinkIndex(joints[j].parent); };

  RobotKinematics kin;
  kin.head_dh = Rows(tree, head, "head");
  kin.arm_dh = Rows(tree, arm, "arm");
  const std::vector<Eigen::Isometry3d> poses =
      tree.LinkPoses(Eigen::VectorXd::Zero(tree.NumVariables()));
  // torso -> head base -> pan ... tilt -> head -> camera; torso -> arm base -> arm1 ... arm7
  // -> flange -> TCP.
  const int torso_link = child(torso);
  const std::vector<int> to_pan = After(tree, torso, parent(head[0]), "head");
  kin.T_torso_headbase =
      Fixed(tree, poses, torso_link, parent(head[0]), to_pan, "torso to head base");
  const std::vector<int> to_camera = After(tree, head[kHeadDof - 1], camera, "camera");
  kin.T_head_sensor =
      Fixed(tree, poses, child(head[kHeadDof - 1]), camera, to_camera, "head to camera");
  const std::vector<int> to_arm = After(tree, torso, parent(arm[0]), "arm");
  kin.T_torso_armbase = Fixed(tree, poses, torso_link, parent(arm[0]), to_arm, "torso to arm base");
  const std::vector<int> to_tcp = After(tree, arm[kArmDof - 1], tcp, "TCP");
  kin.T_flange_tcp = Fixed(tree, poses, child(arm[kArmDof - 1]), tcp, to_tcp, "flange to TCP");
  kin.baseline = baseline;
  for (int k = 0; k < kArmDof; ++k) {
    kin.arm_lower[k] = joints[arm[k]].lower;
    kin.arm_upper[k] = joints[arm[k]].upper;
  }
  for (int k = 0; k < kHeadDof; ++k) {
    kin.head_lower[k] = joints[head[k]].lower;
    kin.head_upper[k] = joints[head[k]].upper;
  }
  return kin;
}

}  // namespace twinbench
