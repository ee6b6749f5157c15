#include "core/identification/parameters.hpp"

#include <cmath>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// A rigid frame's parameter `axis` (0-2 translation, 3-5 rotation vector) of `T` moved by x:
// translations add, rotations right-multiply.
void MoveFrame(Eigen::Isometry3d& T, int axis, double x) {
  if (axis < 3) {
    T.translation()[axis] += x;
    return;
  }
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  w[axis - 3] = x;
  T.linear() = T.linear() * ExpSo3(w);
}

// A rigid frame's parameter in report units (mm, deg).
double FrameValue(const Eigen::Isometry3d& T, int axis) {
  return axis < 3 ? T.translation()[axis] * 1e3 : RotationLog(T.linear())[axis - 3] / kDeg;
}

std::string FrameName(const char* frame, int axis) {
  static const char* kAxes[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  return std::string(frame) + "_" + kAxes[axis];
}

ParameterQuantity FrameQuantity(int axis) {
  return axis < 3 ? ParameterQuantity::kTranslation : ParameterQuantity::kRotation;
}

// One group: everything its parameters are. The rows are in Jacobian order.
struct GroupRow {
  ParameterGroup group;
  const char* name;
  int count;
  std::string (*parameter_name)(int index);
  ParameterQuantity (*quantity)(int index);
  double (*scale)(int index, const ArmVector& k_nominal);
  void (*apply)(int index, double x, KinematicParameters& p);
  std::optional<double> (*truth)(int index, const KinematicErrors& e, const JointStiffness& k);
};

double Milli(int, const ArmVector&) { return 1e-3; }

const std::array<GroupRow, kParameterGroupCount> kGroups = {{
    {ParameterGroup::kJointOffsets, "joint_offsets", kArmDof,
     [](int i) { return "joint_offset_" + std::to_string(i + 1); },
     [](int) { return ParameterQuantity::kJointAngle; }, Milli,
     [](int i, double x, KinematicParameters& p) { p.errors.joint_offsets[i] += x; },
     [](int i, const KinematicErrors& e, const JointStiffness&) -> std::optional<double> {
       return e.joint_offsets[i] / kDeg;
     }},
    {ParameterGroup::kStiffness, "stiffness", kArmDof,
     [](int i) { return "stiffness_" + std::to_string(i + 1); },
     [](int) { return ParameterQuantity::kStiffness; },
     [](int i, const ArmVector& k) { return 0.1 / k[i]; },
     [](int i, double x, KinematicParameters& p) { p.compliance[i] += x; },
     [](int i, const KinematicErrors&, const JointStiffness& k) -> std::optional<double> {
       return k.k_true[i];
     }},
    {ParameterGroup::kDocking, "docking", 6, [](int a) { return FrameName("docking", a); },
     FrameQuantity, Milli,
     [](int a, double x, KinematicParameters& p) { MoveFrame(p.errors.docking, a, x); },
     [](int a, const KinematicErrors& e, const JointStiffness&) -> std::optional<double> {
       return FrameValue(e.docking, a);
     }},
    {ParameterGroup::kExtrinsics, "extrinsics", 6, [](int a) { return FrameName("extrinsics", a); },
     FrameQuantity, Milli,
     [](int a, double x, KinematicParameters& p) { MoveFrame(p.errors.extrinsics, a, x); },
     [](int a, const KinematicErrors& e, const JointStiffness&) -> std::optional<double> {
       return FrameValue(e.extrinsics, a);
     }},
    {ParameterGroup::kTcp, "tcp", 6, [](int a) { return FrameName("tcp", a); }, FrameQuantity,
     Milli, [](int a, double x, KinematicParameters& p) { MoveFrame(p.tcp, a, x); },
     [](int, const KinematicErrors&, const JointStiffness&) -> std::optional<double> {
       return std::nullopt;
     }},
    {ParameterGroup::kLinkLengths, "link_lengths", 2 * kArmDof,
     [](int i) {
       return std::string(i < kArmDof ? "link_d_" : "link_a_") + std::to_string(i % kArmDof + 1);
     },
     [](int) { return ParameterQuantity::kLength; }, Milli,
     [](int i, double x, KinematicParameters& p) {
       (i < kArmDof ? p.errors.d_errors : p.errors.a_errors)[i % kArmDof] += x;
     },
     [](int i, const KinematicErrors& e, const JointStiffness&) -> std::optional<double> {
       return (i < kArmDof ? e.d_errors : e.a_errors)[i % kArmDof] * 1e3;
     }},
}};

const GroupRow& Row(ParameterGroup group) {
  const int g = static_cast<int>(group);
  if (g < 0 || g >= kParameterGroupCount) throw std::invalid_argument("unknown parameter group");
  return kGroups[g];
}

const GroupRow& RowOf(const ParameterId& id) {
  const GroupRow& row = Row(id.group);
  if (id.index < 0 || id.index >= row.count) {
    throw std::invalid_argument(std::string("parameter index ") + std::to_string(id.index) +
                                " outside the " + row.name + " group (0-" +
                                std::to_string(row.count - 1) + ")");
  }
  return row;
}

}  // namespace

