#pragma once
// A target on a link that one joint turns (a hinge): its axis of rotation and the circle's
// centre from the target's 6-D poses alone. The hot-spot idea of Eq. 5.5-5.8 for one axis:
// every pose's motion from the first, T_k T_0^-1, leaves the axis fixed, so
// (R_k R_0^T - I) c = -t_k for every point c on it; the stacked system has rank 2 and its
// minimum-norm solution (SVD pseudo-inverse, as HSE) is one such point, moved along the axis
// to the circle's centre. The axis is the mean of the motions' rotation axes, signed so that
// the commanded angle turns positively about it.

#include <Eigen/Geometry>
#include <vector>

namespace twinbench {

struct HingeResult {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();         ///< unit, tracker frame
  Eigen::Vector3d p_art_centre = Eigen::Vector3d::Zero();  ///< the targets' circle's centre (m)
  double radius = 0.0;       ///< m, mean distance of the targets from the axis
  double radial_rms = 0.0;   ///< m, the distances' spread about the radius
  double planar_rms = 0.0;   ///< m, the targets' spread along the axis
  double axis_spread = 0.0;  ///< rad, RMS angle of the per-pose motion axes to the mean
  /// rad, RMS of the measured turn about the axis minus the commanded one (from pose 0).
  double angle_rms = 0.0;
  double swept = 0.0;  ///< rad, the commanded angles' range
  int rank = 0;        ///< of the stacked system (2 for a hinge)
};

/// From the target's poses and the joint's commanded angles (rad), in any order. Throws
/// std::invalid_argument on fewer than 3 poses, sizes that differ, non-finite or non-rigid
/// poses, or a sweep under 10 deg (the axis would be ill-determined).
HingeResult FitHinge(const std::vector<Eigen::Isometry3d>& T_art_target,
                     const std::vector<double>& angles);

}  // namespace twinbench
