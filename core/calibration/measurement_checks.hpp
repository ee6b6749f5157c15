#pragma once
// Input checks shared by the calibration estimators (Sec. 5.2): finite, rigid measurements
// and the principal spread of a point set, from which the degeneracy tests of the sphere
// fit (coplanar points) and of the axis fit (collinear points) are made.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace twinbench {

/// Point sets whose rms distance from their centroid is below this (m) count as "all
/// measurements identical": a million times below the tracker's noise.
inline constexpr double kIdenticalSpreadM = 1e-9;

/// Centroid and principal rms extents of a point set.
struct PointSpread {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d rms = Eigen::Vector3d::Zero();  ///< rms extent along each axis, descending (m)
  Eigen::Matrix3d axes =
      Eigen::Matrix3d::Identity();  ///< principal directions (columns), same order
  double total_rms = 0.0;           ///< rms distance from the centroid (m)
};

/// Principal spread (eigen-decomposition of the covariance). Expects a non-empty, finite set.
PointSpread ComputePointSpread(const std::vector<Eigen::Vector3d>& points);

/// Throws std::invalid_argument "<function>: <name>[k] has a non-finite coordinate" for the first
/// non-finite point.
void RequireFinitePoints(const std::vector<Eigen::Vector3d>& points, const std::string& function,
                         const std::string& name);

/// Throws std::invalid_argument unless every pose is finite and its linear part a rotation
/// (|R^T R - I| <= 1e-6, det > 0).
void RequireRigidPoses(const std::vector<Eigen::Isometry3d>& poses, const std::string& function,
                       const std::string& name);

/// Positions (translations) of a set of poses.
std::vector<Eigen::Vector3d> Positions(const std::vector<Eigen::Isometry3d>& poses);

}  // namespace twinbench
