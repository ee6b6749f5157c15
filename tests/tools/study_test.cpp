// The study engine's records and aggregation on synthetic twins with known answers: the
// confusion tables, the bounds' errors, the estimates' coverage and tolerance counts, the
// statistics; a twin's record to JSON and back, and malformed records.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tools/engine/json_reader.hpp"
#include "tools/engine/study_engine.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TwinResult Twin(int k, bool pass, bool pass_blind, double est_t, double true_t) {
  TwinResult r;
  r.twin = k;
  r.scenario_seed = 100 + k;
  r.drawn = {{"errors.joint_offsets_deg", {"0.1", "-0.2"}}};
  r.poses = 10;
  r.true_bounds.max_e_t = true_t;
  r.true_bounds.max_e_theta = 0.1 * kDeg;
  TwinMethodOutcome m;
  m.method = "fk-icp";
  m.kept = 9;
  m.rejected = 1;
  m.success_percent = 90;
  m.bounds.max_e_t = est_t;
  m.bounds.max_e_theta = 0.12 * kDeg;
  m.model_bounds = ErrorBounds{};
  m.model_bounds->max_e_t = true_t + 0.5e-3;
  m.model_bounds->max_e_theta = 0.1 * kDeg;
  m.pass = pass;
  m.pass_without_truth = pass_blind;
  m.reasons = pass ? std::vector<std::string>{} : std::vector<std::string>{"bound off"};
  r.methods.push_back(m);
  r.timing.total_s = 1.0 + k;
  return r;
}

TEST(StudyAggregate, ConfusionBoundsAndCoverageOnKnownTwins) {
  StudyConfig config;
  config.path = "s.yaml";
  config.twins = 6;
  // Verdicts (truth, blind): right pass x2, passed although wrong x1, failed although right x1,
  // right fail x1; one twin failed.
  std::vector<TwinResult> twins = {
      Twin(0, true, true, 2e-3, 1.5e-3), Twin(1, true, true, 2e-3, 2.5e-3),
      Twin(2, false, true, 3e-3, 1e-3), Twin(3, true, false, 2e-3, 2e-3),
      Twin(4, false, false, 5e-3, 1e-3)};
  TwinResult failed;
  failed.twin = 5;
  failed.failure = "IK could not reach";
  twins.push_back(failed);
  // Recover estimates: 1000 twins' worth on one parameter with z ~ N(0, 1) cover ~95 %; here
  // 5 twins with known z: 0.5, -1.0, 2.5 (out), 1.9, -3 (out) -> 3 of 5 covered.
  const double z[] = {0.5, -1.0, 2.5, 1.9, -3.0};
  for (int k = 0; k < 5; ++k) {
    TwinRecoverOutcome o;
    o.pass = k % 2 == 0;
    o.pass_without_truth = true;
    TwinParameterOutcome p;
    p.name = "stiffness_5";
    p.unit = "Nm/rad";
    p.truth = 6000;
    p.standard_error = 100;
    p.estimate = p.truth + z[k] * p.standard_error;
    p.tolerance = 250;
    p.checked = p.judged = true;
    p.within_tolerance = std::abs(z[k]) * 100 <= 250;
    o.parameters.push_back(p);
    TwinParameterOutcome unchecked = p;
    unchecked.name = "tcp_tx";
    unchecked.checked = unchecked.judged = false;
    o.parameters.push_back(unchecked);
    twins[k].recover = o;
  }
  // In any order.
  std::swap(twins[0], twins[4]);
  VerdictTolerances tol;
  tol.bound_t = 1e-3;
  tol.bound_theta = 0.2 * kDeg;
  const StudySummary s = AggregateStudy(config, twins, tol);
  EXPECT_EQ(s.finished, 6);
  EXPECT_EQ(s.failed, 1);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(s.failures[0].first, 5);
  ASSERT_EQ(s.methods.size(), 1u);
  const StudyMethodSummary& m = s.methods[0];
  EXPECT_EQ(m.confusion.pass_right, 2);
  EXPECT_EQ(m.confusion.pass_wrong, 1);
  EXPECT_EQ(m.confusion.fail_wrong, 1);
  EXPECT_EQ(m.confusion.fail_right, 1);
  EXPECT_DOUBLE_EQ(m.confusion.correct_fraction(), 3.0 / 5.0);
  EXPECT_EQ(m.passed_with_truth, 3);
  // Estimated - true: 0.5, -0.5, 2, 0, 4 mm, by twin.
  ASSERT_EQ(m.max_dt_mm.size(), 5u);
  EXPECT_NEAR(m.max_dt_mm[0], 0.5, 1e-9);
  EXPECT_NEAR(m.max_dt_mm[4], 4.0, 1e-9);
  EXPECT_NEAR(m.max_t.mean, 1.2, 1e-9);
  EXPECT_NEAR(m.max_t.median, 0.5, 1e-9);
  EXPECT_NEAR(m.max_theta.mean, 0.02, 1e-9);
  EXPECT_NEAR(m.model_t.mean, 0.5, 1e-9);
  EXPECT_NEAR(m.model_t.std, 0.0, 1e-9);
  // |estimated - true| <= 1 mm (and 0.02 deg <= 0.2 deg): twins 0, 1, 3 of Eq. 7.1; every
  // model-based one (0.5 mm).
  EXPECT_EQ(m.max_within, 3);
  EXPECT_EQ(m.model_within, 5);
  ASSERT_TRUE(s.recover_confusion);
  EXPECT_EQ(s.recover_twins, 5);
  EXPECT_EQ(s.recover_passed_with_truth, 3);
  EXPECT_EQ(s.recover_confusion->pass_right, 3);
  EXPECT_EQ(s.recover_confusion->pass_wrong, 2);
  ASSERT_EQ(s.parameters.size(), 2u);
  const StudyParameterSummary& k5 = s.parameters[0];
  EXPECT_EQ(k5.name, "stiffness_5");
  EXPECT_EQ(k5.checked, 5);
  EXPECT_EQ(k5.covered, 3);
  EXPECT_DOUBLE_EQ(k5.coverage(), 0.6);
  EXPECT_EQ(k5.judged, 5);
  EXPECT_EQ(k5.within, 4);  // all but z = -3
  EXPECT_NEAR(k5.error.mean, 100 * (0.5 - 1.0 + 2.5 + 1.9 - 3.0) / 5, 1e-9);
  ASSERT_EQ(s.pooled.size(), 1u);
  EXPECT_EQ(s.pooled[0].job, "recover");
  EXPECT_EQ(s.pooled[0].checked, 5);
  EXPECT_EQ(s.pooled[0].covered, 3);
  EXPECT_EQ(s.parameters[1].checked, 0);
  EXPECT_EQ(s.parameters[1].judged, 0);
}

