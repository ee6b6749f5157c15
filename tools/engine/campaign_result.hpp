#pragma once
// What a verification campaign concludes (summary.json): per method the rejection, success
// rate, Eq. 7.1 and model-based bounds against the true ones, what the rejection got wrong
// and the verdict; the tracker's bounds; what a pose design predicted; how the run went.
// Serialised by tools/engine/schema.hpp.

#include <optional>
#include <string>
#include <vector>

#include "core/identification/parameters.hpp"
#include "core/registration/pipeline.hpp"
#include "core/verification/method_verdict.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

/// The identified error model's bounds (Eq. 7.1 on the tuples it predicts at every pose).
struct ModelBoundsResult {
  ErrorBounds bounds;
  int rank = 0, parameters = 0;
  struct PoseTuple {
    int pose = 0;
    PoseError error;  ///< e_t, e_theta only
  };
  std::vector<PoseTuple> per_pose;
};

struct MethodResult {
  RegistrationMethod method = RegistrationMethod::kFkIcp;
  MethodVerdict verdict;
  std::optional<ModelBoundsResult> model;  ///< none: too few kept poses for the model
  BoundEstimator estimator = BoundEstimator::kModel;
  double mean_ms = 0.0;  ///< mean registration time per pose
};

/// How the tracker's targets were calibrated (Sec. 5.2.4) in this run.
struct TrackerCalibrationReport {
  int hand_calibrations = 0, hand_reference_poses = 0;
  int head_calibrations = 0, head_torso_angles = 0;
  std::vector<std::string> summary;   ///< a line per target (CalibrationSummary)
  std::vector<std::string> rejected;  ///< why each reference pose was not usable, in order
};

/// The tracker over the poses it saw, beside the truth in the head joint frame.
struct TrackerSummary {
  int seen = 0;
  ErrorBounds bounds, true_bounds;
  /// The tracker's TCP against the true TCP, worst over the poses (the max of the records'
  /// values in their logged units).
  double vs_truth_max_mm = 0.0, vs_truth_max_deg = 0.0;
  /// Why the targets could not be calibrated (the campaign went on without the tracker).
  std::optional<std::string> calibration_failure;
  /// The calibration, when this run made one (a resume with every pose done makes none).
  std::optional<TrackerCalibrationReport> calibration;
};

/// What the pose design (verification.pose_design) chose and predicted.
struct PoseDesignReport {
  int candidates = 0, reachable = 0;
  int unreachable_draws = 0;                            ///< candidate draws the IK could not reach
  std::vector<int> fitted_poses;                        ///< the campaign poses that were designed
  std::vector<int> chosen_candidates;                   ///< by fitted pose, in pose order
  Eigen::Vector3d sigma_t = Eigen::Vector3d::Zero();    ///< m, the noise assumed
  Eigen::Vector3d sigma_rot = Eigen::Vector3d::Zero();  ///< rad
  double criterion_random = 0.0, criterion_designed = 0.0;
  struct Parameter {
    ParameterId id;
    /// Tolerance and standard errors in the report unit; a stiffness in percent.
    double tolerance = 0.0;
    bool in_criterion = false;
    double se_random = 0.0, se_designed = 0.0, se_all_candidates = 0.0;
  };
  std::vector<Parameter> parameters;
  double ms = 0.0;
};

/// How this run went (not a result: it varies with the machine and with resuming).
struct CampaignRunInfo {
  double wall_s = 0.0;    ///< the pose phase
  int processed_now = 0;  ///< poses processed in this run (the rest were resumed)
  int threads = 1;
};

/// A recorded sample a replay left out (`--skip-bad-samples`), and why: the reader's message
/// naming the sample, the file and the problem.
struct SkippedSample {
  int pose = 0;
  std::string reason;
};

struct CampaignResult {
  std::string scenario;  ///< the scenario file
  /// Every record had the truth. Without it (a real robot's recording) true_bounds, the
  /// tracker's true bounds and vs_truth are not known, and each method's verdict says what
  /// it could not judge (MethodVerdict::not_judged).
  bool truth = true;
  int poses = 0;
  RegistrationTarget target = RegistrationTarget::kModel;
  CampaignRunInfo run;
  ErrorBounds true_bounds;
  VerdictTolerances tolerances;
  std::optional<PoseDesignReport> pose_design;
  std::optional<TrackerSummary> tracker;  ///< when the campaign used the tracker
  std::vector<MethodResult> methods;      ///< in the campaign's method order (read back: by name)
  /// A replay's bad samples skipped (they are not among `poses`).
  std::vector<SkippedSample> skipped_samples;
  bool pass = false;  ///< every method passed

  /// The result of `method`; nullptr when the campaign did not run it.
  const MethodResult* Method(RegistrationMethod method) const;
};

}  // namespace twinbench
