#pragma once
// Judging an identification against the truth (issue 7's recovery check): which estimates
// can be judged, whether each lies within its tolerance, whether the chosen parameters can
// express the errors at all (the model's adequacy), and the reasons a recovery fails; and
// what is left to judge without the truth (issue 16): the estimates' determination and the
// corrected model against the measurement and the tracker.

#include <optional>
#include <string>
#include <vector>

#include "core/identification/kinematic_identification.hpp"

namespace twinbench {

/// What the recovery check demands.
struct RecoveryRules {
  ParameterTolerances tolerances;
  /// m: the mean |e_t| against the truth on held-out poses after the correction.
  double max_held_out_error = 1e-3;
  /// m: added to max_held_out_error when the reference is the tracker, for its own error
  /// (a recording without truth has no better reference).
  double tracker_allowance = 0.5e-3;
  /// The model's adequacy: the chosen parameters fitted to the true TCPs may leave at most
  /// this RMS residual, else the errors hold what the model cannot express.
  double max_unexplained_t = 0.05e-3;                ///< m
  double max_unexplained_rot = 0.01 * M_PI / 180.0;  ///< rad
  /// true: the errors are the chosen parameters' (judge the estimates); false: they are
  /// not (e.g. lateral compliance) and the check must find an unexplained residual.
  bool expect_recovery = true;
};

/// Whether the chosen parameters express the errors: what their fit to the true TCPs leaves.
struct Adequacy {
  double rms_t = 0.0, rms_rot = 0.0;  ///< m, rad: the truth fit's RMS residual
  bool adequate = true;
};
Adequacy AdequacyOf(const IdentificationResult& truth_fit, const RecoveryRules& rules);

/// One estimate against the truth.
struct ParameterJudgement {
  std::optional<double> truth;  ///< report unit; none for the TCP-frame correction
  double tolerance = 0.0;       ///< report unit
  /// The standard error is within the tolerance: the poses tell an estimate within it from
  /// one outside.
  bool determined = false;
  /// Judged: identifiable, with a truth, absorbing no unidentifiable parameter, determined,
  /// and the model adequate (else the estimate takes up what it can of the unexplained part).
  bool judged = false;
  bool within_tolerance = true;  ///< true when not judged
  /// Would be judged but for its standard error.
  bool undetermined = false;
};

/// Each parameter of `parameters` judged against the robot's true errors and stiffness.
std::vector<ParameterJudgement> JudgeParameters(const std::vector<IdentifiedParameter>& parameters,
                                                const KinematicErrors& errors,
                                                const JointStiffness& stiffness,
                                                const ParameterTolerances& tolerances,
                                                bool adequate);

/// Each parameter of `parameters` where there is no truth (a real robot's recording): none is
/// judged; `determined` and `undetermined` still say whether the poses pin the estimate to
/// its tolerance (a stiffness's tolerance the fraction of its estimate).
std::vector<ParameterJudgement> JudgeParametersWithoutTruth(
    const std::vector<IdentifiedParameter>& parameters, const ParameterTolerances& tolerances);

/// A check of one source's corrected model on poses its fit did not use: the mean |e_t|
/// against a reference, at most max_held_out_error plus the reference's allowance.
struct HeldOutCheck {
  int count = 0;
  double mean_after = 0.0;              ///< m
  std::string reference = "the truth";  ///< "the truth", "the measurement", "the tracker"
  std::string poses = "held-out";       ///< which poses, for the reason
  double allowance = 0.0;               ///< m, the reference's own error
};

/// Why the judged source fails: "<source>: too few poses" when it could not be identified
/// (`judgements` empty), an estimate outside its tolerance, no parameter determined when a
/// recovery is expected, a check's error over its limit. Empty: it passes. Without the
/// `truth` (JudgeParametersWithoutTruth's judgements) an estimate the poses pin to its
/// tolerance counts as determined.
std::vector<std::string> SourceFailures(const std::string& source,
                                        const std::vector<IdentifiedParameter>* parameters,
                                        const std::vector<ParameterJudgement>& judgements,
                                        const std::vector<HeldOutCheck>& checks, bool adequate,
                                        const RecoveryRules& rules, bool truth = true);

/// Why the adequacy is not what the rules expect; nullopt when it is.
std::optional<std::string> AdequacyFailure(const Adequacy& adequacy, const RecoveryRules& rules);

}  // namespace twinbench