TEST(StudyAggregate, CoverageOfHonestIntervalsIsNear95Percent) {
  StudyConfig config;
  config.twins = 2000;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<TwinResult> twins;
  for (int k = 0; k < 2000; ++k) {
    TwinResult r = Twin(k, true, true, 1e-3, 1e-3);
    TwinRecoverOutcome o;
    TwinParameterOutcome p;
    p.name = "joint_offset_1";
    p.standard_error = 0.01;
    p.truth = 0.3;
    p.estimate = p.truth + p.standard_error * noise(rng);
    p.checked = true;
    o.parameters.push_back(p);
    // An interval half as wide as it should be covers ~68 %.
    p.name = "joint_offset_2";
    p.standard_error = 0.005;
    p.estimate = p.truth + 0.01 * noise(rng);
    o.parameters.push_back(p);
    r.recover = o;
    twins.push_back(r);
  }
  const StudySummary s = AggregateStudy(config, twins);
  ASSERT_EQ(s.parameters.size(), 2u);
  const double se = std::sqrt(0.95 * 0.05 / 2000);
  EXPECT_NEAR(s.parameters[0].coverage(), 0.95, 4 * se);
  EXPECT_NEAR(s.parameters[1].coverage(), 0.683, 0.04);
  EXPECT_NEAR(s.parameters[0].error.std, 0.01, 0.001);
}

TEST(StudyAggregate, StatsOfKnownSamples) {
  const SampleStats s = StatsOf({4, 1, 3, 2, 5});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_NEAR(s.std, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.p05, 1.2, 1e-12);
  EXPECT_NEAR(s.p95, 4.8, 1e-12);
  EXPECT_EQ(StatsOf({}).count, 0);
}

TEST(StudyAggregate, NormalQuantiles) {
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-9);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959964, 1e-5);
  EXPECT_NEAR(NormalQuantile(0.025), -1.959964, 1e-5);
  EXPECT_NEAR(NormalQuantile(0.8413447), 1.0, 1e-5);
}

TEST(StudyRecord, RoundTripsAndRejectsMalformedRecords) {
  TwinResult r = Twin(3, false, true, 2e-3, 1e-3);
  TwinRecoverOutcome o;
  o.source = "registration (fk-icp)";
  o.reasons = {"joint_offset_3 off"};
  TwinParameterOutcome p;
  p.name = "joint_offset_3";
  p.unit = "deg";
  p.estimate = 0.31;
  p.standard_error = 0.004;
  p.truth = 0.3;
  p.tolerance = 0.02;
  p.checked = p.judged = p.within_tolerance = true;
  o.parameters = {p};
  r.recover = o;
  TwinIdentifyOutcome id;
  id.samples = 40;
  id.rung = "compliance";
  id.parameters = {p};
  r.identify = id;
  r.timing.rank = 1;
  const nlohmann::json j = ToJson(r);
  const TwinResult back = TwinResultFromJson(j, "t.jsonl: line 1");
  EXPECT_EQ(ToJson(back), j);
  EXPECT_EQ(back.twin, 3);
  EXPECT_EQ(back.drawn, r.drawn);
  ASSERT_TRUE(back.recover);
  EXPECT_EQ(back.recover->parameters[0].estimate, 0.31);
  EXPECT_EQ(back.timing.rank, 1);

  TwinResult failed;
  failed.twin = 9;
  failed.failure = "boom";
  EXPECT_EQ(TwinResultFromJson(ToJson(failed), "x").failure.value(), "boom");

  auto error_of = [](nlohmann::json bad) -> std::string {
    try {
      TwinResultFromJson(bad, "t.jsonl: line 2");
    } catch (const RecordError& e) {
      return e.what();
    }
    return "";
  };
  nlohmann::json bad = j;
  bad.erase("methods");
  EXPECT_NE(error_of(bad).find("t.jsonl: line 2"), std::string::npos);
  EXPECT_NE(error_of(bad).find("methods"), std::string::npos);
  bad = j;
  bad["twin"] = -1;
  EXPECT_NE(error_of(bad).find("twin"), std::string::npos);
  bad = j;
  bad["recover"]["parameters"][0]["estimate"] = "x";
  EXPECT_NE(error_of(bad).find("recover.parameters[0].estimate"), std::string::npos)
      << error_of(bad);
  bad = j;
  bad["surprise"] = 1;
  EXPECT_NE(error_of(bad).find("surprise"), std::string::npos);
  bad = j;
  bad["schema_version"] = 1;
  EXPECT_NE(error_of(bad).find("schema"), std::string::npos);
}

}  // namespace
}  // namespace twinbench
