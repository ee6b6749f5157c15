#include "core/math/pose.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace twinbench {

double RotationAngle(const Eigen::Matrix3d& R) {
  // atan2 of |sin| and cos is accurate near 0 and near pi, unlike acos of the trace.
  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * v.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d RotationExp(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

PoseError ComputePoseError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_fk) {
  PoseError e;
  e.dT = T_est.inverse() * T_fk;
  e.e_t = e.dT.translation().norm();
  e.e_theta = RotationAngle(e.dT.linear());
  const Eigen::AngleAxisd aa(e.dT.linear());
  if (e.e_theta > 0.0) e.axis = aa.axis();
  return e;
}

Eigen::Matrix<double, 6, 1> PoseDifference(const Eigen::Isometry3d& from,
                                           const Eigen::Isometry3d& to) {
  Eigen::Matrix<double, 6, 1> twist;
  twist.head<3>() = to.translation() - from.translation();
  twist.tail<3>() = RotationLog(to.linear() * from.linear().transpose());
  return twist;
}

Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& M) {
  if (!M.allFinite()) throw std::invalid_argument("ProjectToSO3: matrix has non-finite entries");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Matrix3d AverageRotations(const std::vector<Eigen::Matrix3d>& rotations) {
  if (rotations.empty()) throw std::invalid_argument("AverageRotations: empty set of rotations");
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (const auto& R : rotations) mean += R;  // Eq. 4.15
  mean /= static_cast<double>(rotations.size());
  return ProjectToSO3(mean);  // Eq. 4.17
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::cos(pitch) > 1e-12) {
    return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
  }
  return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
}

Eigen::Isometry3d AveragePoses(const std::vector<Eigen::Isometry3d>& poses) {
  if (poses.empty()) throw std::invalid_argument("AveragePoses: no poses");
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix3d> R;
  for (const auto& p : poses) {
    t += p.translation();
    R.push_back(p.linear());
  }
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.translation() = t / static_cast<double>(poses.size());
  mean.linear() = AverageRotations(R);
  return mean;
}

}  // namespace twinbench
