#pragma once
// A urdfdom pose as an Eigen transform, for the sim files that read URDFs with urdfdom
// (urdf_kinematics, urdf_tree). Internal: includes urdfdom's headers.

#include <urdf_model/pose.h>

#include <Eigen/Geometry>

namespace twinbench {

inline Eigen::Isometry3d PoseFromUrdf(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

}  // namespace twinbench
