#include "core/kinematics/robot_kinematics.hpp"

#include <cmath>

namespace twinbench {

std::array<DhRow, kArmDof> JustinRightArmDh() {
  // Table 4.1 (d, theta offset, a, alpha); alpha_4 = +pi/2, see models/README.md.
  return {{{0.0, 0.0, 0.0, 0.0},
           {0.0, 0.0, 0.0, M_PI_2},
           {0.40, -M_PI_2, 0.0, -M_PI_2},
           {0.0, 0.0, 0.0, M_PI_2},
           {0.39, -M_PI, 0.0, -M_PI_2},
           {0.0, M_PI_2, 0.0, M_PI_2},
           {0.0, -M_PI_2, 0.0, M_PI_2}}};
}

std::array<DhRow, kHeadDof> JustinHeadDh() {
  // Table 4.2.
  return {{{0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, -M_PI_2}}};
}

Eigen::Isometry3d ArmFlangeFk(const RobotKinematics& kin, const ArmVector& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kArmDof; ++i) T = T * DhTransform(kin.arm_dh[i], q[i]);
  return T;
}

Eigen::Isometry3d ArmTcpFk(const RobotKinematics& kin, const ArmVector& q) {
  return ArmFlangeFk(kin, q) * kin.T_flange_tcp;
}

Eigen::Isometry3d HeadFk(const RobotKinematics& kin, const Eigen::Vector2d& q) {
  return DhTransform(kin.head_dh[0], q[0]) * DhTransform(kin.head_dh[1], q[1]);
}

Eigen::Isometry3d TorsoFk(double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

RobotFrames ComputeFrames(const RobotKinematics& kin, const RobotConfiguration& config) {
  RobotFrames f;
  f.T_world_torso = TorsoFk(config.torso_yaw);
  const Eigen::Isometry3d T_headbase_head = HeadFk(kin, config.head);
  f.T_world_head = f.T_world_torso * kin.T_torso_headbase * T_headbase_head;
  f.T_world_sensor = f.T_world_head * kin.T_head_sensor;
  f.T_world_sensor_right = f.T_world_sensor * Eigen::Translation3d(kin.baseline, 0.0, 0.0);
  f.T_world_armbase = f.T_world_torso * kin.T_torso_armbase;
  f.T_world_tcp = f.T_world_armbase * ArmTcpFk(kin, config.arm);
  // Eq. 4.7: T_head_armbase = Th^-1 D, with D the docking from the head base to the arm base.
  f.T_head_armbase =
      T_headbase_head.inverse() * kin.T_torso_headbase.inverse() * kin.T_torso_armbase;
  f.T_sensor_tcp = f.T_world_sensor.inverse() * f.T_world_tcp;
  return f;
}

ArmChain::ArmChain(const RobotKinematics& kin) : kin_(kin) {
  for (int i = 0; i < kArmDof; ++i) {
    cos_alpha_[i] = std::cos(kin.arm_dh[i].alpha);
    sin_alpha_[i] = std::sin(kin.arm_dh[i].alpha);
  }
}

ArmJacobian ArmChain::FkAndJacobian(const ArmVector& q, Eigen::Isometry3d& T_armbase_tcp) const {
  // Joint i rotates about z of frame i (modified DH), located at frame i's origin. The
  // products in ArmFlangeFk's order, so the flange and the TCP are its poses bit for bit.
  std::array<Eigen::Isometry3d, kArmDof> frames;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kArmDof; ++i) {
    T = T * DhTransform(kin_.arm_dh[i], q[i], cos_alpha_[i], sin_alpha_[i]);
    frames[i] = T;
  }
  T_armbase_tcp = T * kin_.T_flange_tcp;
  const Eigen::Vector3d p_tcp = T_armbase_tcp.translation();
  ArmJacobian J;
  for (int i = 0; i < kArmDof; ++i) {
    const Eigen::Vector3d z = frames[i].linear().col(2);
    J.col(i).head<3>() = z.cross(p_tcp - frames[i].translation());
    J.col(i).tail<3>() = z;
  }
  return J;
}

ArmJacobian ArmTcpJacobian(const RobotKinematics& kin, const ArmVector& q) {
  Eigen::Isometry3d T_armbase_tcp;
  return ArmChain(kin).FkAndJacobian(q, T_armbase_tcp);
}

ArmJacobian ArmTcpBodyJacobian(const RobotKinematics& kin, const ArmVector& q) {
  // The pose and the Jacobian of one walk over the chain (ArmTcpFk's and ArmTcpJacobian's).
  Eigen::Isometry3d T_armbase_tcp;
  ArmJacobian J = ArmChain(kin).FkAndJacobian(q, T_armbase_tcp);
  const Eigen::Matrix3d R = T_armbase_tcp.linear();
  J.topRows<3>() = R.transpose() * J.topRows<3>();
  J.bottomRows<3>() = R.transpose() * J.bottomRows<3>();
  return J;
}

bool WithinArmLimits(const RobotKinematics& kin, const ArmVector& q, double tolerance) {
  return ((q.array() >= kin.arm_lower.array() - tolerance) &&
          (q.array() <= kin.arm_upper.array() + tolerance))
      .all();
}

}  // namespace twinbench
