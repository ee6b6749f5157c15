#include "core/calibration/measurement_checks.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace twinbench {

PointSpread ComputePointSpread(const std::vector<Eigen::Vector3d>& points) {
  PointSpread spread;
  if (points.empty()) return spread;
  for (const auto& p : points) spread.centroid += p;
  spread.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - spread.centroid;
    covariance += d * d.transpose();
  }
  covariance /= static_cast<double>(points.size());
  // Eigen returns ascending eigenvalues; store them descending.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  for (int k = 0; k < 3; ++k) {
    spread.rms(k) = std::sqrt(std::max(0.0, eig.eigenvalues()(2 - k)));
    spread.axes.col(k) = eig.eigenvectors().col(2 - k);
  }
  spread.total_rms = std::sqrt(std::max(0.0, covariance.trace()));
  return spread;
}

void RequireFinitePoints(const std::vector<Eigen::Vector3d>& points, const std::string& function,
                         const std::string& name) {
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite()) {
      throw std::invalid_argument(function + ": " + name + "[" + std::to_string(k) +
                                  "] has a non-finite coordinate (NaN or inf)");
    }
  }
}

void RequireRigidPoses(const std::vector<Eigen::Isometry3d>& poses, const std::string& function,
                       const std::string& name) {
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const std::string where = function + ": " + name + "[" + std::to_string(k) + "]";
    if (!poses[k].matrix().allFinite()) {
      throw std::invalid_argument(where + " has a non-finite entry (NaN or inf)");
    }
    const Eigen::Matrix3d R = poses[k].linear();
    const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
    if (orthogonality > 1e-6 || R.determinant() <= 0.0) {
      throw std::invalid_argument(
          where + " is not a rigid pose: |R^T R - I| = " + std::to_string(orthogonality) +
          ", det R = " + std::to_string(R.determinant()) + "; expected a rotation");
    }
  }
}

std::vector<Eigen::Vector3d> Positions(const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(poses.size());
  for (const auto& T : poses) p.push_back(T.translation());
  return p;
}

}  // namespace twinbench
