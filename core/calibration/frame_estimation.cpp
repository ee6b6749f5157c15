#include "core/calibration/frame_estimation.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "core/calibration/measurement_checks.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

Eigen::Vector3d InnerUnit(InnerAxis inner) {
  return inner == InnerAxis::kX ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
}

// Seed of circle c from the settings' seed: independent streams per circle.
constexpr std::uint32_t kCircleStream = 0x41u;
std::uint32_t CircleSeed(std::uint32_t seed, int circle) {
  std::seed_seq seq{seed, static_cast<std::uint32_t>(circle), kCircleStream};
  std::uint32_t out = 0;
  seq.generate(&out, &out + 1);
  return out;
}

void RequireIncreasing(const std::vector<double>& angles, const std::string& fn,
                       const std::string& name) {
  for (std::size_t k = 0; k < angles.size(); ++k) {
    if (!std::isfinite(angles[k])) {
      throw std::invalid_argument(fn + ": " + name + "[" + std::to_string(k) + "] is not finite");
    }
    if (k > 0 && !(angles[k] > angles[k - 1])) {
      throw std::invalid_argument(fn + ": " + name + " must be strictly increasing, but [" +
                                  std::to_string(k) + "] = " + std::to_string(angles[k]) + " <= [" +
                                  std::to_string(k - 1) + "] = " + std::to_string(angles[k - 1]));
    }
  }
}

}  // namespace

