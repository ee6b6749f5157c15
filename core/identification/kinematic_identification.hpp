#pragma once
// Identifying the arm's kinematic errors from measured TCP poses (the thesis's future work,
// Ch. 8): per pose the robot reports motor angles delta and torques tau, and a measurement
// (registration, tracker or the twin's truth) gives the TCP in the sensor frame. The model
// is the bench's own: link angles theta = delta + tau * c (c = 1/K, Eq. 4.6), the nominal
// DH rows with joint offsets and d / a errors, docking and camera extrinsics as
// right-multiplied rigid corrections (core/kinematics/robot_errors.hpp). The parameters a
// caller chooses are estimated by robust nonlinear least squares (Ceres, Huber loss) on
// the 6-D pose residuals; parameters the pose set cannot see (ordered Gram-Schmidt on the
// normalised Jacobian) are reported as such and held at their nominal value.

#include <Eigen/Geometry>
#include <vector>

#include "core/identification/least_squares.hpp"
#include "core/identification/parameters.hpp"
#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_kinematics.hpp"

namespace twinbench {

struct IdentificationSample {
  double torso_yaw = 0.0;                                          ///< rad
  Eigen::Vector2d head = Eigen::Vector2d::Zero();                  ///< pan, tilt (rad)
  ArmVector motor_angles = ArmVector::Zero();                      ///< delta, measured (rad)
  ArmVector torques = ArmVector::Zero();                           ///< tau, measured (Nm)
  Eigen::Isometry3d T_sensor_tcp = Eigen::Isometry3d::Identity();  ///< measured TCP
};

/// The fit's settings (least_squares.hpp) and the parameters to identify. A pose residual
/// is [t / sigma_t; w / sigma_rot] in the measured TCP frame, where a registration's error
/// is strongly anisotropic.
struct IdentificationSettings : LeastSquaresSettings {
  IdentificationChoice choice;
};

struct IdentifiedParameter {
  ParameterId id;  ///< name and unit: ParameterName(id), ParameterUnit(id)
  bool identifiable = false;
  double value = 0.0;  ///< the estimate in its unit (stiffness: K itself; others: the error)
  double standard_error = 0.0;
  /// Confounds: for an unidentifiable parameter, the identifiable ones that absorb its
  /// effect; for an identifiable one, the unidentifiable ones it absorbs (its estimate is
  /// then the sum of their effects, not its own value).
  std::vector<ParameterId> coupled_with;
};

struct IdentificationResult {
  KinematicParameters estimate;
  std::vector<IdentifiedParameter> parameters;  ///< every chosen one, identifiable or not
  int chosen = 0, rank = 0;
  double condition_number = 0.0;  ///< of the identifiable, column-normalised Jacobian
  double rms_t_before = 0.0, rms_t_after = 0.0;      ///< m, over the samples
  double rms_rot_before = 0.0, rms_rot_after = 0.0;  ///< rad
  int iterations = 0;
  bool converged = false;
  /// The residual covariance the final fit was weighted with ([m, rad]^2; with fixed
  /// sigmas their diagonal), and how many noise re-estimations it took (0: fixed).
  Matrix6d noise_covariance = Matrix6d::Zero();
  int noise_iterations = 0;
  bool noise_full = false;  ///< the full 6x6 was estimated, not only its diagonal
  /// Samples dropped as gross outliers (indices into the given samples, ascending); the
  /// other figures are those of the fit without them.
  std::vector<int> outliers;
  /// Whitened residual norm of each given sample at the estimate (sigmas of the final
  /// weighting).
  std::vector<double> residual_sigmas;
};

/// The TCP in the sensor frame that `p` predicts for a sample's joint data.
Eigen::Isometry3d PredictSensorTcp(const RobotKinematics& nominal, const KinematicParameters& p,
                                   const IdentificationSample& s);

/// Estimates the chosen parameters from at least one sample; starts at the nominal
/// parameters. Throws std::invalid_argument for no samples, no parameter chosen, a
/// non-positive k_nominal or sigma, or fewer residuals than chosen parameters.
IdentificationResult IdentifyKinematics(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                        const std::vector<IdentificationSample>& samples,
                                        const IdentificationSettings& settings = {});

/// How the samples' whitened residuals W r (r = PoseResidual(predicted, measured)) change
/// with the chosen parameters at the nominal ones: 6N x P, sample i in rows 6i..6i+5, per
/// unit of each parameter in its report unit (deg, mm; a stiffness per percent of its
/// nominal). The information a pose adds is its block's J^T J (pose design,
/// core/identification/pose_design.hpp).
Eigen::MatrixXd NominalSensitivity(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const std::vector<IdentificationSample>& samples,
                                   const IdentificationChoice& choice, const Matrix6d& W);

/// The 6-D pose error dT = T_a^-1 T_b as [t; rotation vector] (m, rad).
Vector6d PoseResidual(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b);

}  // namespace twinbench
