#pragma once
// Inverse kinematics of the redundant 7-DOF arm on a RobotKinematics model.
//
// Damped least squares on the TCP pose error with a null-space pull toward a preferred
// configuration; the preferred configuration is drawn from the caller's seeded generator
// unless given, so that the same target reaches different, reproducible configurations
// (the thesis's Fig. 1.3). Restarts from seeded random configurations until one
// converges within the joint limits.

#include <Eigen/Geometry>
#include <optional>
#include <random>

#include "core/kinematics/robot_kinematics.hpp"

namespace twinbench {

struct IkSettings {
  int max_iterations = 300;           ///< per start
  int max_starts = 40;                ///< random starts before giving up
  double position_tolerance = 1e-10;  ///< m
  double rotation_tolerance = 1e-10;  ///< rad
  double max_step = 0.3;              ///< largest joint step per iteration (rad)
  double null_space_gain = 0.3;       ///< pull toward the preferred configuration
  double limit_margin = 1e-6;         ///< solutions stay this far inside the limits (rad)
};

struct IkResult {
  ArmVector q = ArmVector::Zero();  ///< solution (meaningful only when converged)
  bool converged = false;
  int iterations = 0;  ///< total over all starts
  int starts = 0;
  double position_error = 0.0;  ///< m, of the returned q
  double rotation_error = 0.0;  ///< rad, of the returned q
};

/// Solves T_armbase_tcp(q) = target. `preferred` biases the null space (drawn uniformly
/// within the limits from `rng` when absent). Non-convergence (an unreachable pose) is
/// reported in the result, never thrown; a non-finite target throws std::invalid_argument.
IkResult SolveArmIk(const RobotKinematics& kin, const Eigen::Isometry3d& T_armbase_tcp_target,
                    std::mt19937& rng, const IkSettings& settings = {},
                    const std::optional<ArmVector>& preferred = std::nullopt);

/// A configuration drawn uniformly within the joint limits.
ArmVector RandomArmConfiguration(const RobotKinematics& kin, std::mt19937& rng);

/// The whole robot drawn uniformly: the torso yaw in [-pi, pi], then the head and the arm
/// within their limits.
RobotConfiguration RandomRobotConfiguration(const RobotKinematics& kin, std::mt19937& rng);

}  // namespace twinbench
