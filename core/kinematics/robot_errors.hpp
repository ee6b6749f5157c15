#pragma once
// What makes the twin's true robot differ from the nominal model, and the nominal side's
// flexible-joint estimate (Eq. 4.6).

#include <Eigen/Geometry>

#include "core/kinematics/robot_kinematics.hpp"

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
};

/// The true robot's rigid kinematics: the nominal model with the errors applied.
RobotKinematics ApplyKinematicErrors(const RobotKinematics& nominal, const KinematicErrors& e);

/// Gear and lateral stiffness of the arm joints (Nm/rad).
struct JointStiffness {
  ArmVector k_nominal = ArmVector::Constant(1.0e4);  ///< what the nominal model believes
  ArmVector k_true = ArmVector::Constant(1.0e4);     ///< what the twin's joints have
  /// Lateral stiffness about the two axes orthogonal to each joint; 0 = perfectly rigid.
  ArmVector k_lateral = ArmVector::Zero();
};

/// Eq. 4.6: theta_i = delta_i + tau_i / K_i, the link angle from motor angle and torque.
/// Torque sign: tau = K (theta - delta), the load the link puts on the gear.
ArmVector FlexibleJointLinkAngles(const ArmVector& motor_angles, const ArmVector& torques,
                                  const ArmVector& stiffness);

}  // namespace twinbench
