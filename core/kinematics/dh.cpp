#include "core/kinematics/dh.hpp"

#include <cmath>

namespace twinbench {

Eigen::Isometry3d DhTransform(const DhRow& row, double q) {
  // Eq. 4.4 written out.
  const double th = q + row.theta_offset;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() << ct, -st, 0.0, row.a,       //
      st * ca, ct * ca, -sa, -sa * row.d,  //
      st * sa, ct * sa, ca, ca * row.d,    //
      0.0, 0.0, 0.0, 1.0;
  return T;
}

Eigen::Isometry3d DhFixedPart(const DhRow& row) { return DhTransform(row, 0.0); }

}  // namespace twinbench
