#pragma once
// What makes the twin's true robot differ from the nominal model, and the nominal side's
// flexible-joint estimate (Eq. 4.6).

#include <Eigen/Geometry>

#include "core/kinematics/robot_kinematics.hpp"
#include "core/math/field_range.hpp"

namespace twinbench {

/// Geometric errors of the true robot against the nominal model. Zero = nominal.
struct KinematicErrors {
  ArmVector joint_offsets = ArmVector::Zero();  ///< true link angle - measured angle (rad)
  ArmVector d_errors = ArmVector::Zero();       ///< added to DH d_i (m)
  ArmVector a_errors = ArmVector::Zero();       ///< added to DH a_i (m)
  /// Docking error: T_torso_armbase_true = T_torso_armbase_nom * docking.
  Eigen::Isometry3d docking = Eigen::Isometry3d::Identity();
  /// Stereo extrinsic error: T_head_sensor_true = T_head_sensor_nom * extrinsics.
  Eigen::Isometry3d extrinsics = Eigen::Isometry3d::Identity();

  /// The scenario keys (errors.*, beside JointStiffness's).
  template <class Fields>
  void VisitFields(Fields& f) {
    const FieldRange offset_mm = AbsAtMost(100);
    f.Numbers("joint_offsets_deg", joint_offsets, AbsAtMost(10), kFieldRadPerDeg);
    f.Numbers("link_d_errors_mm", d_errors, AbsAtMost(50), kFieldMetrePerMm);
    f.Numbers("link_a_errors_mm", a_errors, AbsAtMost(50), kFieldMetrePerMm);
    f.Pose("docking", docking, "xyz_mm", kFieldMetrePerMm, {offset_mm, offset_mm, offset_mm},
           AbsAtMost(10), /*required=*/false);
    f.Pose("extrinsics", extrinsics, "xyz_mm", kFieldMetrePerMm, {offset_mm, offset_mm, offset_mm},
           AbsAtMost(10), /*required=*/false);
  }
};

/// The true robot's rigid kinematics: the nominal model with the errors applied.
RobotKinematics ApplyKinematicErrors(const RobotKinematics& nominal, const KinematicErrors& e);

/// Gear and lateral stiffness of the arm joints (Nm/rad).
struct JointStiffness {
  ArmVector k_nominal = ArmVector::Constant(1.0e4);  ///< what the nominal model believes
  ArmVector k_true = ArmVector::Constant(1.0e4);     ///< what the twin's joints have
  /// Lateral stiffness about the two axes orthogonal to each joint; 0 = perfectly rigid.
  ArmVector k_lateral = ArmVector::Zero();

  /// The scenario keys (errors.*, beside KinematicErrors's). An absent stiffness_true means
  /// the nominal model's stiffness is right.
  template <class Fields>
  void VisitFields(Fields& f) {
    const FieldRange gear = Closed(100, 1e7);
    f.Numbers("stiffness_nominal", k_nominal, gear);
    if (!f.Numbers("stiffness_true", k_true, gear)) k_true = k_nominal;
    f.Numbers("lateral_stiffness", k_lateral, ZeroOr(Closed(100, 1e8)));
  }
};

/// Eq. 4.6: theta_i = delta_i + tau_i / K_i, the link angle from motor angle and torque.
/// Torque sign: tau = K (theta - delta), the load the link puts on the gear.
ArmVector FlexibleJointLinkAngles(const ArmVector& motor_angles, const ArmVector& torques,
                                  const ArmVector& stiffness);

}  // namespace twinbench
