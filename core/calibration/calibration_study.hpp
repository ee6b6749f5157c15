#pragma once
// Simulation study of the target calibration (Sec. 5.2.1-5.2.3, "Simulation and Evaluation",
// Fig. 5.9-5.21): synthetic tracker measurements of a target on a sphere joint with known
// truth, one call per study cell (method x pattern x noise) returning error statistics.
//
// Measurements, as the thesis made them: the target is rigidly fixed to the joint's body and
// moved about the joint by a grid of commanded angles over the joint's range of motion
// (hand: z -45..135 deg, x -45..80 deg; Sec. 5.2.1 and SPEC), Q = Rz(z) R_inner(inner):
//   CoR:   9 x 7 = 63, 4 x 4 = 16, 3 x 3 = 9 poses (z angles x inner angles);
//   AoR:   one circle of 19 / 10 / 6 poses about z (inner = 0) or about x (z = 0);
//   frame: 6 x 6 = 36 poses (6 circles about z, 6 about x, Fig. 5.19).
// True pose T_art_target = T_art_joint [Q, 0] T_joint_target; the tracker's noise is added to
// each pose independently (TrackerNoise). Trial t draws from a stream seeded by (seed, t), so
// a cell's result depends only on its settings.

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/calibration/axis_of_rotation.hpp"
#include "core/calibration/center_of_rotation.hpp"
#include "core/calibration/frame_estimation.hpp"

namespace twinbench {

/// Known geometry of the synthetic joint and target (defaults: a hand target ~11 cm from the
/// sphere joint, the joint ~1.7 m from the tracker's origin; arbitrary orientations).
struct SphereJointTruth {
  Eigen::Isometry3d T_art_joint;     ///< joint frame at Q = I in the tracker frame
  Eigen::Isometry3d T_joint_target;  ///< target in the joint frame (inverse of the mounting)
  SphereJointTruth();
};

/// Tracker noise per pose, per axis Gaussian: t <- t + N(0, sigma_t^2 I) in the tracker frame,
/// R <- R Exp(N(0, sigma_r^2 I)) in the target frame (so the rotation angle has rms
/// sqrt(3) sigma_r). The thesis's levels: 1 / 2.5 / 5 mm ("min / real / extreme"), 0-5 deg.
struct TrackerNoise {
  double sigma_t = 0.0025;              ///< m, per axis
  double sigma_r = 2.0 * M_PI / 180.0;  ///< rad, per axis
};

/// Commanded range of motion (rad). Defaults: the hand's sphere joint (SPEC, Sec. 5.2.1).
struct SphereJointRange {
  double z_min = -45.0 * M_PI / 180.0;
  double z_max = 135.0 * M_PI / 180.0;
  double inner_min = -45.0 * M_PI / 180.0;  ///< hand x joint
  double inner_max = 80.0 * M_PI / 180.0;
  InnerAxis inner_axis = InnerAxis::kX;
};

/// Statistics of an error over the successful trials. Units as the field that holds it.
struct ErrorStatistics {
  double mean = 0.0;  ///< mean of |e|
  double rms = 0.0;   ///< rms of |e|
  double max = 0.0;   ///< max of |e|
  double bias =
      0.0;  ///< |mean of the error vectors| (systematic part; -> 0 for an unbiased method)
  int count = 0;
};

/// Trial bookkeeping shared by the studies.
struct StudyCounts {
  int num_trials = 0;
  int num_failed = 0;         ///< trials whose estimator threw (degenerate noisy data)
  int num_not_converged = 0;  ///< trials whose estimator reported non-convergence (kept)
  std::string first_failure;  ///< message of the first failed trial, empty if none
};

/// `count` evenly spaced angles from `first` to `last` inclusive (count >= 2), or {first}.
std::vector<double> EvenlySpacedAngles(double first, double last, int count);

/// A noisy grid of poses at the commanded angles (noise from `rng`; zero noise gives the truth).
SphereJointGrid SimulateSphereJointGrid(const SphereJointTruth& truth,
                                        const std::vector<double>& z_angles,
                                        const std::vector<double>& inner_angles,
                                        InnerAxis inner_axis, const TrackerNoise& noise,
                                        std::mt19937& rng);

// ---- CoR cell (Fig. 5.9-5.12) ----------------------------------------------------------------

struct CorStudySettings {
  CenterOfRotationSettings estimator;  ///< method (HSE, HSA, SFE, SFA) and its settings
  int num_z = 3;                       ///< 9 x 7, 4 x 4, 3 x 3 in the thesis
  int num_inner = 3;
  SphereJointRange range;
  TrackerNoise noise;
  int num_trials = 100;
  std::uint32_t seed = 1;
  SphereJointTruth truth;
};

struct CorStudyResult {
  ErrorStatistics cor_error;   ///< |m_est - m_true| (m)
  std::vector<double> errors;  ///< per successful trial (m), in trial order
  StudyCounts counts;
};

CorStudyResult RunCorStudy(const CorStudySettings& settings);

// ---- AoR cell (Fig. 5.17-5.18) ---------------------------------------------------------------

enum class StudyAxis {
  kZ,      ///< circle about z over [z_min, z_max] at inner = 0
  kInner,  ///< circle about the inner axis over [inner_min, inner_max] at z = 0
};

struct AxisStudySettings {
  AxisFitSettings estimator;  ///< its seed is replaced per trial
  StudyAxis axis = StudyAxis::kZ;
  int num_measurements = 19;  ///< 19 / 10 / 6 in the thesis
  SphereJointRange range;
  TrackerNoise noise;
  int num_trials = 100;
  std::uint32_t seed = 1;
  SphereJointTruth
      truth;  ///< the true CoR is the known CoR of the fit (a circle alone cannot give it)
};

struct AxisStudyResult {
  ErrorStatistics angle_error;  ///< angle between estimated and true signed axis (rad)
  std::vector<double> errors;   ///< per successful trial (rad)
  StudyCounts counts;
};

AxisStudyResult RunAxisStudy(const AxisStudySettings& settings);

// ---- Frame cell (Fig. 5.20-5.21) -------------------------------------------------------------

struct FrameStudySettings {
  FrameEstimationSettings estimator;  ///< its seeds are replaced per trial
  int num_z = 6;                      ///< 6 x 6 in the thesis
  int num_inner = 6;
  SphereJointRange range;
  TrackerNoise noise;
  int num_trials = 100;
  std::uint32_t seed = 1;
  SphereJointTruth truth;
};

struct FrameStudyResult {
  ErrorStatistics translation;       ///< |t_est - t_true| of T_art_joint (= CoR error), m
  ErrorStatistics rotation;          ///< angle of R_true^T R_est of T_art_joint, rad
  ErrorStatistics roll, pitch, yaw;  ///< |rpy_est - rpy_true| of T_art_joint (thesis's plots), rad
  ErrorStatistics aor_z, aor_inner;  ///< angle errors of the averaged axes (Eq. 5.42-5.43), rad
  ErrorStatistics mounting_translation;  ///< of T_target_joint, m
  ErrorStatistics mounting_rotation;     ///< of T_target_joint, rad
  StudyCounts counts;
};

FrameStudyResult RunFrameStudy(const FrameStudySettings& settings);

}  // namespace twinbench
