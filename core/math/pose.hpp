#pragma once
// Rigid-motion utilities: error tuples (SPEC "Marker tracker ground truth", Fig. 5.24),
// axis-angle, and rotation averaging by SVD projection (Eq. 4.13-4.17).

#include <Eigen/Geometry>
#include <vector>

namespace twinbench {

/// The error tuple between an estimated and a forward-kinematics pose of the same frame.
struct PoseError {
  Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();  ///< dT = T_est^-1 * T_fk
  double e_t = 0.0;                                      ///< |translation of dT| (m)
  double e_theta = 0.0;                                  ///< rotation angle of dT (rad), in [0, pi]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       ///< rotation axis of dT (unit)
};

/// dT = T_est^-1 T_fk; e_t = |t(dT)|, e_theta = angle of R(dT) (Eq. 5.46, 6.4).
PoseError ComputePoseError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_fk);

/// Rotation angle in [0, pi] of a rotation matrix, accurate for small and large angles.
double RotationAngle(const Eigen::Matrix3d& R);

/// Rotation vector (axis * angle) of R; the SO(3) logarithm.
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R);

/// Rotation matrix of a rotation vector; the SO(3) exponential.
Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w);

/// 6-vector [translation; rotation vector] taking `from` to `to` in the frame of `from`'s
/// parent: to ~= Exp(twist) * from for small errors.
Eigen::Matrix<double, 6, 1> PoseDifference(const Eigen::Isometry3d& from,
                                           const Eigen::Isometry3d& to);

/// Nearest rotation (Frobenius norm) to an arbitrary 3x3 matrix: U V^T of its SVD (Eq. 4.17),
/// with the sign fixed so that det = +1. Throws std::invalid_argument on a non-finite input.
Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& M);

/// Euclidean (chordal) mean of rotations: the SO(3) projection of the arithmetic mean
/// (Eq. 4.14-4.17). Throws std::invalid_argument on an empty set.
Eigen::Matrix3d AverageRotations(const std::vector<Eigen::Matrix3d>& rotations);

/// Eq. 4.13-4.17 for poses: the mean translation and AverageRotations of the rotations.
/// Throws std::invalid_argument on no poses.
Eigen::Isometry3d AveragePoses(const std::vector<Eigen::Isometry3d>& poses);

/// Pose from translation (m) and roll-pitch-yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// Roll-pitch-yaw (rad) of a rotation, inverse of the rotation part of PoseFromXyzRpy.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

}  // namespace twinbench
