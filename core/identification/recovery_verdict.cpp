#include "core/identification/recovery_verdict.hpp"

#include <cmath>
#include <stdexcept>

namespace twinbench {

Adequacy AdequacyOf(const IdentificationResult& truth_fit, const RecoveryRules& rules) {
  Adequacy a;
  a.rms_t = truth_fit.rms_t_after;
  a.rms_rot = truth_fit.rms_rot_after;
  a.adequate = a.rms_t <= rules.max_unexplained_t && a.rms_rot <= rules.max_unexplained_rot;
  return a;
}

std::vector<ParameterJudgement> JudgeParameters(const std::vector<IdentifiedParameter>& parameters,
                                                const KinematicErrors& errors,
                                                const JointStiffness& stiffness,
                                                const ParameterTolerances& tolerances,
                                                bool adequate) {
  std::vector<ParameterJudgement> out;
  for (const IdentifiedParameter& p : parameters) {
    ParameterJudgement j;
    j.truth = TrueParameterValue(p.id, errors, stiffness);
    const double truth = j.truth ? *j.truth : NAN;
    j.tolerance = ParameterTolerance(p.id, tolerances, truth);
    j.determined = p.standard_error <= j.tolerance;
    const bool free_standing = p.identifiable && j.truth && p.coupled_with.empty() && adequate;
    j.judged = free_standing && j.determined;
    j.within_tolerance = !j.judged || std::abs(p.value - truth) <= j.tolerance;
    j.undetermined = free_standing && !j.determined;
    out.push_back(j);
  }
  return out;
}

std::vector<ParameterJudgement> JudgeParametersWithoutTruth(
    const std::vector<IdentifiedParameter>& parameters, const ParameterTolerances& tolerances) {
  std::vector<ParameterJudgement> out;
  for (const IdentifiedParameter& p : parameters) {
    ParameterJudgement j;
    j.tolerance = ParameterTolerance(p.id, tolerances, p.value);
    j.determined = p.standard_error <= j.tolerance;
    j.undetermined = p.identifiable && p.coupled_with.empty() && !j.determined;
    out.push_back(j);
  }
  return out;
}

std::vector<std::string> SourceFailures(const std::string& source,
                                        const std::vector<IdentifiedParameter>* parameters,
                                        const std::vector<ParameterJudgement>& judgements,
                                        const std::vector<HeldOutCheck>& checks, bool adequate,
                                        const RecoveryRules& rules, bool truth) {
  if (!parameters) return {source + ": too few poses"};
  if (parameters->size() != judgements.size()) {
    throw std::invalid_argument("SourceFailures: " + std::to_string(judgements.size()) +
                                " judgements for " + std::to_string(parameters->size()) +
                                " parameters");
  }
  std::vector<std::string> reasons;
  // Without the truth no estimate is judged: one the poses pin to its tolerance counts.
  int judged = 0;
  for (std::size_t k = 0; k < judgements.size(); ++k) {
    const IdentifiedParameter& p = (*parameters)[k];
    const ParameterJudgement& j = judgements[k];
    judged += truth ? j.judged : (p.identifiable && p.coupled_with.empty() && j.determined);
    if (!j.within_tolerance) {
      reasons.push_back(source + ": " + ParameterName(p.id) + " off by " +
                        std::to_string(std::abs(p.value - *j.truth)) + " " + ParameterUnit(p.id));
    }
  }
  if (adequate && rules.expect_recovery && judged == 0) {
    reasons.push_back(source + ": no parameter determined to its tolerance");
  }
  for (const HeldOutCheck& c : checks) {
    if (c.count > 0 && c.mean_after > rules.max_held_out_error + c.allowance) {
      reasons.push_back(source + ": " + c.poses + " mean TCP error after correction " +
                        std::to_string(c.mean_after * 1e3) + " mm against " + c.reference);
    }
  }
  return reasons;
}

std::optional<std::string> AdequacyFailure(const Adequacy& adequacy, const RecoveryRules& rules) {
  if (adequacy.adequate == rules.expect_recovery) return std::nullopt;
  if (rules.expect_recovery) {
    return "the model leaves " + std::to_string(adequacy.rms_t * 1e3) +
           " mm unexplained: the errors are not the chosen parameters'";
  }
  return std::string("the scenario expects an unexplained residual, the model explains the errors");
}

}  // namespace twinbench
