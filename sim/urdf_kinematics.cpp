#include "sim/urdf_kinematics.hpp"

#include <urdf_parser/urdf_parser.h>

#include <stdexcept>

#include "sim/urdf_pose.hpp"

namespace twinbench {

namespace {

bool Near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < tol;
}

}  // namespace

struct UrdfKinematics::Impl {
  std::string path;
  urdf::ModelInterfaceSharedPtr model;

  urdf::JointConstSharedPtr Joint(const std::string& name) const {
    auto j = model->getJoint(name);
    if (!j) throw std::runtime_error(path + ": no joint named '" + name + "'");
    return j;
  }
};

UrdfKinematics::UrdfKinematics(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
UrdfKinematics::~UrdfKinematics() = default;
UrdfKinematics::UrdfKinematics(UrdfKinematics&&) noexcept = default;
UrdfKinematics& UrdfKinematics::operator=(UrdfKinematics&&) noexcept = default;
const std::string& UrdfKinematics::path() const { return impl_->path; }

UrdfKinematics UrdfKinematics::Load(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->model = urdf::parseURDFFile(path);
  if (!impl->model) throw std::runtime_error(path + ": could not read or parse the URDF");
  return UrdfKinematics(std::move(impl));
}

Eigen::Isometry3d UrdfKinematics::LinkPose(const std::string& link,
                                           const std::map<std::string, double>& joints) const {
  auto l = impl_->model->getLink(link);
  if (!l) throw std::runtime_error(impl_->path + ": no link named '" + link + "'");
  // Walk up to the root, composing parent_T_child = origin * Rot(axis, q).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  while (l->parent_joint) {
    const auto& j = *l->parent_joint;
    Eigen::Isometry3d step = PoseFromUrdf(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
      const auto it = joints.find(j.name);
      const double q = it == joints.end() ? 0.0 : it->second;
      const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      step = step * Eigen::AngleAxisd(q, axis.normalized());
    } else if (j.type != urdf::Joint::FIXED) {
      throw std::runtime_error(impl_->path + ": joint '" + j.name +
                               "' has a type the bench does not model (revolute/fixed only)");
    }
    T = step * T;
    l = l->getParent();
  }
  return T;
}

Eigen::Isometry3d UrdfKinematics::JointOrigin(const std::string& joint) const {
  return PoseFromUrdf(impl_->Joint(joint)->parent_to_joint_origin_transform);
}

std::pair<double, double> UrdfKinematics::JointLimits(const std::string& joint) const {
  const auto j = impl_->Joint(joint);
  if (!j->limits) throw std::runtime_error(impl_->path + ": joint '" + joint + "' has no limits");
  return {j->limits->lower, j->limits->upper};
}

RobotKinematics NominalKinematicsFromUrdf(const UrdfKinematics& urdf) {
  RobotKinematics kin;
  kin.arm_dh = JustinRightArmDh();
  kin.head_dh = JustinHeadDh();
  kin.T_torso_headbase = urdf.JointOrigin("head_base_fixed");
  kin.T_torso_armbase = urdf.JointOrigin("arm_base_fixed");
  kin.T_head_sensor = urdf.JointOrigin("sensor_fixed");
  kin.T_flange_tcp = urdf.JointOrigin("tcp_fixed");
  kin.baseline = urdf.JointOrigin("sensor_right_fixed").translation().x();
  for (int i = 0; i < kArmDof; ++i) {
    const std::string name = "arm" + std::to_string(i + 1);
    if (!Near(urdf.JointOrigin(name), DhFixedPart(kin.arm_dh[i]), 1e-9)) {
      throw std::runtime_error(urdf.path() + ": joint '" + name + "' does not match row " +
                               std::to_string(i + 1) + " of the DH table (Table 4.1)");
    }
    std::tie(kin.arm_lower[i], kin.arm_upper[i]) = urdf.JointLimits(name);
  }
  const char* head_joints[kHeadDof] = {"head_pan", "head_tilt"};
  for (int i = 0; i < kHeadDof; ++i) {
    if (!Near(urdf.JointOrigin(head_joints[i]), DhFixedPart(kin.head_dh[i]), 1e-9)) {
      throw std::runtime_error(urdf.path() + ": joint '" + head_joints[i] +
                               "' does not match row " + std::to_string(i + 1) +
                               " of the head DH table (Table 4.2)");
    }
    std::tie(kin.head_lower[i], kin.head_upper[i]) = urdf.JointLimits(head_joints[i]);
  }
  return kin;
}

std::map<std::string, double> UrdfJointMap(const RobotConfiguration& config) {
  std::map<std::string, double> m{
      {"torso_yaw", config.torso_yaw}, {"head_pan", config.head[0]}, {"head_tilt", config.head[1]}};
  for (int i = 0; i < kArmDof; ++i) m["arm" + std::to_string(i + 1)] = config.arm[i];
  return m;
}

}  // namespace twinbench
