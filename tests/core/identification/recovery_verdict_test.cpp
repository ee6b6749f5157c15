// The recovery verdict's rules on hand-made estimates with known answers.
#include "core/identification/recovery_verdict.hpp"

#include <gtest/gtest.h>

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

IdentifiedParameter Estimate(ParameterId id, double value, double se, bool identifiable = true) {
  IdentifiedParameter p;
  p.id = id;
  p.value = value;
  p.standard_error = se;
  p.identifiable = identifiable;
  return p;
}

const ParameterId kOffset3{ParameterGroup::kJointOffsets, 2};
const ParameterId kStiffness5{ParameterGroup::kStiffness, 4};
const ParameterId kTcpZ{ParameterGroup::kTcp, 2};
const ParameterId kDockingRz{ParameterGroup::kDocking, 5};

TEST(RecoveryVerdict, JudgesOnlyWhatIsIdentifiableDeterminedAndHasATruth) {
  KinematicErrors errors;
  errors.joint_offsets[2] = 0.5 * kDeg;
  JointStiffness k;
  k.k_true[4] = 6000;
  ParameterTolerances tol;  // 0.02 deg, 5 %, 0.5 mm, 0.05 deg
  std::vector<IdentifiedParameter> p = {
      Estimate(kOffset3, 0.51, 0.005),   // within 0.02 deg, determined
      Estimate(kStiffness5, 6500, 100),  // 500 off, tolerance 300: OFF
      Estimate(kTcpZ, 0.3, 0.01),        // no truth
      Estimate(kDockingRz, 0.0, 0.0, false),
      Estimate({ParameterGroup::kStiffness, 6}, 10000, 900),  // SE over 5 % of 10000
  };
  p[0].coupled_with = {};
  k.k_true[6] = 10000;
  const auto j = JudgeParameters(p, errors, k, tol, /*adequate=*/true);
  ASSERT_EQ(j.size(), p.size());
  EXPECT_TRUE(j[0].judged && j[0].within_tolerance && j[0].determined);
  EXPECT_NEAR(*j[0].truth, 0.5, 1e-12);
  EXPECT_NEAR(j[0].tolerance, 0.02, 1e-12);
  EXPECT_TRUE(j[1].judged);
  EXPECT_FALSE(j[1].within_tolerance);
  EXPECT_NEAR(j[1].tolerance, 300, 1e-9);
  EXPECT_FALSE(j[2].truth);
  EXPECT_FALSE(j[2].judged);
  EXPECT_TRUE(j[2].within_tolerance);
  EXPECT_FALSE(j[3].judged);
  EXPECT_TRUE(j[4].undetermined);
  EXPECT_FALSE(j[4].judged);
  // A parameter that absorbs a confounded one is not judged.
  p[0].coupled_with = {kDockingRz};
  EXPECT_FALSE(JudgeParameters(p, errors, k, tol, true)[0].judged);
  // When the model cannot express the errors nothing is judged, nothing is undetermined.
  const auto inadequate = JudgeParameters(p, errors, k, tol, false);
  for (const auto& q : inadequate) EXPECT_FALSE(q.judged || q.undetermined);

  // The reasons: the estimate outside its tolerance, named with its unit.
  p[0].coupled_with = {};
  RecoveryRules rules;
  const auto judged = JudgeParameters(p, errors, k, tol, true);
  auto reasons = SourceFailures("registration (fk-icp)", &p, judged, {{15, 0.2e-3}}, true, rules);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_EQ(reasons[0], "registration (fk-icp): stiffness_5 off by 500.000000 Nm/rad");
  // The held-out error over the limit.
  reasons = SourceFailures("truth", &p, judged, {{15, 2e-3}}, true, rules);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons[1],
            "truth: held-out mean TCP error after correction 2.000000 mm against the truth");
  // Against the tracker its allowance is added to the limit: 1.4 mm passes, 1.6 mm fails.
  HeldOutCheck tracker{9, 1.4e-3, "the tracker", "tracker-seen", rules.tracker_allowance};
  EXPECT_EQ(SourceFailures("truth", &p, judged, {tracker}, true, rules).size(), 1u);
  tracker.mean_after = 1.6e-3;
  reasons = SourceFailures("truth", &p, judged, {tracker}, true, rules);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons[1],
            "truth: tracker-seen mean TCP error after correction 1.600000 mm against the tracker");
  // Not identified at all.
  reasons = SourceFailures("tracker", nullptr, {}, {}, true, rules);
  EXPECT_EQ(reasons, std::vector<std::string>{"tracker: too few poses"});
  EXPECT_THROW(SourceFailures("x", &p, {}, {}, true, rules), std::invalid_argument);
}

