#pragma once
// Axis of rotation (AoR) through a known centre of rotation from target positions on a
// circular trajectory (Sec. 5.2.2): Chang and Pollard's planar + radial cost (Eq. 5.24-5.35)
// minimised by Nelder-Mead (NLopt) from several seeded starts, RANSAC on the angular
// differences of the start results (Eq. 5.38), and their average; the circle's centre on the
// axis (Eq. 5.36-5.37).
//
// Sign convention: the measurements are given in the order of the commanded motion
// (increasing joint angle); the axis is signed so that this motion is a positive rotation
// about it (right-hand rule), i.e. the axis is +z of the joint when the joint's z angle
// increases along the sequence.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace twinbench {

struct AxisFitSettings {
  int num_starts = 10;     ///< Nelder-Mead starts (random axis directions)
  std::uint32_t seed = 1;  ///< seed of the start directions
  /// RANSAC inlier threshold on theta_k = acos(AoR_k . AoR_mean) (Eq. 5.38), rad. Starts that
  /// reach the same minimum agree to ~1e-7 rad; a local minimum is degrees away.
  double inlier_angle = 0.5 * M_PI / 180.0;
  /// Smallest accepted ratio of the second to the first principal rms spread of the points
  /// (0 = collinear). An arc of angle phi gives ~phi / sqrt(60), so 0.02 needs ~9 deg of
  /// rotation; below that the arc's sagitta (0.3 mm at 10 cm radius) is under the tracker's
  /// noise and the plane, hence the axis, is not determined.
  double min_spread_ratio = 0.02;
  int max_evaluations = 2000;  ///< Nelder-Mead cost evaluations per run
  /// Restarts of each Nelder-Mead run from its own result (fresh simplex), until it moves by
  /// less than 10 x_tolerance; 0 = the plain single run per start of the thesis.
  int max_restarts = 3;
  double x_tolerance = 1e-12;  ///< Nelder-Mead step tolerance on the axis chart (rad)
};

struct AxisFitResult {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< n, unit, signed as above (tracker frame)
  Eigen::Vector3d p_art_circle_centre = Eigen::Vector3d::Zero();  ///< m + tau n (Eq. 5.36), m
  double tau = 0.0;           ///< (v_mean - m) . n (Eq. 5.37), m
  double radius = 0.0;        ///< r = mean |w_k| (Eq. 5.34), m
  double cost = 0.0;          ///< f = f_p + f_r at n (Eq. 5.35), m^2
  double planar_rms = 0.0;    ///< sqrt(f_p / N) (Eq. 5.29), m
  double radial_rms = 0.0;    ///< sqrt(f_r / N) (Eq. 5.33), m
  double swept_angle = 0.0;   ///< rotation about n from the first to the last point (rad, > 0)
  double spread_ratio = 0.0;  ///< second / first principal rms spread (degeneracy indicator)
  std::vector<Eigen::Vector3d> start_axes;  ///< each start's axis, signed as above
  std::vector<double> start_angles;         ///< theta_k of each start to `axis` (Eq. 5.38), rad
  int num_inliers = 0;     ///< starts in the RANSAC consensus set, averaged into `axis`
  bool converged = false;  ///< a majority of starts agree and their Nelder-Mead runs converged
  int iterations = 0;      ///< cost evaluations over all starts
  int num_measurements = 0;
};

/// Fits the AoR through the known CoR m (p_art_cor) to target positions v_k (p_art_target, in
/// the order of the commanded motion). Throws std::invalid_argument on fewer than 3 points,
/// non-finite input, all points identical, (nearly) collinear points (a short arc: spread
/// ratio below the setting), or bad settings. Coplanar points are the expected input.
AxisFitResult FitAxisOfRotation(const std::vector<Eigen::Vector3d>& p_art_target,
                                const Eigen::Vector3d& p_art_cor,
                                const AxisFitSettings& settings = {});

/// The unit vector `axis` rotated by `angle` (rad) about the unit vector `about`.
Eigen::Vector3d RotateAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& about,
                            double angle);

/// Chordal mean of unit directions: the normalised sum (the analogue of Eq. 4.14-4.17 on the
/// sphere). Throws std::invalid_argument on an empty set or a zero sum.
Eigen::Vector3d AverageDirections(const std::vector<Eigen::Vector3d>& directions);

}  // namespace twinbench
