#pragma once
// Pose design for the identification (issue 7): which of many candidate poses to measure so
// that the chosen parameters come out most precisely. A pose's information is J^T J of its
// whitened residual's sensitivity at the nominal parameters (NominalSensitivity); a set's
// covariance is the inverse of the sum. Greedy forward selection (each step adds the
// candidate that lowers the criterion most) on an A-optimal criterion in units of the
// tolerances: sum over the judged parameters of (standard error / tolerance)^2, so that a
// stiffness to 5 % and an offset to 0.02 deg count alike. Random poses, the thesis's, load
// the wrist joints little and spread their torques narrowly; designed ones seek the loads.

#include <string>
#include <vector>

#include "core/identification/kinematic_identification.hpp"

namespace twinbench {

struct PoseDesignSettings {
  IdentificationChoice choice;
  /// The measurement noise per axis in the measured TCP frame (m, m, m, rad, rad, rad), as
  /// the identification estimates it.
  Vector6d sigma = (Vector6d() << 0.1e-3, 0.1e-3, 0.1e-3, 1e-3, 1e-3, 1e-3).finished();
  /// Per chosen parameter (ChosenParameters order), the tolerance in its report unit
  /// (deg, mm, percent for a stiffness); 0: a nuisance parameter (estimated, not judged,
  /// not in the criterion). Empty: every parameter weighs 1.
  std::vector<double> tolerance;
};

struct PoseDesign {
  std::vector<int> chosen;              ///< candidate indices, in the order they were chosen
  std::vector<ParameterId> parameters;  ///< the chosen ones, in ChosenParameters order
  /// A parameter enters the criterion when it is judged and all the candidates together
  /// would determine it within its tolerance; others (e.g. the stiffness of a joint no
  /// candidate loads) would only draw the design towards what it cannot reach.
  std::vector<bool> in_criterion;
  /// Predicted standard errors (report units; stiffness in percent) of the design, of the
  /// first `count` candidates (what random poses give) and of all candidates.
  std::vector<double> se_design, se_first, se_all;
  double criterion_design = 0.0, criterion_first = 0.0;
};

/// Chooses `count` of the candidates (their T_sensor_tcp is not used: the design is made at
/// the nominal parameters). Throws std::invalid_argument when count is not in
/// [1, candidates], or a tolerance list of the wrong length, a negative tolerance or a
/// non-positive sigma.
PoseDesign DesignPoses(const RobotKinematics& nominal, const ArmVector& k_nominal,
                       const std::vector<IdentificationSample>& candidates, int count,
                       const PoseDesignSettings& settings);

}  // namespace twinbench
