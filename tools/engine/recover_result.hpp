#pragma once
// What the deflection recovery concludes (recover.json): per measurement source (the kept
// registrations, the tracker, the twin's truth when there is one) the identification, every
// parameter against the truth, the held-out errors before and after the correction, the
// registration's fit against the tracker; the model's adequacy;
// the Ch. 8 attribution; what a pose design predicted beside what was achieved; the verdict
// with its reasons. Serialised by tools/engine/schema.hpp.

#include <optional>
#include <string>
#include <vector>

#include "core/identification/attribution.hpp"
#include "core/identification/recovery_verdict.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

/// One parameter of a source's fit, judged.
struct ParameterResult {
  IdentifiedParameter estimate;
  ParameterJudgement judgement;
};

/// The noise an identification estimated (IdentificationSettings::estimate_noise).
struct NoiseEstimate {
  Vector6d sigma = Vector6d::Zero();  ///< per axis in the TCP frame (m, m, m, rad, rad, rad)
  int reweightings = 0;
  bool full_covariance = false;
};

/// One source's identification, when it had enough poses.
struct SourceFit {
  int rank = 0, chosen = 0;
  double condition_number = 0.0;  ///< infinite when the identifiable columns are singular
  bool converged = false;
  int iterations = 0;
  double rms_t_before = 0.0, rms_t_after = 0.0;      ///< m, the fit's residual
  double rms_rot_before = 0.0, rms_rot_after = 0.0;  ///< rad
  std::optional<NoiseEstimate> noise;                ///< none: fixed sigmas
  std::vector<ParameterResult> parameters;
  std::vector<ParameterId> undetermined;  ///< of the judged source only
  struct Outlier {
    int pose = 0;
    double sigmas = 0.0;
  };
  std::vector<Outlier> outliers;  ///< campaign poses dropped as gross outliers
  double ms = 0.0;                ///< the identification's wall time
  /// Mean |e_t| of the nominal and the corrected model on the held-out poses against the
  /// source's own measurement (m).
  double held_out_measurement_before = 0.0, held_out_measurement_after = 0.0;
  /// The corrected robot (its TCP-frame correction, the measurement's own bias, left out)
  /// against a reference the fit did not see.
  struct ReferenceCheck {
    double before = 0.0, after = 0.0;  ///< m, mean |e_t| of the nominal and corrected model
    struct Pose {
      int pose = 0;
      double before = 0.0, after = 0.0;  ///< m
    };
    std::vector<Pose> per_pose;
  };
  /// On the held-out poses against the twin's truth; none without the truth.
  std::optional<ReferenceCheck> vs_truth;
  /// The registration's fit at every pose the tracker saw, against the tracker's TCP (in the
  /// nominal sensor frame, so the extrinsics correction is left out too), each model's
  /// constant TCP-frame offset from the tracker (its hand target's mounting) taken out: the
  /// check a real robot without truth has. None for the other sources and when the tracker
  /// saw no pose.
  std::optional<ReferenceCheck> vs_tracker;
  /// The measurement's own error against the truth, spread about its mean (RMS, m / rad);
  /// none without the truth.
  struct Spread {
    double t = 0.0, rot = 0.0;
  };
  std::optional<Spread> measurement_spread;
  /// The identified robot's bounds at every campaign pose (m, rad).
  double model_max_e_t = 0.0, model_max_e_theta = 0.0;
};

struct SourceResult {
  MeasurementSource source = MeasurementSource::kRegistration;
  std::string name;  ///< "registration (fk-icp)", "tracker", "truth"
  int fit_poses = 0, held_out_poses = 0;
  bool judged = false;                  ///< the verdict's source (identification.source)
  std::optional<SourceFit> identified;  ///< none: too few poses for the parameters
};

/// Attribution of one source's errors to joints, by campaign pose.
struct AttributionResult {
  std::string source;  ///< "registration" or "truth"
  std::vector<int> poses;
  JointAttribution shares;
};

/// A pose design's predictions beside the registration's fit.
struct DesignCheck {
  ParameterId id;
  double tolerance = 0.0, se_random = 0.0, se_designed = 0.0;  ///< report unit; stiffness %
  std::optional<double> se_achieved;
};

struct RecoverResult {
  std::string scenario, campaign;
  RegistrationMethod method = RegistrationMethod::kFkIcp;
  std::vector<SourceResult> sources;  ///< registration, tracker, truth
  std::optional<Adequacy> adequacy;   ///< from the truth's fit, when it had one
  bool expect_recovery = true;
  std::vector<AttributionResult> attribution;
  std::optional<std::vector<DesignCheck>> pose_design;
  /// Every pose had the twin's truth. Without it (a real robot's recording) there is no truth
  /// source, adequacy, judgement or held-out check against the truth: the verdict judges the
  /// fit's determination, the held-out poses against the measurement and the registration's
  /// fit against the tracker.
  bool truth = true;
  MeasurementSource judged_source = MeasurementSource::kRegistration;
  bool pass = false;
  std::vector<std::string> reasons;
};

}  // namespace twinbench
