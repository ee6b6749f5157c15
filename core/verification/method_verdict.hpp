#pragma once
// Judging one registration method over a campaign (Tables 6.3-6.8, Ch. 7): which poses the
// rejection keeps (fitness, Sec. 6.5, and sparse hand clouds), the success rate (Eq. 6.17),
// the bounds (Eq. 7.1) against the true ones, what the rejection got wrong (which only the
// twin's truth can tell) and the verdict with its reasons.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/math/pose.hpp"
#include "core/verification/error_bounds.hpp"

namespace twinbench {

/// One pose as one method measured it.
struct MethodPose {
  int pose = 0;  ///< the campaign's pose index
  /// The method gave a registered TCP with a positive fitness; otherwise the errors below
  /// are zero and the fitness infinite.
  bool registered = false;
  double fitness = std::numeric_limits<double>::infinity();  ///< m^2
  PoseError estimated;           ///< the registered TCP against FK (Eq. 5.46)
  PoseError truth;               ///< the twin's true error tuple
  PoseError registration_error;  ///< the registered TCP against the true TCP
  double hand_points = 0.0;      ///< points of the pose's hand cloud
};

struct PoseRejection {
  FitnessRejection fitness;       ///< RejectByFitness on the fitness scores
  std::vector<bool> kept;         ///< per pose: neither rejection hit it
  int rejected = 0;               ///< by either
  std::vector<int> sparse_poses;  ///< pose indices rejected for a sparse cloud alone
};

/// The fitness rejection, then KeepByPointCount(min_points_fraction) on what it kept.
PoseRejection RejectPoses(const std::vector<MethodPose>& poses,
                          const FitnessRejectionSettings& fitness, double min_points_fraction);

/// Which bounds a verdict judges.
enum class BoundEstimator {
  kModel,  ///< the identified error model's tuples at every pose
  kMax,    ///< Eq. 7.1 on the measured tuples (the thesis's)
};

struct VerdictTolerances {
  double bound_t = 1e-3;                    ///< m: estimated vs true translational bound
  double bound_theta = 0.2 * M_PI / 180.0;  ///< rad
  double min_success_percent = 90.0;
  BoundEstimator estimator = BoundEstimator::kModel;
  /// The tracker's own error, added to the bound tolerances when its bounds stand in for the
  /// true ones (no truth). The twin's tracker TCP came within 1.07 mm / 0.29 deg of the truth
  /// over the default campaign's poses.
  double tracker_t = 1.1e-3;                  ///< m
  double tracker_theta = 0.3 * M_PI / 180.0;  ///< rad
};

/// The model-based bounds, when the kept poses were enough to fit the error model.
struct ModelBoundsInput {
  std::optional<ErrorBounds> bounds;
  int parameters = 0;  ///< the error model's chosen parameter count
};

struct MethodVerdict {
  // The rejection (RejectPoses).
  int rejected = 0;                        ///< poses rejected, by fitness or a sparse cloud
  double fitness_threshold = 0.0;          ///< m^2: poorer fits were rejected
  double fitness_center = 0.0;             ///< m^2: the consensus's fitness
  std::vector<int> rejected_poses;         ///< pose indices, all rejected ones
  std::vector<int> rejected_sparse_poses;  ///< of them, for a sparse cloud alone
  // What it got wrong (the twin's truth): a pose is right when its registered TCP lies
  // within the translational bound tolerance of the true TCP.
  std::vector<int> rejected_but_right_poses, kept_but_wrong_poses;
  // The kept poses.
  double success_percent = 0.0;               ///< Eq. 6.17
  ErrorBounds bounds;                         ///< Eq. 7.1
  double registration_error_max_t = 0.0;      ///< m: the registration's own error
  double registration_error_max_theta = 0.0;  ///< rad
  double median_abs_e_t_difference = 0.0;     ///< m: |e_t estimated - e_t true|
  double mean_fitness = 0.0;                  ///< m^2
  // The verdict.
  bool pass = false;
  std::vector<std::string> reasons;  ///< why it fails; empty when it passes
  /// Judged with the truth; without it (a real robot's recording) the rejection's mistakes,
  /// the registration's own error and the estimated-vs-true difference are not known (left
  /// 0), and `not_judged` says which checks the verdict could not make and why.
  bool truth = true;
  std::vector<std::string> not_judged;
};

/// What the judged bounds are compared with: the twin's true bounds, or without the truth
/// another measurement of them (the tracker's on the poses it saw), each tolerance widened
/// by that measurement's own error.
struct BoundsReference {
  ErrorBounds bounds;
  std::string name = "true";  ///< in the reasons: "... off the <name> ..."
  double extra_t = 0.0, extra_theta = 0.0;
  /// The bounds judged against it when they are not the verdict's own (the model-based or
  /// Eq. 7.1 over every kept pose): a reference measured on some poses only is compared with
  /// the method's bounds on those poses. `judged_name` names them in the reasons.
  std::optional<ErrorBounds> judged;
  std::string judged_name;
};

/// `rejection` is RejectPoses of the same poses; a pose is right when its registered TCP
/// lies within tolerances.bound_t of the true TCP. Throws std::invalid_argument when the
/// rejection's size differs from the poses'.
MethodVerdict JudgeMethod(const std::vector<MethodPose>& poses, const PoseRejection& rejection,
                          const ErrorBounds& true_bounds, const ModelBoundsInput& model,
                          const VerdictTolerances& tolerances);

/// The same without the truth: the rejection, the success rate and the bounds as above;
/// the bounds judged against `reference` when there is one (else not judged, and said so);
/// the mistakes and the registration's error not known.
MethodVerdict JudgeMethodWithoutTruth(const std::vector<MethodPose>& poses,
                                      const PoseRejection& rejection,
                                      const std::optional<BoundsReference>& reference,
                                      const ModelBoundsInput& model,
                                      const VerdictTolerances& tolerances);

}  // namespace twinbench
