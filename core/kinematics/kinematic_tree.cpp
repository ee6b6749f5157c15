#include "core/kinematics/kinematic_tree.hpp"

#include <map>
#include <stdexcept>

namespace twinbench {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("KinematicTree: " + what);
}

bool Movable(JointType t) { return t != JointType::kFixed; }

}  // namespace

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed:
      return "fixed";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "unknown";
}

KinematicTree::KinematicTree(std::vector<TreeLink> links, std::vector<TreeJoint> joints)
    : links_(std::move(links)), joints_(std::move(joints)) {
  if (links_.empty()) Fail("no links");
  std::map<std::string, int> link_index, joint_index;
  for (std::size_t l = 0; l < links_.size(); ++l) {
    if (!link_index.emplace(links_[l].name, static_cast<int>(l)).second) {
      Fail("link '" + links_[l].name + "' twice");
    }
  }
  parent_joint_.assign(links_.size(), -1);
  parent_link_.assign(joints_.size(), -1);
  child_link_.assign(joints_.size(), -1);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    TreeJoint& jt = joints_[j];
    if (!joint_index.emplace(jt.name, static_cast<int>(j)).second) {
      Fail("joint '" + jt.name + "' twice");
    }
    for (const std::string* l : {&jt.parent, &jt.child}) {
      if (!link_index.count(*l)) Fail("joint '" + jt.name + "': no link '" + *l + "'");
    }
    const int child = link_index[jt.child];
    parent_link_[j] = link_index[jt.parent];
    child_link_[j] = child;
    if (parent_joint_[child] >= 0) {
      Fail("link '" + jt.child + "' is the child of joints '" + joints_[parent_joint_[child]].name +
           "' and '" + jt.name + "'");
    }
    parent_joint_[child] = static_cast<int>(j);
    if (Movable(jt.type)) {
      if (!jt.axis.allFinite() || jt.axis.norm() < 1e-12) {
        Fail("joint '" + jt.name + "': its axis is zero or not finite");
      }
      jt.axis.normalize();
    }
    if (!(jt.lower <= jt.upper)) Fail("joint '" + jt.name + "': lower limit above the upper");
    if (!jt.origin.matrix().allFinite()) Fail("joint '" + jt.name + "': origin not finite");
  }
  // One root; every link reached from it (which also rules out loops).
  std::vector<int> roots;
  for (std::size_t l = 0; l < links_.size(); ++l) {
    if (parent_joint_[l] < 0) roots.push_back(static_cast<int>(l));
  }
  if (roots.size() != 1) {
    std::string names;
    for (int r : roots) names += (names.empty() ? "" : ", ") + links_[r].name;
    Fail(roots.empty() ? std::string("no root link (a loop)")
                       : "more than one root link: " + names);
  }
  root_ = roots.front();
  std::vector<std::vector<int>> children(links_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    children[link_index[joints_[j].parent]].push_back(static_cast<int>(j));
  }
  std::vector<int> frontier = {root_};
  std::vector<bool> reached(links_.size(), false);
  reached[root_] = true;
  while (!frontier.empty()) {
    const int l = frontier.back();
    frontier.pop_back();
    for (int j : children[l]) {
      const int c = link_index[joints_[j].child];
      if (reached[c]) Fail("a loop through joint '" + joints_[j].name + "'");
      reached[c] = true;
      order_.push_back(j);
      frontier.push_back(c);
    }
  }
  for (std::size_t l = 0; l < links_.size(); ++l) {
    if (!reached[l]) Fail("link '" + links_[l].name + "' is on a loop, not below the root");
  }
  // Variables, and what drives each joint (mimics resolved along their chain).
  variable_of_.assign(joints_.size(), -1);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (Movable(joints_[j].type) && !joints_[j].mimic) {
      variable_of_[j] = static_cast<int>(variables_.size());
      variables_.push_back(static_cast<int>(j));
    }
  }
  driver_.assign(joints_.size(), -1);
  factor_.assign(joints_.size(), 0.0);
  shift_.assign(joints_.size(), 0.0);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (!Movable(joints_[j].type)) continue;
    int k = static_cast<int>(j);
    double factor = 1.0, shift = 0.0;
    for (std::size_t steps = 0; joints_[k].mimic; ++steps) {
      const Mimic& m = *joints_[k].mimic;
      if (steps > joints_.size()) Fail("joint '" + joints_[j].name + "': its mimics form a cycle");
      const auto master = joint_index.find(m.joint);
      if (master == joint_index.end()) {
        Fail("joint '" + joints_[k].name + "' mimics '" + m.joint + "', which is not a joint");
      }
      if (!Movable(joints_[master->second].type)) {
        Fail("joint '" + joints_[k].name + "' mimics the fixed joint '" + m.joint + "'");
      }
      shift += factor * m.offset;
      factor *= m.multiplier;
      k = master->second;
    }
    driver_[j] = variable_of_[k];
    factor_[j] = factor;
    shift_[j] = shift;
  }
}

