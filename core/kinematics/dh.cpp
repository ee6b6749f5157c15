#include "core/kinematics/dh.hpp"

#include <cmath>

namespace twinbench {

Eigen::Isometry3d DhTransform(const DhRow& row, double q) {
  return DhTransform(row, q, std::cos(row.alpha), std::sin(row.alpha));
}

Eigen::Isometry3d DhTransform(const DhRow& row, double q, double ca, double sa) {
  // Eq. 4.4 written out.
  const double th = q + row.theta_offset;
  const double ct = std::cos(th), st = std::sin(th);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() << ct, -st, 0.0, row.a,       //
      st * ca, ct * ca, -sa, -sa * row.d,  //
      st * sa, ct * sa, ca, ca * row.d,    //
      0.0, 0.0, 0.0, 1.0;
  return T;
}

Eigen::Isometry3d DhFixedPart(const DhRow& row) { return DhTransform(row, 0.0); }

std::optional<DhRow> DhRowOf(const Eigen::Isometry3d& origin, double tolerance) {
  const Eigen::Matrix3d R = origin.linear();
  const Eigen::Vector3d t = origin.translation();
  // z_i = Rx(alpha) e_z = (0, -sin alpha, cos alpha).
  if (std::abs(R(0, 2)) > tolerance) return std::nullopt;
  DhRow row;
  row.alpha = std::atan2(-R(1, 2), R(2, 2));
  // Rx(-alpha) R = Rz(theta).
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(-row.alpha, Eigen::Vector3d::UnitX()) * R;
  row.theta_offset = std::atan2(Rz(1, 0), Rz(0, 0));
  // t = (a, -sin alpha d, cos alpha d).
  row.a = t.x();
  const Eigen::Vector3d z(0.0, -std::sin(row.alpha), std::cos(row.alpha));
  row.d = t.dot(z);
  const Eigen::Isometry3d back = DhFixedPart(row);
  if ((back.matrix() - origin.matrix()).cwiseAbs().maxCoeff() > tolerance) {
    return std::nullopt;
  }
  return row;
}

}  // namespace twinbench
