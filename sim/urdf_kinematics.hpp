#pragma once
// The nominal kinematics as URDF, read with urdfdom (MuJoCo is not needed to use it).

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "core/kinematics/robot_kinematics.hpp"

namespace twinbench {

/// A URDF kinematic tree with generic forward kinematics (joint origins and axes, walked
/// from the root): an oracle independent of the DH formulas.
class UrdfKinematics {
 public:
  /// Throws std::runtime_error naming the file when it cannot be read or parsed.
  static UrdfKinematics Load(const std::string& path);
  ~UrdfKinematics();
  UrdfKinematics(UrdfKinematics&&) noexcept;
  UrdfKinematics& operator=(UrdfKinematics&&) noexcept;

  /// Pose of `link` in the root link's frame; `joints` gives revolute joint angles (rad) by
  /// name, missing ones are 0. Throws std::runtime_error for an unknown link.
  Eigen::Isometry3d LinkPose(const std::string& link,
                             const std::map<std::string, double>& joints) const;
  /// The origin transform (parent link -> child link at zero angle) of a joint.
  Eigen::Isometry3d JointOrigin(const std::string& joint) const;
  /// (lower, upper) limits of a revolute joint (rad).
  std::pair<double, double> JointLimits(const std::string& joint) const;
  const std::string& path() const;

 private:
  struct Impl;
  explicit UrdfKinematics(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The bench's nominal model: DH rows of Table 4.1 / 4.2 (core), fixed transforms and joint
/// limits from the URDF. Throws std::runtime_error when the URDF's arm or head joints do not
/// match the DH rows to 1e-9 (the file would then describe a different robot).
RobotKinematics NominalKinematicsFromUrdf(const UrdfKinematics& urdf);

/// Joint-name map of a configuration, for UrdfKinematics::LinkPose.
std::map<std::string, double> UrdfJointMap(const RobotConfiguration& config);

}  // namespace twinbench