std::optional<int> KinematicTree::FindLink(const std::string& name) const {
  for (std::size_t l = 0; l < links_.size(); ++l) {
    if (links_[l].name == name) return static_cast<int>(l);
  }
  return std::nullopt;
}

std::optional<int> KinematicTree::FindJoint(const std::string& name) const {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (joints_[j].name == name) return static_cast<int>(j);
  }
  return std::nullopt;
}

int KinematicTree::LinkIndex(const std::string& name) const {
  const std::optional<int> l = FindLink(name);
  if (!l) Fail("no link '" + name + "'");
  return *l;
}

int KinematicTree::JointIndex(const std::string& name) const {
  const std::optional<int> j = FindJoint(name);
  if (!j) Fail("no joint '" + name + "'");
  return *j;
}

std::optional<int> KinematicTree::VariableOf(int joint) const {
  const int v = variable_of_.at(joint);
  if (v < 0) return std::nullopt;
  return v;
}

Eigen::VectorXd KinematicTree::JointPositions(const Eigen::VectorXd& q) const {
  if (q.size() != NumVariables()) {
    Fail("a configuration of " + std::to_string(q.size()) + " values for " +
         std::to_string(NumVariables()) + " variables");
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints_.size()));
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (driver_[j] >= 0) x[j] = factor_[j] * q[driver_[j]] + shift_[j];
  }
  return x;
}

Eigen::Isometry3d KinematicTree::Motion(int joint, double x) const {
  const TreeJoint& j = joints_[joint];
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (j.type == JointType::kRevolute || j.type == JointType::kContinuous) {
    M.linear() = Eigen::AngleAxisd(x, j.axis).toRotationMatrix();
  } else if (j.type == JointType::kPrismatic) {
    M.translation() = x * j.axis;
  }
  return M;
}

std::vector<Eigen::Isometry3d> KinematicTree::LinkPoses(const Eigen::VectorXd& q) const {
  const Eigen::VectorXd x = JointPositions(q);
  std::vector<Eigen::Isometry3d> T(links_.size(), Eigen::Isometry3d::Identity());
  for (int j : order_) {
    T[child_link_[j]] = T[parent_link_[j]] * joints_[j].origin * Motion(j, x[j]);
  }
  return T;
}

Eigen::Isometry3d KinematicTree::LinkPose(int link, const Eigen::VectorXd& q) const {
  const Eigen::VectorXd x = JointPositions(q);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int j : Chain(link)) T = T * joints_[j].origin * Motion(j, x[j]);
  return T;
}

std::vector<int> KinematicTree::Chain(int link) const {
  std::vector<int> chain;
  for (int j = parent_joint_.at(link); j >= 0; j = parent_joint_[parent_link_[j]]) {
    chain.push_back(j);
  }
  return {chain.rbegin(), chain.rend()};
}

Eigen::MatrixXd KinematicTree::PointJacobian(int link, const Eigen::VectorXd& q,
                                             const Eigen::Vector3d& p_link) const {
  const Eigen::VectorXd x = JointPositions(q);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, NumVariables());
  const std::vector<int> chain = Chain(link);
  // The point and every joint frame along the chain, in the root frame.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> frames;
  for (int j : chain) {
    T = T * joints_[j].origin;
    frames.push_back(T);  // the joint frame before its own motion: the axis is fixed in it
    T = T * Motion(j, x[j]);
  }
  const Eigen::Vector3d p = T * p_link;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const int j = chain[k];
    if (driver_[j] < 0) continue;
    const Eigen::Vector3d axis = frames[k].linear() * joints_[j].axis;
    Eigen::Matrix<double, 6, 1> col = Eigen::Matrix<double, 6, 1>::Zero();
    if (joints_[j].type == JointType::kPrismatic) {
      col.head<3>() = axis;
    } else {
      col.head<3>() = axis.cross(p - frames[k].translation());
      col.tail<3>() = axis;
    }
    J.col(driver_[j]) += factor_[j] * col;
  }
  return J;
}

Eigen::VectorXd KinematicTree::GravityLoad(const Eigen::VectorXd& q, const Eigen::Vector3d& g_root,
                                           int extra_link, double extra_mass,
                                           const Eigen::Vector3d& p_extra) const {
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(NumVariables());
  for (std::size_t l = 0; l < links_.size(); ++l) {
    const Inertial& in = links_[l].inertial;
    if (in.mass <= 0.0) continue;
    Q +=
        PointJacobian(static_cast<int>(l), q, in.com).topRows<3>().transpose() * (in.mass * g_root);
  }
  if (extra_link >= 0 && extra_mass > 0.0) {
    Q += PointJacobian(extra_link, q, p_extra).topRows<3>().transpose() * (extra_mass * g_root);
  }
  return Q;
}

}  // namespace twinbench
