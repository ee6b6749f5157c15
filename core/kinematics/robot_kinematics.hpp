#pragma once
// Kinematics of the twin's robot: torso yaw, pan-tilt head with a stereo sensor, and a
// 7-DOF right arm with a TCP, all in one value type so that the nominal model and the
// twin's true (perturbed) model are the same kind of thing.
//
// Frames (SI units): world -> torso (yaw about world z) -> head_base -> head (Eq. 4.8)
// -> sensor (T_head_sensor, the left camera's optical frame: x right, y down, z ahead);
// torso -> arm_base (docking) -> flange (Eq. 4.5) -> tcp.

#include <Eigen/Geometry>
#include <array>

#include "core/kinematics/dh.hpp"

namespace twinbench {

inline constexpr int kArmDof = 7;
inline constexpr int kHeadDof = 2;
using ArmVector = Eigen::Matrix<double, kArmDof, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, kArmDof>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct RobotKinematics {
  std::array<DhRow, kArmDof> arm_dh;    ///< Table 4.1
  std::array<DhRow, kHeadDof> head_dh;  ///< Table 4.2
  Eigen::Isometry3d T_torso_headbase = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_torso_armbase = Eigen::Isometry3d::Identity();  ///< docking
  Eigen::Isometry3d T_head_sensor = Eigen::Isometry3d::Identity();    ///< stereo extrinsics
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();     ///< virtual TCP frame
  double baseline = 0.05;  ///< right camera = sensor translated by +baseline along x (m)
  ArmVector arm_lower = ArmVector::Constant(-M_PI);  ///< joint limits (rad)
  ArmVector arm_upper = ArmVector::Constant(M_PI);
  Eigen::Vector2d head_lower = Eigen::Vector2d::Constant(-M_PI_2);
  Eigen::Vector2d head_upper = Eigen::Vector2d::Constant(M_PI_2);
};

/// Table 4.1 with alpha_4 = +pi/2 (DLR's later publication; see models/README.md) and
/// Table 4.2. The fixed transforms are left at identity: they come from the URDF.
std::array<DhRow, kArmDof> JustinRightArmDh();
std::array<DhRow, kHeadDof> JustinHeadDh();

/// Joint configuration of the whole robot (link-side angles, rad).
struct RobotConfiguration {
  double torso_yaw = 0.0;
  Eigen::Vector2d head = Eigen::Vector2d::Zero();  ///< pan, tilt
  ArmVector arm = ArmVector::Zero();
};

/// T_armbase_flange = T^1_0 ... T^7_6 (Eq. 4.5 without the TCP offset).
Eigen::Isometry3d ArmFlangeFk(const RobotKinematics& kin, const ArmVector& q);
/// T_armbase_tcp (Eq. 4.5 with the virtual TCP frame).
Eigen::Isometry3d ArmTcpFk(const RobotKinematics& kin, const ArmVector& q);
/// T_headbase_head = T^1_0 T^2_1 (Eq. 4.8).
Eigen::Isometry3d HeadFk(const RobotKinematics& kin, const Eigen::Vector2d& q);
/// T_world_torso for a torso yaw about world z.
Eigen::Isometry3d TorsoFk(double yaw);

/// Every frame the bench uses, for one configuration.
struct RobotFrames {
  Eigen::Isometry3d T_world_torso, T_world_head, T_world_sensor, T_world_sensor_right,
      T_world_armbase, T_world_tcp;
  Eigen::Isometry3d T_sensor_tcp;    ///< the TCP as the stereo sensor sees it (Eq. 4.10)
  Eigen::Isometry3d T_head_armbase;  ///< (Th)^-1 D (Eq. 4.7)
};
RobotFrames ComputeFrames(const RobotKinematics& kin, const RobotConfiguration& config);

/// Geometric Jacobian of the TCP in the arm base frame: [v; w] = J dq, v the TCP origin's
/// velocity, w the angular velocity, both in arm-base coordinates.
ArmJacobian ArmTcpJacobian(const RobotKinematics& kin, const ArmVector& q);

/// The arm's chain with each row's cos and sin of alpha computed once, for a loop that
/// evaluates it many times (the IK): T_armbase_tcp and the geometric Jacobian in one pass over
/// the chain, bit for bit what ArmTcpFk and ArmTcpJacobian give (those two walk it apart).
class ArmChain {
 public:
  explicit ArmChain(const RobotKinematics& kin);
  /// The Jacobian of q (ArmTcpJacobian's); `T_armbase_tcp` gets ArmTcpFk's pose.
  ArmJacobian FkAndJacobian(const ArmVector& q, Eigen::Isometry3d& T_armbase_tcp) const;

 private:
  const RobotKinematics& kin_;
  std::array<double, kArmDof> cos_alpha_, sin_alpha_;
};

/// Body Jacobian: the same twist expressed in the TCP frame.
ArmJacobian ArmTcpBodyJacobian(const RobotKinematics& kin, const ArmVector& q);

/// True when every arm joint is within its limits (inclusive, with a tolerance in rad).
bool WithinArmLimits(const RobotKinematics& kin, const ArmVector& q, double tolerance = 0.0);

}  // namespace twinbench