TEST(RecoveryVerdict, WithoutTruthNothingIsJudgedButDeterminationCounts) {
  std::vector<IdentifiedParameter> p = {
      Estimate(kOffset3, 0.51, 0.005),   // SE within 0.02 deg: determined
      Estimate(kStiffness5, 6000, 400),  // tolerance 5 % of the estimate, 300: undetermined
      Estimate(kDockingRz, 0.0, 0.0, false),
  };
  const auto j = JudgeParametersWithoutTruth(p, ParameterTolerances{});
  ASSERT_EQ(j.size(), 3u);
  for (const auto& q : j) EXPECT_TRUE(!q.truth && !q.judged && q.within_tolerance);
  EXPECT_TRUE(j[0].determined);
  EXPECT_FALSE(j[0].undetermined);
  EXPECT_NEAR(j[1].tolerance, 300, 1e-9);
  EXPECT_TRUE(j[1].undetermined);
  EXPECT_FALSE(j[2].undetermined);  // not identifiable
  RecoveryRules rules;
  EXPECT_TRUE(SourceFailures("s", &p, j, {}, true, rules, /*truth=*/false).empty());
  // Judged as if with truth, nothing would count.
  EXPECT_EQ(SourceFailures("s", &p, j, {}, true, rules).size(), 1u);
  p.erase(p.begin());
  const auto rest = JudgeParametersWithoutTruth(p, ParameterTolerances{});
  EXPECT_EQ(SourceFailures("s", &p, rest, {}, true, rules, false),
            std::vector<std::string>{"s: no parameter determined to its tolerance"});
}

TEST(RecoveryVerdict, NothingDeterminedFailsARecoveryButNotAnUnexplainedCheck) {
  const std::vector<IdentifiedParameter> p = {
      Estimate({ParameterGroup::kStiffness, 6}, 5000, 2000)};
  JointStiffness k;
  k.k_true[6] = 5000;
  const auto j = JudgeParameters(p, {}, k, {}, true);
  RecoveryRules rules;
  EXPECT_EQ(SourceFailures("s", &p, j, {}, true, rules),
            std::vector<std::string>{"s: no parameter determined to its tolerance"});
  rules.expect_recovery = false;
  EXPECT_TRUE(SourceFailures("s", &p, j, {}, true, rules).empty());
}

TEST(RecoveryVerdict, AdequacyAgainstWhatTheScenarioExpects) {
  RecoveryRules rules;  // at most 0.05 mm, 0.01 deg unexplained
  IdentificationResult fit;
  fit.rms_t_after = 0.01e-3;
  fit.rms_rot_after = 0.001 * kDeg;
  Adequacy a = AdequacyOf(fit, rules);
  EXPECT_TRUE(a.adequate);
  EXPECT_FALSE(AdequacyFailure(a, rules));
  fit.rms_t_after = 0.2e-3;
  a = AdequacyOf(fit, rules);
  EXPECT_FALSE(a.adequate);
  EXPECT_EQ(*AdequacyFailure(a, rules),
            "the model leaves 0.200000 mm unexplained: the errors are not the chosen parameters'");
  rules.expect_recovery = false;
  EXPECT_FALSE(AdequacyFailure(a, rules));
  EXPECT_EQ(*AdequacyFailure(AdequacyOf(IdentificationResult{}, rules), rules),
            "the scenario expects an unexplained residual, the model explains the errors");
}

}  // namespace
}  // namespace twinbench
