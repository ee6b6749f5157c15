#pragma once
// Attributing a campaign's TCP errors to joints (the thesis's Ch. 8 proposal): how much of
// the 6-D errors one joint's constant offset (its body-Jacobian column J_i) or its
// compliance (the column scaled by the joint's torque, tau_i J_i) explains on its own,
// through the nominal body Jacobian, with the errors scaled by the measurement sigmas.

#include <vector>

#include "core/identification/kinematic_identification.hpp"

namespace twinbench {

struct JointAttribution {
  /// Per joint, over all samples: the share (0-1) of the scaled errors' sum of squares that
  /// the least-squares fit of that one column explains; 0 when there is no error.
  ArmVector offset = ArmVector::Zero(), compliance = ArmVector::Zero();
  /// Per joint: the offset (rad) of that best single-column fit.
  ArmVector offset_value = ArmVector::Zero();
  /// Per sample: the same shares for that pose's error alone.
  std::vector<ArmVector> pose_offset, pose_compliance;
};

/// The errors are each sample's measured TCP against the nominal model's prediction (motor
/// angles plus tau / k_nominal); the Jacobian is the nominal body Jacobian at the same link
/// angles. Throws std::invalid_argument for a non-positive k_nominal or sigma.
JointAttribution AttributeToJoints(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const std::vector<IdentificationSample>& samples, double sigma_t,
                                   double sigma_rot);

}  // namespace twinbench
