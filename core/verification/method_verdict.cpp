#include "core/verification/method_verdict.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/math/statistics.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The bound reasons: a judged bound further than the tolerance (widened by the reference's
// own error) from the reference's.
void BoundReasons(const ErrorBounds& judged, const BoundsReference& ref, const char* which,
                  const VerdictTolerances& tol, std::vector<std::string>& reasons) {
  char line[320];
  const ErrorBounds& truth = ref.bounds;
  const double tol_t = tol.bound_t + ref.extra_t, tol_theta = tol.bound_theta + ref.extra_theta;
  if (std::abs(judged.max_e_t - truth.max_e_t) > tol_t) {
    std::snprintf(line, sizeof line,
                  "%s translational bound %.3f mm is %.3f mm off the %s %.3f mm (tolerance "
                  "%.2f)",
                  which, judged.max_e_t * 1e3, std::abs(judged.max_e_t - truth.max_e_t) * 1e3,
                  ref.name.c_str(), truth.max_e_t * 1e3, tol_t * 1e3);
    reasons.push_back(line);
  }
  if (std::abs(judged.max_e_theta - truth.max_e_theta) > tol_theta) {
    std::snprintf(line, sizeof line,
                  "%s rotational bound %.3f deg is %.3f deg off the %s %.3f deg (tolerance "
                  "%.2f)",
                  which, judged.max_e_theta / kDeg,
                  std::abs(judged.max_e_theta - truth.max_e_theta) / kDeg, ref.name.c_str(),
                  truth.max_e_theta / kDeg, tol_theta / kDeg);
    reasons.push_back(line);
  }
}

// Both verdicts: with the truth (`truth`) and a reference, or without.
MethodVerdict Judge(const std::vector<MethodPose>& poses, const PoseRejection& rejection,
                    bool truth, const std::optional<BoundsReference>& reference,
                    const ModelBoundsInput& model, const VerdictTolerances& tol) {
  if (rejection.kept.size() != poses.size()) {
    throw std::invalid_argument("JudgeMethod: a rejection of " +
                                std::to_string(rejection.kept.size()) + " poses for " +
                                std::to_string(poses.size()));
  }
  std::vector<PoseError> est, regerr;
  for (const MethodPose& p : poses) {
    est.push_back(p.estimated);
    regerr.push_back(p.registration_error);
  }
  MethodVerdict v;
  v.truth = truth;
  v.rejected = rejection.rejected;
  v.fitness_threshold = rejection.fitness.threshold;
  v.fitness_center = rejection.fitness.center;
  v.rejected_sparse_poses = rejection.sparse_poses;
  v.bounds = BoundsOf(est, rejection.kept);
  if (truth) {
    const ErrorBounds registration = BoundsOf(regerr, rejection.kept);
    v.registration_error_max_t = registration.max_e_t;
    v.registration_error_max_theta = registration.max_e_theta;
  }
  std::vector<double> diffs;
  int kept = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const MethodPose& p = poses[k];
    const bool right = std::isfinite(p.fitness) && p.registration_error.e_t <= tol.bound_t;
    if (rejection.kept[k]) {
      ++kept;
      v.mean_fitness += p.fitness;
      if (truth) diffs.push_back(std::abs(p.estimated.e_t - p.truth.e_t));
      if (truth && !right) v.kept_but_wrong_poses.push_back(p.pose);
    } else {
      v.rejected_poses.push_back(p.pose);
      if (truth && right) v.rejected_but_right_poses.push_back(p.pose);
    }
  }
  if (kept > 0) v.mean_fitness /= kept;
  v.median_abs_e_t_difference = Median(diffs);
  v.success_percent = SuccessRate(static_cast<int>(poses.size()), rejection.rejected);
  if (!truth) {
    v.not_judged.push_back(
        "what the rejection got wrong, the registration's own error: they need the truth");
  }

  char line[256];
  if (v.success_percent < tol.min_success_percent) {
    std::snprintf(line, sizeof line, "success rate %.1f %% below %.0f %%", v.success_percent,
                  tol.min_success_percent);
    v.reasons.push_back(line);
  }
  // The bounds the verdict judges: the identified model's or Eq. 7.1's, or those the
  // reference names.
  const bool by_model = tol.estimator == BoundEstimator::kModel;
  if (reference && reference->judged) {
    BoundReasons(*reference->judged, *reference, reference->judged_name.c_str(), tol, v.reasons);
    v.not_judged.push_back(
        std::string("the ") + (by_model ? "model-based" : "Eq. 7.1") +
        " bounds over every kept pose: " + (truth ? "" : "no truth to judge them against; ") +
        "judged instead: " + reference->judged_name + " against the " + reference->name);
  } else if (by_model && !model.bounds) {
    std::snprintf(line, sizeof line,
                  "%d kept poses are too few for the model-based bounds (%d parameters; at "
                  "least %d poses)",
                  v.bounds.count, model.parameters, (2 * model.parameters + 5) / 6);
    v.reasons.push_back(line);
  } else if (reference) {
    BoundReasons(by_model ? *model.bounds : v.bounds, *reference,
                 by_model ? "model-based" : "Eq. 7.1", tol, v.reasons);
  } else {
    v.not_judged.push_back(
        "the bounds: no truth to judge them against, and no tracker measurement of them");
  }
  v.pass = v.reasons.empty();
  return v;
}

}  // namespace

PoseRejection RejectPoses(const std::vector<MethodPose>& poses,
                          const FitnessRejectionSettings& fitness, double min_points_fraction) {
  std::vector<double> scores, counts;
  for (const MethodPose& p : poses) {
    scores.push_back(p.fitness);
    counts.push_back(p.hand_points);
  }
  PoseRejection r;
  r.fitness = RejectByFitness(scores, fitness);
  r.kept = r.fitness.kept;
  r.rejected = r.fitness.rejected;
  const std::vector<bool> dense = KeepByPointCount(counts, min_points_fraction);
  for (std::size_t k = 0; k < dense.size(); ++k) {
    if (dense[k] || !r.kept[k]) continue;
    r.kept[k] = false;
    ++r.rejected;
    r.sparse_poses.push_back(poses[k].pose);
  }
  return r;
}

MethodVerdict JudgeMethod(const std::vector<MethodPose>& poses, const PoseRejection& rejection,
                          const ErrorBounds& true_bounds, const ModelBoundsInput& model,
                          const VerdictTolerances& tol) {
  BoundsReference truth;
  truth.bounds = true_bounds;
  return Judge(poses, rejection, true, truth, model, tol);
}

MethodVerdict JudgeMethodWithoutTruth(const std::vector<MethodPose>& poses,
                                      const PoseRejection& rejection,
                                      const std::optional<BoundsReference>& reference,
                                      const ModelBoundsInput& model, const VerdictTolerances& tol) {
  return Judge(poses, rejection, false, reference, model, tol);
}

}  // namespace twinbench