Eigen::Matrix3d SphereJointRotation(double z_angle, double inner_angle, InnerAxis inner) {
  return (Eigen::AngleAxisd(z_angle, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(inner_angle, InnerUnit(inner)))
      .toRotationMatrix();
}

Eigen::Isometry3d FrameFromAxes(const Eigen::Vector3d& p_art_cor, const Eigen::Vector3d& aor_inner,
                                const Eigen::Vector3d& aor_z, double min_axes_angle,
                                InnerAxis inner) {
  const std::string fn = "FrameFromAxes";
  if (!p_art_cor.allFinite() || !aor_inner.allFinite() || !aor_z.allFinite()) {
    throw std::invalid_argument(fn + ": non-finite CoR or axis (NaN or inf)");
  }
  if (!(aor_inner.norm() > 1e-12) || !(aor_z.norm() > 1e-12)) {
    throw std::invalid_argument(fn + ": an axis has zero length; expected unit directions");
  }
  const Eigen::Vector3d z = aor_z.normalized();
  const double angle =
      std::atan2(aor_inner.normalized().cross(z).norm(), aor_inner.normalized().dot(z));
  if (angle < min_axes_angle || angle > M_PI - min_axes_angle) {
    throw std::invalid_argument(fn + ": the axes are " + std::to_string(angle * 180.0 / M_PI) +
                                " deg apart, expected within " +
                                std::to_string(90.0 - min_axes_angle * 180.0 / M_PI) +
                                " deg of 90 (wrongly assigned circles?)");
  }
  // Gram-Schmidt keeping z exactly: the inner axis loses its component along z.
  const Eigen::Vector3d a = (aor_inner - aor_inner.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  if (inner == InnerAxis::kX) {
    R.col(0) = a;
    R.col(1) = z.cross(a);  // Eq. 5.44: AoR_y = AoR_z x AoR_x
  } else {
    R.col(0) = a.cross(z);  // AoR_x = AoR_y x AoR_z
    R.col(1) = a;
  }
  R.col(2) = z;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;               // Eq. 5.39
  T.translation() = p_art_cor;  // Eq. 5.40-5.41
  return T;
}

MountingResult EstimateMountingTransform(const Eigen::Isometry3d& T_art_joint,
                                         const std::vector<Eigen::Isometry3d>& T_art_target,
                                         const std::vector<Eigen::Matrix3d>& R_ref_joint) {
  const std::string fn = "EstimateMountingTransform";
  if (T_art_target.empty()) throw std::invalid_argument(fn + ": no target poses");
  if (R_ref_joint.size() != T_art_target.size()) {
    throw std::invalid_argument(fn + ": " + std::to_string(T_art_target.size()) +
                                " target poses but " + std::to_string(R_ref_joint.size()) +
                                " joint rotations; expected one per pose");
  }
  RequireRigidPoses({T_art_joint}, fn, "T_art_joint");
  RequireRigidPoses(T_art_target, fn, "T_art_target");
  std::vector<Eigen::Isometry3d> joint_rotations;
  for (const auto& R : R_ref_joint) {
    Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();
    Q.linear() = R;
    joint_rotations.push_back(Q);
  }
  RequireRigidPoses(joint_rotations, fn, "R_ref_joint");

  // Per measurement: T_target_joint = T_art_target^-1 T_art_joint Q (Eq. 5.1-5.2 solved for the
  // mounting transform); mean translation and chordal mean rotation.
  std::vector<Eigen::Isometry3d> estimates;
  std::vector<Eigen::Matrix3d> rotations;
  Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < T_art_target.size(); ++k) {
    estimates.push_back(T_art_target[k].inverse() * T_art_joint * joint_rotations[k]);
    rotations.push_back(estimates.back().linear());
    mean_t += estimates.back().translation();
  }
  MountingResult result;
  result.num_measurements = static_cast<int>(estimates.size());
  result.T_target_joint.linear() = AverageRotations(rotations);
  result.T_target_joint.translation() = mean_t / static_cast<double>(estimates.size());
  double sum_t = 0.0, sum_r = 0.0;
  for (const auto& T : estimates) {
    sum_t += (T.translation() - result.T_target_joint.translation()).squaredNorm();
    const double a = RotationAngle(result.T_target_joint.linear().transpose() * T.linear());
    sum_r += a * a;
  }
  result.rms_translation = std::sqrt(sum_t / estimates.size());
  result.rms_rotation = std::sqrt(sum_r / estimates.size());
  return result;
}

FrameEstimationResult EstimateJointFrame(const SphereJointGrid& grid,
                                         const FrameEstimationSettings& settings) {
  const std::string fn = "EstimateJointFrame";
  const int N = static_cast<int>(grid.z_angles.size());
  const int M = static_cast<int>(grid.inner_angles.size());
  if (N < 3 || M < 3) {
    throw std::invalid_argument(fn +
                                ": needs at least 3 z angles and 3 inner angles (a circle "
                                "needs 3 points), got " +
                                std::to_string(N) + " x " + std::to_string(M));
  }
  if (static_cast<int>(grid.T_art_target.size()) != N * M) {
    throw std::invalid_argument(fn + ": " + std::to_string(grid.T_art_target.size()) +
                                " target poses, expected N * M = " + std::to_string(N * M));
  }
  RequireIncreasing(grid.z_angles, fn, "z_angles");
  RequireIncreasing(grid.inner_angles, fn, "inner_angles");
  RequireRigidPoses(grid.T_art_target, fn, "T_art_target");

  FrameEstimationResult result;
  // Alg. 6 lines 1-2: the CoR from all N x M measurements.
  result.cor = EstimateCenterOfRotation(grid.T_art_target, settings.cor);
  if (!result.cor.converged || !result.cor.p_art_cor.allFinite()) {
    result.converged = false;  // no CoR, no axes: reported, not thrown
    return result;
  }
  const Eigen::Vector3d& m = result.cor.p_art_cor;
  bool converged = true;
  int circle = 0;

  // Alg. 6 lines 3-5, Eq. 5.42: one circle about z per inner angle (z increasing along it).
  std::vector<Eigen::Vector3d> z_axes;
  for (int j = 0; j < M; ++j) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < N; ++i) points.push_back(grid.T_art_target[i * M + j].translation());
    AxisFitSettings s = settings.axis_fit;
    s.seed = CircleSeed(settings.axis_fit.seed, circle++);
    result.z_circles.push_back(FitAxisOfRotation(points, m, s));
    converged = converged && result.z_circles.back().converged;
    z_axes.push_back(result.z_circles.back().axis);
  }
  result.aor_z = AverageDirections(z_axes);

  // Alg. 6 lines 6-8, Eq. 5.43: one circle about the inner axis per z angle; its axis is
  // AoR_inner turned by z_i about AoR_z, so it is turned back before averaging.
  std::vector<Eigen::Vector3d> inner_axes;
  for (int i = 0; i < N; ++i) {
    std::vector<Eigen::Vector3d> points;
    for (int j = 0; j < M; ++j) points.push_back(grid.T_art_target[i * M + j].translation());
    AxisFitSettings s = settings.axis_fit;
    s.seed = CircleSeed(settings.axis_fit.seed, circle++);
    result.inner_circles.push_back(FitAxisOfRotation(points, m, s));
    converged = converged && result.inner_circles.back().converged;
    inner_axes.push_back(
        RotateAbout(result.inner_circles.back().axis, result.aor_z, -grid.z_angles[i]));
  }
  result.aor_inner = AverageDirections(inner_axes);
  result.axes_angle =
      std::atan2(result.aor_inner.cross(result.aor_z).norm(), result.aor_inner.dot(result.aor_z));

  // Alg. 6 lines 9-10 (Eq. 5.39-5.41, 5.44), then the mounting transform.
  result.T_art_joint =
      FrameFromAxes(m, result.aor_inner, result.aor_z, settings.min_axes_angle, grid.inner_axis);
  std::vector<Eigen::Matrix3d> R_ref_joint;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < M; ++j) {
      R_ref_joint.push_back(
          SphereJointRotation(grid.z_angles[i], grid.inner_angles[j], grid.inner_axis));
    }
  }
  result.mounting = EstimateMountingTransform(result.T_art_joint, grid.T_art_target, R_ref_joint);
  result.converged = converged;
  return result;
}

}  // namespace twinbench
