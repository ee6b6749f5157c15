#pragma once
// The twin: the robot as it truly is, in MuJoCo, beside the nominal model the bench
// believes. The true robot differs from the nominal one by injected errors (joint offsets,
// link lengths, docking, stereo extrinsics, gear stiffness K_true != K_nom, and optional
// lateral compliance that no DH model can express).
//
// Holding a pose (sim/twin.cpp): the joint controller targets the commanded link angles
// q_cmd as the robot itself estimates them (Eq. 4.6 with K_nom), so its motors settle at
// delta = q_cmd - tau / K_nom while the links truly sit at theta = delta + tau / K_true,
// with tau the gravity load of the posed true robot (from MuJoCo). The sensors report
// delta and tau with noise; the nominal side computes theta_nom = delta + tau / K_nom and
// its forward kinematics.

#include <array>
#include <random>
#include <string>
#include <vector>

#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_kinematics.hpp"
#include "core/math/pose.hpp"
#include "sim/mujoco_handles.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

struct EquilibriumSettings {
  int max_iterations = 100;
  double tolerance = 1e-13;  ///< rad, change of every link angle between iterations
};

/// Everything known about one held pose: the truth and what the robot measures.
struct HeldPose {
  RobotConfiguration commanded;  ///< head, torso and the controller's arm targets q_cmd
  RobotConfiguration truth;      ///< true link angles theta (in the joint's own coordinate)
  ArmVector motor_angles = ArmVector::Zero();  ///< delta, true
  ArmVector torques = ArmVector::Zero();       ///< tau = K_true (theta - delta), true (Nm)
  ArmVector measured_motor_angles = ArmVector::Zero();
  ArmVector measured_torques = ArmVector::Zero();
  RobotConfiguration nominal_estimate;  ///< theta_nom = delta_meas + tau_meas / K_nom
  /// Lateral deflection of each link about its joint frame's x and y axes (rad).
  std::array<Eigen::Vector2d, kArmDof> lateral{};
  int equilibrium_iterations = 0;
  bool equilibrium_converged = false;

  // The truth (from MuJoCo) and the nominal forward kinematics.
  Eigen::Isometry3d T_world_tcp_true, T_world_sensor_true, T_sensor_tcp_true;
  Eigen::Isometry3d T_world_tcp_fk, T_world_sensor_fk, T_sensor_tcp_fk;
  PoseError tcp_error_world;   ///< dT = TCP_true^-1 TCP_fk, both in world coordinates
  PoseError tcp_error_sensor;  ///< the same, each in its own (true / nominal) sensor frame
};

class Twin {
 public:
  /// Loads the MJCF, checks that it matches `nominal` (the same bodies and cameras) and
  /// writes the true geometry (nominal + errors) into the MuJoCo model.
  Twin(const std::string& mjcf_path, const RobotKinematics& nominal, const KinematicErrors& errors,
       const JointStiffness& stiffness, const SensorNoiseConfig& sensor_noise,
       const EquilibriumSettings& settings = {});

  /// Holds `commanded` under gravity; leaves the MuJoCo state at the held pose, ready to
  /// render. Sensor noise is drawn from `rng`. Throws std::invalid_argument for commanded
  /// angles outside the joint limits.
  HeldPose Hold(const RobotConfiguration& commanded, std::mt19937& rng);

  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const RobotKinematics& nominal() const { return nominal_; }
  /// The rigid part of the truth (no flexibility, no lateral compliance).
  const RobotKinematics& true_kinematics() const { return true_; }
  const JointStiffness& stiffness() const { return stiffness_; }

  /// Gravity torque on each arm joint (tau, Eq. 4.6 sign) at the current MuJoCo state.
  ArmVector GravityTorques() const;

  /// A payload held in the hand: a point mass (kg) at `offset_tcp` (m, in the TCP frame),
  /// added to the last link's mass and centre of mass for the holds that follow (0: the
  /// hand alone). It loads the joints more, so that their stiffness shows (an offset from
  /// the TCP loads the wrist); it is not rendered. Throws std::invalid_argument for a
  /// negative or non-finite mass or a non-finite offset.
  void SetPayload(double kg, const Eigen::Vector3d& offset_tcp = Eigen::Vector3d::Zero());
  double payload() const { return payload_; }

 private:
  void SetState(const RobotConfiguration& q, const std::array<Eigen::Vector2d, kArmDof>& lateral);
  std::array<Eigen::Vector2d, kArmDof> LateralDeflections() const;

  RobotKinematics nominal_, true_;
  JointStiffness stiffness_;
  SensorNoiseConfig sensor_noise_;
  EquilibriumSettings settings_;
  MjModelPtr model_;
  MjDataPtr data_;
  int torso_qpos_ = -1, torso_dof_ = -1;
  std::array<int, kHeadDof> head_qpos_{};
  std::array<int, kArmDof> arm_qpos_{}, arm_dof_{}, arm_body_{}, arm_joint_{};
  int tcp_site_ = -1, sensor_site_ = -1;
  double payload_ = 0.0;
  double hand_mass_ = 0.0;  ///< the last link's own mass and centre of mass
  Eigen::Vector3d hand_com_ = Eigen::Vector3d::Zero();
  std::vector<mjtByte> frames_;  ///< the compiled sameframe flags: body, geoms, sites
};

/// Sets up a twin from a parsed scenario (model files, errors, stiffness, sensor noise).
Twin MakeTwin(const Scenario& scenario);

/// The commanded configuration of one scenario pose: arm angles as given, or the IK
/// solution (nominal model) for the TCP target in the nominal sensor frame. Throws
/// std::runtime_error naming the pose when the IK finds no solution.
RobotConfiguration CommandedConfiguration(const Scenario& scenario, int pose_index,
                                          const RobotKinematics& nominal);

}  // namespace twinbench