const std::array<ParameterGroup, kParameterGroupCount>& AllParameterGroups() {
  static const std::array<ParameterGroup, kParameterGroupCount> groups = [] {
    std::array<ParameterGroup, kParameterGroupCount> g;
    for (int k = 0; k < kParameterGroupCount; ++k) g[k] = kGroups[k].group;
    return g;
  }();
  return groups;
}

const char* ParameterGroupName(ParameterGroup group) { return Row(group).name; }

std::optional<ParameterGroup> ParseParameterGroup(const std::string& name) {
  for (const GroupRow& row : kGroups) {
    if (name == row.name) return row.group;
  }
  return std::nullopt;
}

std::string ParameterGroupNames() {
  std::string out;
  for (const GroupRow& row : kGroups) out += (out.empty() ? "" : ", ") + std::string(row.name);
  return out;
}

int ParameterCount(ParameterGroup group) { return Row(group).count; }

std::string ParameterName(const ParameterId& id) { return RowOf(id).parameter_name(id.index); }

std::optional<ParameterId> ParseParameterName(const std::string& name) {
  for (const GroupRow& row : kGroups) {
    for (int i = 0; i < row.count; ++i) {
      if (row.parameter_name(i) == name) return ParameterId{row.group, i};
    }
  }
  return std::nullopt;
}

ParameterQuantity QuantityOf(const ParameterId& id) { return RowOf(id).quantity(id.index); }

const char* ParameterUnit(const ParameterId& id) {
  switch (QuantityOf(id)) {
    case ParameterQuantity::kJointAngle:
    case ParameterQuantity::kRotation:
      return "deg";
    case ParameterQuantity::kStiffness:
      return "Nm/rad";
    case ParameterQuantity::kTranslation:
    case ParameterQuantity::kLength:
      return "mm";
  }
  return "";
}

int JointOf(const ParameterId& id) {
  RowOf(id);
  switch (id.group) {
    case ParameterGroup::kJointOffsets:
    case ParameterGroup::kStiffness:
      return id.index;
    case ParameterGroup::kLinkLengths:
      return id.index % kArmDof;
    default:
      return -1;
  }
}

IdentificationChoice::IdentificationChoice()
    : IdentificationChoice({ParameterGroup::kJointOffsets, ParameterGroup::kStiffness}) {}

IdentificationChoice::IdentificationChoice(std::initializer_list<ParameterGroup> groups) {
  for (ParameterGroup g : groups) Set(g, true);
}

IdentificationChoice IdentificationChoice::None() { return IdentificationChoice({}); }

IdentificationChoice IdentificationChoice::All() {
  IdentificationChoice c = None();
  for (ParameterGroup g : AllParameterGroups()) c.Set(g, true);
  return c;
}

std::vector<ParameterId> ChosenParameters(const IdentificationChoice& choice) {
  std::vector<ParameterId> out;
  for (const GroupRow& row : kGroups) {
    if (!choice.Has(row.group)) continue;
    for (int i = 0; i < row.count; ++i) out.push_back({row.group, i});
  }
  return out;
}

int ChosenParameterCount(const IdentificationChoice& choice) {
  return static_cast<int>(ChosenParameters(choice).size());
}

KinematicParameters NominalParameters(const ArmVector& k_nominal) {
  KinematicParameters p;
  p.compliance = k_nominal.cwiseInverse();
  return p;
}

double ParameterScale(const ParameterId& id, const ArmVector& k_nominal) {
  return RowOf(id).scale(id.index, k_nominal);
}

void ApplyParameter(const ParameterId& id, double x, KinematicParameters& p) {
  RowOf(id).apply(id.index, x, p);
}

double ReportFactor(const ParameterId& id) {
  switch (QuantityOf(id)) {
    case ParameterQuantity::kJointAngle:
    case ParameterQuantity::kRotation:
      return 1.0 / kDeg;
    case ParameterQuantity::kTranslation:
    case ParameterQuantity::kLength:
      return 1e3;
    case ParameterQuantity::kStiffness:
      break;
  }
  throw std::invalid_argument("ReportFactor: a stiffness is reported as K, not as a change");
}

double ParameterTolerance(const ParameterId& id, const ParameterTolerances& t, double stiffness) {
  switch (QuantityOf(id)) {
    case ParameterQuantity::kJointAngle:
      return t.joint_angle / kDeg;
    case ParameterQuantity::kStiffness:
      return t.stiffness_fraction * std::abs(stiffness);
    case ParameterQuantity::kRotation:
      return t.rotation / kDeg;
    case ParameterQuantity::kTranslation:
    case ParameterQuantity::kLength:
      return t.translation * 1e3;
  }
  return 0.0;
}

std::optional<double> TrueParameterValue(const ParameterId& id, const KinematicErrors& errors,
                                         const JointStiffness& stiffness) {
  return RowOf(id).truth(id.index, errors, stiffness);
}

}  // namespace twinbench
