#include "sim/urdf_tree.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "core/math/pose.hpp"
#include "sim/urdf_pose.hpp"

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

TreeLink LinkOf(const urdf::Link& l) {
  TreeLink out;
  out.name = l.name;
  if (l.inertial) {
    const urdf::Inertial& in = *l.inertial;
    const Eigen::Isometry3d T = PoseFromUrdf(in.origin);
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
  out.origin = PoseFromUrdf(j.parent_to_joint_origin_transform);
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

std::string Numbers(const Eigen::Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v.x() == 0.0 ? 0.0 : v.x(),
                v.y() == 0.0 ? 0.0 : v.y(), v.z() == 0.0 ? 0.0 : v.z());
  return buf;
}

void SetOrigin(TiXmlElement& joint, const Eigen::Isometry3d& T) {
  TiXmlElement* origin = joint.FirstChildElement("origin");
  if (origin == nullptr) {
    joint.InsertEndChild(TiXmlElement("origin"));
    origin = joint.FirstChildElement("origin");
  }
  origin->SetAttribute("xyz", Numbers(T.translation()));
  origin->SetAttribute("rpy", Numbers(RpyFromRotation(T.linear())));
}

TiXmlDocument ParseXml(const std::string& xml, const std::string& name) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw UrdfError(name + ": line " + std::to_string(doc.ErrorRow()) + ": " + doc.ErrorDesc());
  }
  return doc;
}

}  // namespace

std::string UrdfRobotName(const std::string& xml, const std::string& name) {
  const TiXmlDocument doc = ParseXml(xml, name);
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  const char* robot_name = robot != nullptr ? robot->Attribute("name") : nullptr;
  return robot_name != nullptr && *robot_name ? robot_name : "robot";
}

std::string RewriteUrdf(const std::string& xml, const std::string& name, const KinematicTree& tree,
                        const std::string& comment) {
  TiXmlDocument doc = ParseXml(xml, name);
  TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw UrdfError(name + ": no <robot> element");
  std::set<std::string> joints, links;
  for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* joint_name = j->Attribute("name");
    const std::optional<int> index =
        joint_name != nullptr ? tree.FindJoint(joint_name) : std::optional<int>();
    if (!index) {
      throw UrdfError(name + ": joint '" + (joint_name ? joint_name : "") +
                      "' is not in the calibrated model");
    }
    SetOrigin(*j, tree.joints()[*index].origin);
    joints.insert(joint_name);
  }
  for (TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    if (const char* link_name = l->Attribute("name")) links.insert(link_name);
  }
  for (const TreeLink& l : tree.links()) {
    if (links.count(l.name)) continue;
    TiXmlElement link("link");
    link.SetAttribute("name", l.name);
    robot->InsertEndChild(link);
  }
  for (const TreeJoint& j : tree.joints()) {
    if (joints.count(j.name)) continue;
    if (j.type != JointType::kFixed) {
      throw UrdfError(name + ": the calibrated model adds the moving joint '" + j.name + "'");
    }
    TiXmlElement joint("joint");
    joint.SetAttribute("name", j.name);
    joint.SetAttribute("type", "fixed");
    TiXmlElement parent("parent"), child("child");
    parent.SetAttribute("link", j.parent);
    child.SetAttribute("link", j.child);
    joint.InsertEndChild(parent);
    joint.InsertEndChild(child);
    SetOrigin(joint, j.origin);
    robot->InsertEndChild(joint);
  }
  if (!comment.empty()) {
    TiXmlComment c;
    c.SetValue((" " + comment + " ").c_str());
    if (robot->FirstChild() != nullptr) {
      robot->InsertBeforeChild(robot->FirstChild(), c);
    } else {
      robot->InsertEndChild(c);
    }
  }
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.Str();
}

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
