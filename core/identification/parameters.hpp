#pragma once
// The kinematic parameters the identification can estimate, with their identity: a group
// (joint offsets, stiffness, docking, extrinsics, TCP frame, link lengths) and an index in
// it (a joint, or an axis of a rigid frame). Everything a parameter is — its name and unit
// for printing, its typical size, how it changes the model, its tolerance and its true
// value on the twin — comes from the one table of groups in parameters.cpp; adding a group
// means adding its enumerator here and its row there.

#include <Eigen/Geometry>
#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_kinematics.hpp"

namespace twinbench {

/// In the order of the identification's Jacobian columns: of a confounded set the
/// identifiability check keeps the earlier group (the robot's own parameters before the
/// TCP-frame correction, which stands for the measurement's bias).
enum class ParameterGroup {
  kJointOffsets,  ///< 7: link angle - motor angle (rad)
  kStiffness,     ///< 7: estimated as the compliance 1/K (rad/Nm), reported as K (Nm/rad)
  kDocking,       ///< 6: T_torso_armbase correction, translation (m) and rotation vector (rad)
  kExtrinsics,    ///< 6: T_head_sensor correction
  kTcp,           ///< 6: T_flange_tcp correction (a hand model's origin error)
  kLinkLengths,   ///< 14: DH d errors (index 0-6), then a errors (7-13), m
};
inline constexpr int kParameterGroupCount = 6;

/// What a parameter measures: decides its unit and which tolerance applies.
enum class ParameterQuantity { kJointAngle, kStiffness, kTranslation, kRotation, kLength };

struct ParameterId {
  ParameterGroup group = ParameterGroup::kJointOffsets;
  /// The joint (0-6) of offsets and stiffness; the axis of a rigid frame (0-2 translation
  /// x y z, 3-5 rotation x y z); the DH row of a link length (0-6 d, 7-13 a).
  int index = 0;
  bool operator==(const ParameterId& o) const { return group == o.group && index == o.index; }
  bool operator!=(const ParameterId& o) const { return !(*this == o); }
};

/// Every group, in Jacobian order.
const std::array<ParameterGroup, kParameterGroupCount>& AllParameterGroups();
/// The group's name in scenarios and reports: joint_offsets, stiffness, docking, extrinsics,
/// tcp, link_lengths.
const char* ParameterGroupName(ParameterGroup group);
/// The group named `name`, or nullopt.
std::optional<ParameterGroup> ParseParameterGroup(const std::string& name);
/// "joint_offsets, stiffness, ...": every group's name, for messages.
std::string ParameterGroupNames();
/// How many parameters the group holds (7, 7, 6, 6, 6, 14).
int ParameterCount(ParameterGroup group);

/// For printing: "joint_offset_3", "stiffness_5", "docking_tx", "tcp_rz", "link_a_2".
std::string ParameterName(const ParameterId& id);
/// The unit of a reported value: deg, Nm/rad or mm.
const char* ParameterUnit(const ParameterId& id);
/// The parameter ParameterName gives `name`, or nullopt.
std::optional<ParameterId> ParseParameterName(const std::string& name);
ParameterQuantity QuantityOf(const ParameterId& id);
/// The arm joint (0-6) a joint or link parameter belongs to; -1 for a rigid frame's.
int JointOf(const ParameterId& id);

/// Which groups to estimate.
class IdentificationChoice {
 public:
  /// Joint offsets and stiffness.
  IdentificationChoice();
  IdentificationChoice(std::initializer_list<ParameterGroup> groups);
  static IdentificationChoice None();
  static IdentificationChoice All();
  bool Has(ParameterGroup group) const { return on_[static_cast<int>(group)]; }
  void Set(ParameterGroup group, bool on) { on_[static_cast<int>(group)] = on; }
  bool operator==(const IdentificationChoice& o) const { return on_ == o.on_; }

 private:
  std::array<bool, kParameterGroupCount> on_{};
};

/// The chosen parameters in the order IdentifyKinematics reports them.
std::vector<ParameterId> ChosenParameters(const IdentificationChoice& choice);
/// How many scalar parameters `choice` selects.
int ChosenParameterCount(const IdentificationChoice& choice);

/// The full parameter state: kinematic errors, compliance and TCP-frame correction.
struct KinematicParameters {
  KinematicErrors errors;
  ArmVector compliance = ArmVector::Zero();               ///< c = 1/K (rad/Nm)
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();  ///< T_flange_tcp correction
};

/// The parameters with no error: the nominal model and compliance 1/k_nominal.
KinematicParameters NominalParameters(const ArmVector& k_nominal);

/// The identification's internal unit of a parameter (its typical size: 1 mrad, 1 mm, 10 %
/// of a nominal compliance), the step its Jacobian column is scaled by.
double ParameterScale(const ParameterId& id, const ArmVector& k_nominal);
/// Adds x (in the state's SI unit: rad, m, rad/Nm) to the parameter in `p`.
void ApplyParameter(const ParameterId& id, double x, KinematicParameters& p);
/// Report units per state unit (1/deg-per-rad, 1e3 mm per m): a state change x is
/// x * ReportFactor in the report unit. Not for a stiffness (reported as K itself).
double ReportFactor(const ParameterId& id);

/// The tolerance of each quantity (SI), for judging estimates.
struct ParameterTolerances {
  double joint_angle = 0.02 * M_PI / 180.0;  ///< rad: joint offsets
  double stiffness_fraction = 0.05;          ///< of the true stiffness
  double translation = 0.5e-3;               ///< m: frame translations and link lengths
  double rotation = 0.05 * M_PI / 180.0;     ///< rad: frame rotations
};
/// The parameter's tolerance in its report unit; a stiffness's is the tolerated fraction of
/// `stiffness` (its truth when judging, 100 for a tolerance in percent).
double ParameterTolerance(const ParameterId& id, const ParameterTolerances& tolerances,
                          double stiffness);

/// The value the parameter has on a robot with these errors and stiffness, in its report
/// unit (a stiffness: the true K); nullopt for the TCP-frame correction, which stands for the
/// measurement's own bias and has no truth on the robot.
std::optional<double> TrueParameterValue(const ParameterId& id, const KinematicErrors& errors,
                                         const JointStiffness& stiffness);

}  // namespace twinbench
