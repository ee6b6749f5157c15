#include "sim/urdf_tree.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <sstream>

namespace twinbench {
namespace {

// urdfdom reports a parse error through console_bridge: collected while parsing, for the
// error's message, instead of printed.
class CollectErrors : public console_bridge::OutputHandler {
 public:
  CollectErrors() { console_bridge::useOutputHandler(this); }
  ~CollectErrors() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      text_ += (text_.empty() ? "" : "; ") + text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

TreeLink LinkOf(const urdf::Link& l) {
  TreeLink out;
  out.name = l.name;
  if (l.inertial) {
    const urdf::Inertial& in = *l.inertial;
    const Eigen::Isometry3d T = ToIsometry(in.origin);
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    out.inertial.mass = in.mass;
    out.inertial.com = T.translation();
    out.inertial.inertia = T.linear() * I * T.linear().transpose();  // in the link's axes
  }
  return out;
}

TreeJoint JointOf(const urdf::Joint& j, const std::string& name) {
  TreeJoint out;
  out.name = j.name;
  out.parent = j.parent_link_name;
  out.child = j.child_link_name;
  out.origin = ToIsometry(j.parent_to_joint_origin_transform);
  out.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::FIXED:
      out.type = JointType::kFixed;
      break;
    case urdf::Joint::REVOLUTE:
      out.type = JointType::kRevolute;
      break;
    case urdf::Joint::CONTINUOUS:
      out.type = JointType::kContinuous;
      break;
    case urdf::Joint::PRISMATIC:
      out.type = JointType::kPrismatic;
      break;
    default:
      throw UrdfError(name + ": joint '" + j.name +
                      "' is floating or planar; the bench models revolute, continuous, "
                      "prismatic and fixed joints");
  }
  if (j.limits && (out.type == JointType::kRevolute || out.type == JointType::kPrismatic)) {
    out.lower = j.limits->lower;
    out.upper = j.limits->upper;
  }
  if (j.mimic) out.mimic = Mimic{j.mimic->joint_name, j.mimic->multiplier, j.mimic->offset};
  return out;
}

}  // namespace

KinematicTree ParseUrdfTree(const std::string& xml, const std::string& name) {
  urdf::ModelInterfaceSharedPtr model;
  {
    CollectErrors errors;
    model = urdf::parseURDF(xml);
    if (!model) {
      throw UrdfError(name + ": not a valid URDF" +
                      (errors.text().empty() ? std::string() : " (" + errors.text() + ")"));
    }
  }
  std::vector<TreeLink> links;
  for (const auto& [link_name, link] : model->links_) links.push_back(LinkOf(*link));
  std::vector<TreeJoint> joints;
  for (const auto& [joint_name, joint] : model->joints_) joints.push_back(JointOf(*joint, name));
  try {
    return KinematicTree(std::move(links), std::move(joints));
  } catch (const std::invalid_argument& e) {
    throw UrdfError(name + ": " + e.what());
  }
}

KinematicTree LoadUrdfTree(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UrdfError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseUrdfTree(text.str(), path);
}

}  // namespace twinbench
