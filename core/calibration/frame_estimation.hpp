#pragma once
// Frame of a joint in the tracker frame and the target's mounting transform (Sec. 5.2.3,
// Alg. 6, Eq. 5.39-5.44): T_art_joint = [AoR_x, AoR_y, AoR_z | CoR], AoR_y = AoR_z x AoR_x
// (the listing's "AoR_z x AoR_z" is a typo), and T_target_joint = T_art_target^-1 T_art_joint.
//
// The joint is the thesis's "sphere joint" (the hand's TCP; the head's pan-tilt with y as the
// inner axis): its rotation relative to a reference configuration is Q = Rz(z) R_inner(inner),
// z outer. With the target fixed to the body,
//   T_art_target(z, inner) = T_art_joint * [Q(z, inner), 0] * T_joint_target,
// so a circle of constant inner angle turns about the fixed AoR_z, and a circle of constant z
// angle about AoR_inner turned by z about AoR_z; each such axis is turned back by -z before
// the average of Eq. 5.43 (the thesis averages the planes' axes directly, which is right only
// for circles about one fixed axis).

#include <Eigen/Geometry>
#include <vector>

#include "core/calibration/axis_of_rotation.hpp"
#include "core/calibration/center_of_rotation.hpp"
#include "core/math/field_range.hpp"

namespace twinbench {

enum class InnerAxis {
  kX,  ///< hand: R = [AoR_x, AoR_z x AoR_x, AoR_z] (Eq. 5.44)
  kY,  ///< head pan-tilt: R = [AoR_y x AoR_z, AoR_y, AoR_z]
};

/// Q = Rz(z_angle) R_inner(inner_angle) (rad): the joint's rotation relative to its reference.
Eigen::Matrix3d SphereJointRotation(double z_angle, double inner_angle,
                                    InnerAxis inner = InnerAxis::kX);

/// Default smallest angle between the two estimated axes (they should be 90 deg apart; the
/// thesis's AoR errors are <= 0.6 deg, so 30 deg off means wrongly assigned circles).
inline constexpr double kDefaultMinAxesAngle = 60.0 * M_PI / 180.0;

/// Eq. 5.39-5.41 with Eq. 5.44: the joint frame T_art_joint with t = CoR and R = [x, y, z].
/// Re-orthonormalised by Gram-Schmidt keeping AoR_z exactly (its circles sweep the larger
/// range of motion, 180 deg vs 125 deg for the hand): the inner axis is projected onto the
/// plane orthogonal to AoR_z and normalised, the third axis is their cross product.
/// Throws std::invalid_argument on non-finite input, a zero axis, or axes closer than
/// min_axes_angle (rad) to parallel.
Eigen::Isometry3d FrameFromAxes(const Eigen::Vector3d& p_art_cor, const Eigen::Vector3d& aor_inner,
                                const Eigen::Vector3d& aor_z,
                                double min_axes_angle = kDefaultMinAxesAngle,
                                InnerAxis inner = InnerAxis::kX);

struct MountingResult {
  Eigen::Isometry3d T_target_joint = Eigen::Isometry3d::Identity();  ///< mean over measurements
  double rms_translation = 0.0;  ///< rms spread of the per-measurement estimates (m)
  double rms_rotation = 0.0;     ///< rms angle of the per-measurement estimates to the mean (rad)
  int num_measurements = 0;
};

/// T_target_joint (the thesis's T^tcp_haT, T^h_heT) from the reference joint frame and target
/// poses with the joint's commanded rotations R_ref_joint (Q above): the per-measurement
/// T_art_target_k^-1 T_art_joint [R_ref_joint_k, 0], averaged (mean translation, chordal mean
/// rotation, Eq. 4.14-4.17). Throws std::invalid_argument on empty input, mismatched sizes,
/// or non-finite / non-rigid input.
MountingResult EstimateMountingTransform(const Eigen::Isometry3d& T_art_joint,
                                         const std::vector<Eigen::Isometry3d>& T_art_target,
                                         const std::vector<Eigen::Matrix3d>& R_ref_joint);

/// Measurements of Alg. 6: an N x M grid of commanded angles (N circles about the inner axis,
/// one per z angle; M circles about z, one per inner angle; every pose on one of each).
struct SphereJointGrid {
  std::vector<double> z_angles;      ///< N commanded outer (z) angles (rad), strictly increasing
  std::vector<double> inner_angles;  ///< M commanded inner angles (rad), strictly increasing
  InnerAxis inner_axis = InnerAxis::kX;
  /// N * M target poses; index i * M + j was taken at SphereJointRotation(z_i, inner_j).
  std::vector<Eigen::Isometry3d> T_art_target;
};

struct FrameEstimationSettings {
  CenterOfRotationSettings cor;  ///< CoR from all N x M poses (SFE by default)
  AxisFitSettings axis_fit;      ///< per circle; circle c uses a seed derived from (seed, c)
  double min_axes_angle = kDefaultMinAxesAngle;  ///< rad, see FrameFromAxes

  /// The scenario keys (calibration.*, scenarios/README.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Name("cor_method", cor.method, kCorMethods, &CorMethodName);
    f.Number("min_axes_angle_deg", min_axes_angle, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Number("max_condition_number", cor.hot_spot.max_condition_number, OpenClosed(1, 1e12));
    f.Number("min_thickness_ratio", cor.sphere_fit.min_thickness_ratio, Closed(0, 1));
    f.Int("sphere_fit_starts", cor.sphere_fit.num_starts, 1, 1000);
    f.Int("axis_fit_starts", axis_fit.num_starts, 1, 1000);
    f.Number("axis_inlier_angle_deg", axis_fit.inlier_angle, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Number("min_spread_ratio", axis_fit.min_spread_ratio, Closed(0, 1));
    f.Int("axis_fit_restarts", axis_fit.max_restarts, 0, 100);
  }
};

struct FrameEstimationResult {
  Eigen::Isometry3d T_art_joint = Eigen::Isometry3d::Identity();  ///< joint frame at Q = I
  MountingResult mounting;                                        ///< T_target_joint
  CenterOfRotationResult cor;
  Eigen::Vector3d aor_z = Eigen::Vector3d::UnitZ();      ///< Eq. 5.42, before orthonormalisation
  Eigen::Vector3d aor_inner = Eigen::Vector3d::UnitX();  ///< Eq. 5.43, at z = 0, before it
  double axes_angle = 0.0;               ///< angle between aor_z and aor_inner (rad), ideally pi/2
  std::vector<AxisFitResult> z_circles;  ///< one per inner angle (axis ~ AoR_z)
  std::vector<AxisFitResult> inner_circles;  ///< one per z angle, axes as measured (turned by z)
  bool converged = false;                    ///< the CoR and every circle fit converged
};

/// Alg. 6: CoR from all poses, AoR_z and AoR_inner from the grid's circles (each fitted through
/// the CoR and averaged, Eq. 5.42-5.43), the frame (Eq. 5.39-5.44) and the mounting transform.
/// Throws std::invalid_argument on N < 3 or M < 3 (a circle needs 3 points), a pose count other
/// than N * M, non-finite or non-increasing angles, or as the estimators it calls do.
FrameEstimationResult EstimateJointFrame(const SphereJointGrid& grid,
                                         const FrameEstimationSettings& settings = {});

}  // namespace twinbench
