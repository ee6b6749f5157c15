// FitHinge (core/calibration/hinge.hpp).
#include "core/calibration/hinge.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/calibration/measurement_checks.hpp"

namespace twinbench {

HingeResult FitHinge(const std::vector<Eigen::Isometry3d>& T_art_target,
                     const std::vector<double>& angles) {
  const std::size_t n = T_art_target.size();
  if (n < 3)
    throw std::invalid_argument("FitHinge: needs at least 3 poses, got " + std::to_string(n));
  if (angles.size() != n) {
    throw std::invalid_argument("FitHinge: " + std::to_string(n) + " poses but " +
                                std::to_string(angles.size()) + " angles");
  }
  RequireRigidPoses(T_art_target, "FitHinge", "T_art_target");
  for (double a : angles) {
    if (!std::isfinite(a)) throw std::invalid_argument("FitHinge: an angle is not finite");
  }
  HingeResult h;
  const auto [lo, hi] = std::minmax_element(angles.begin(), angles.end());
  h.swept = *hi - *lo;
  if (h.swept < 10.0 * M_PI / 180.0) {
    throw std::invalid_argument("FitHinge: the joint turns " +
                                std::to_string(h.swept * 180 / M_PI) +
                                " deg; at least 10 deg are needed for its axis");
  }
  // The reference: the pose at the smallest angle; every motion from it.
  const std::size_t ref = static_cast<std::size_t>(lo - angles.begin());
  const Eigen::Isometry3d T0_inv = T_art_target[ref].inverse();
  Eigen::MatrixXd A(3 * (n - 1), 3);
  Eigen::VectorXd b(3 * (n - 1));
  std::vector<Eigen::Vector3d> axes;
  std::vector<double> weights;
  int row = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k == ref) continue;
    const Eigen::Isometry3d M = T_art_target[k] * T0_inv;  // the motion, tracker frame
    A.block<3, 3>(3 * row, 0) = M.linear() - Eigen::Matrix3d::Identity();
    b.segment<3>(3 * row) = -M.translation();
    ++row;
    const Eigen::AngleAxisd aa(M.linear());
    // Signed so that the commanded turn from the reference is positive about it.
    const double turn = angles[k] - angles[ref];
    Eigen::Vector3d axis = aa.axis();
    if ((aa.angle() > 0.0) != (std::remainder(turn, 2.0 * M_PI) > 0.0)) axis = -axis;
    axes.push_back(axis);
    weights.push_back(std::sin(std::min(aa.angle(), M_PI_2)));  // short turns say little
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < axes.size(); ++k) mean += weights[k] * axes[k];
  if (mean.norm() < 1e-12) throw std::invalid_argument("FitHinge: the poses do not turn");
  h.axis = mean.normalized();
  double spread = 0.0;
  for (const Eigen::Vector3d& a : axes) {
    const double angle = std::acos(std::clamp(a.dot(h.axis), -1.0, 1.0));
    spread += angle * angle;
  }
  h.axis_spread = std::sqrt(spread / axes.size());
  // A point on the axis: the minimum-norm solution, rank 2 (a hinge leaves the axis free).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d s = svd.singularValues();
  h.rank = static_cast<int>((s.array() > 1e-9 * s[0]).count());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    if (s[k] > 1e-9 * s[0] && k < 2) {
      c += svd.matrixV().col(k) * (svd.matrixU().col(k).dot(b) / s[k]);
    }
  }
  // The circle's centre: the point on the axis level with the targets' centroid.
  const std::vector<Eigen::Vector3d> p = Positions(T_art_target);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : p) centroid += q / static_cast<double>(n);
  h.p_art_centre = c + (centroid - c).dot(h.axis) * h.axis;
  std::vector<double> r;
  double along = 0.0;
  for (const Eigen::Vector3d& q : p) {
    const Eigen::Vector3d d = q - h.p_art_centre;
    const double a = d.dot(h.axis);
    along += a * a;
    r.push_back((d - a * h.axis).norm());
  }
  for (double v : r) h.radius += v / static_cast<double>(n);
  for (double v : r) h.radial_rms += (v - h.radius) * (v - h.radius) / static_cast<double>(n);
  h.radial_rms = std::sqrt(h.radial_rms);
  h.planar_rms = std::sqrt(along / static_cast<double>(n));
  // The measured turn about the axis against the commanded one.
  double angle_sq = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::AngleAxisd aa((T_art_target[k] * T0_inv).linear());
    const double measured = aa.angle() * (aa.axis().dot(h.axis) >= 0.0 ? 1.0 : -1.0);
    const double e = std::remainder(measured - (angles[k] - angles[ref]), 2.0 * M_PI);
    angle_sq += e * e;
  }
  h.angle_rms = std::sqrt(angle_sq / static_cast<double>(n));
  return h;
}

}  // namespace twinbench
