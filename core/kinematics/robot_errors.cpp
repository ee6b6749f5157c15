#include "core/kinematics/robot_errors.hpp"

#include <stdexcept>
#include <string>

namespace twinbench {

RobotKinematics ApplyKinematicErrors(const RobotKinematics& nominal, const KinematicErrors& e) {
  RobotKinematics t = nominal;
  for (int i = 0; i < kArmDof; ++i) {
    t.arm_dh[i].theta_offset += e.joint_offsets[i];
    t.arm_dh[i].d += e.d_errors[i];
    t.arm_dh[i].a += e.a_errors[i];
  }
  t.T_torso_armbase = nominal.T_torso_armbase * e.docking;
  t.T_head_sensor = nominal.T_head_sensor * e.extrinsics;
  return t;
}

ArmVector FlexibleJointLinkAngles(const ArmVector& motor_angles, const ArmVector& torques,
                                  const ArmVector& stiffness) {
  for (int i = 0; i < kArmDof; ++i) {
    if (!(stiffness[i] > 0.0)) {
      throw std::invalid_argument("FlexibleJointLinkAngles: stiffness of joint " +
                                  std::to_string(i + 1) + " is " + std::to_string(stiffness[i]) +
                                  ", expected > 0 Nm/rad");
    }
  }
  return motor_angles + torques.cwiseQuotient(stiffness);
}

}  // namespace twinbench
