// A study's records (tools/engine/study_engine.hpp): a twin's line of twins.jsonl to JSON and
// back, and study.json.
#include <algorithm>
#include <cmath>

#include "tools/engine/schema.hpp"
#include "tools/engine/schema_parts.hpp"
#include "tools/engine/study_engine.hpp"

namespace twinbench {
namespace {

using nlohmann::json;

json Reasons(const std::vector<std::string>& v) { return json(v); }

json ParameterJson(const TwinParameterOutcome& p) {
  return {{"name", p.name},
          {"unit", p.unit},
          {"estimate", p.estimate},
          {"standard_error", p.standard_error},
          {"true", p.truth},
          {"tolerance", p.tolerance},
          {"checked", p.checked},
          {"judged", p.judged},
          {"within_tolerance", p.within_tolerance}};
}

TwinParameterOutcome ParameterFrom(const JsonIn& j) {
  j.OnlyKeys({"name", "unit", "estimate", "standard_error", "true", "tolerance", "checked",
              "judged", "within_tolerance"});
  TwinParameterOutcome p;
  p.name = j.At("name").String();
  p.unit = j.At("unit").String();
  p.estimate = j.At("estimate").Number();
  p.standard_error = j.At("standard_error").Number();
  p.truth = j.At("true").Number();
  p.tolerance = j.At("tolerance").Number();
  p.checked = j.At("checked").Bool();
  p.judged = j.At("judged").Bool();
  p.within_tolerance = j.At("within_tolerance").Bool();
  return p;
}

json Parameters(const std::vector<TwinParameterOutcome>& v) {
  json a = json::array();
  for (const TwinParameterOutcome& p : v) a.push_back(ParameterJson(p));
  return a;
}

std::vector<TwinParameterOutcome> ParametersFrom(const JsonIn& j) {
  std::vector<TwinParameterOutcome> v;
  for (const JsonIn& p : j.Array()) v.push_back(ParameterFrom(p));
  return v;
}

json StatsJson(const SampleStats& s) {
  return {{"count", s.count}, {"mean", s.mean},     {"std", s.std}, {"min", s.min},
          {"p05", s.p05},     {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

// The z-scores sorted, each beside its normal quantile (the QQ plot's data).
json SortedZ(std::vector<double> z) {
  std::sort(z.begin(), z.end());
  json a = json::array();
  for (std::size_t i = 0; i < z.size(); ++i) {
    a.push_back({{"z", z[i]}, {"normal_quantile", NormalQuantile((i + 0.5) / z.size())}});
  }
  return a;
}

json ConfusionJson(const VerdictConfusion& c) {
  return {{"passed_and_right", c.pass_right},
          {"passed_although_wrong", c.pass_wrong},
          {"failed_and_right", c.fail_right},
          {"failed_although_right", c.fail_wrong},
          {"correct_fraction", c.correct_fraction()}};
}

}  // namespace

json ToJson(const TwinResult& r) {
  json drawn = json::object();
  for (const auto& [key, values] : r.drawn) drawn[key] = values;
  json j = {{"schema_version", kSchemaVersion},
            {"twin", r.twin},
            {"scenario_seed", r.scenario_seed},
            {"drawn", drawn},
            {"timing",
             {{"campaign_s", r.timing.campaign_s},
              {"recover_s", r.timing.recover_s},
              {"identify_s", r.timing.identify_s},
              {"total_s", r.timing.total_s},
              {"rank", r.timing.rank}}}};
  if (r.failure) {
    j["failure"] = *r.failure;
    return j;
  }
  j["poses"] = r.poses;
  j["true_bounds"] = schema::Bounds(r.true_bounds);
  json methods = json::array();
  for (const TwinMethodOutcome& m : r.methods) {
    json mj = {{"method", m.method},
               {"kept", m.kept},
               {"rejected", m.rejected},
               {"success_percent", m.success_percent},
               {"bounds", schema::Bounds(m.bounds)},
               {"pass", m.pass},
               {"reasons", Reasons(m.reasons)},
               {"pass_without_truth", m.pass_without_truth},
               {"reasons_without_truth", Reasons(m.reasons_without_truth)}};
    if (m.model_bounds) mj["model_bounds"] = schema::Bounds(*m.model_bounds);
    methods.push_back(mj);
  }
  j["methods"] = methods;
  if (r.recover) {
    const TwinRecoverOutcome& o = *r.recover;
    j["recover"] = {{"source", o.source},
                    {"pass", o.pass},
                    {"reasons", Reasons(o.reasons)},
                    {"pass_without_truth", o.pass_without_truth},
                    {"reasons_without_truth", Reasons(o.reasons_without_truth)},
                    {"adequate", o.adequate},
                    {"held_out_after_mm", o.held_out_after_mm},
                    {"parameters", Parameters(o.parameters)}};
  }
  if (r.identify) {
    const TwinIdentifyOutcome& o = *r.identify;
    j["identify"] = {{"samples", o.samples},
                     {"hand_seen", o.hand_seen},
                     {"rung", o.rung},
                     {"cv_rms_mm", o.cv_rms_mm},
                     {"cv_rms_deg", o.cv_rms_deg},
                     {"urdf_check_mm", o.urdf_check_mm},
                     {"parameters", Parameters(o.parameters)}};
  }
  return j;
}

TwinResult TwinResultFromJson(const json& value, const std::string& where) {
  const JsonIn j(value, where);
  CheckSchemaVersion(j, kSchemaVersion);
  j.OnlyKeys({"schema_version", "twin", "scenario_seed", "drawn", "timing", "failure", "poses",
              "true_bounds", "methods", "recover", "identify"});
  TwinResult r;
  r.twin = j.At("twin").Int();
  if (r.twin < 0) j.At("twin").Fail("expected a twin index >= 0");
  const double seed = j.At("scenario_seed").Number();
  if (seed < 0 || seed > 4294967295.0 || seed != std::floor(seed)) {
    j.At("scenario_seed").Fail("expected an unsigned integer");
  }
  r.scenario_seed = static_cast<unsigned>(seed);
  for (const auto& [key, v] : j.At("drawn").Members()) {
    r.drawn.emplace_back(key, schema::Strings(v));
  }
  const JsonIn t = j.At("timing");
  t.OnlyKeys({"campaign_s", "recover_s", "identify_s", "total_s", "rank"});
  r.timing.campaign_s = t.At("campaign_s").Number();
  r.timing.recover_s = t.At("recover_s").Number();
  r.timing.identify_s = t.At("identify_s").Number();
  r.timing.total_s = t.At("total_s").Number();
  r.timing.rank = t.At("rank").Int();
  if (const auto f = j.Find("failure")) {
    r.failure = f->String();
    return r;
  }
  r.poses = j.At("poses").Int();
  r.true_bounds = schema::Bounds(j.At("true_bounds"));
  for (const JsonIn& mj : j.At("methods").Array()) {
    mj.OnlyKeys({"method", "kept", "rejected", "success_percent", "bounds", "model_bounds", "pass",
                 "reasons", "pass_without_truth", "reasons_without_truth"});
    TwinMethodOutcome m;
    m.method = mj.At("method").String();
    m.kept = mj.At("kept").Int();
    m.rejected = mj.At("rejected").Int();
    m.success_percent = mj.At("success_percent").Number();
    m.bounds = schema::Bounds(mj.At("bounds"));
    if (const auto b = mj.Find("model_bounds")) m.model_bounds = schema::Bounds(*b);
    m.pass = mj.At("pass").Bool();
    m.reasons = schema::Strings(mj.At("reasons"));
    m.pass_without_truth = mj.At("pass_without_truth").Bool();
    m.reasons_without_truth = schema::Strings(mj.At("reasons_without_truth"));
    r.methods.push_back(m);
  }
  if (const auto rj = j.Find("recover")) {
    rj->OnlyKeys({"source", "pass", "reasons", "pass_without_truth", "reasons_without_truth",
                  "adequate", "held_out_after_mm", "parameters"});
    TwinRecoverOutcome o;
    o.source = rj->At("source").String();
    o.pass = rj->At("pass").Bool();
    o.reasons = schema::Strings(rj->At("reasons"));
    o.pass_without_truth = rj->At("pass_without_truth").Bool();
    o.reasons_without_truth = schema::Strings(rj->At("reasons_without_truth"));
    o.adequate = rj->At("adequate").Bool();
    o.held_out_after_mm = rj->At("held_out_after_mm").Number();
    o.parameters = ParametersFrom(rj->At("parameters"));
    r.recover = o;
  }
  if (const auto ij = j.Find("identify")) {
    ij->OnlyKeys(
        {"samples", "hand_seen", "rung", "cv_rms_mm", "cv_rms_deg", "urdf_check_mm", "parameters"});
    TwinIdentifyOutcome o;
    o.samples = ij->At("samples").Int();
    o.hand_seen = ij->At("hand_seen").Int();
    o.rung = ij->At("rung").String();
    o.cv_rms_mm = ij->At("cv_rms_mm").Number();
    o.cv_rms_deg = ij->At("cv_rms_deg").Number();
    o.urdf_check_mm = ij->At("urdf_check_mm").Number();
    o.parameters = ParametersFrom(ij->At("parameters"));
    r.identify = o;
  }
  return r;
}

json ToJson(const StudySummary& s) {
  json j = {{"schema_version", kSchemaVersion},
            {"study", s.study},
            {"base", s.base},
            {"seed", s.seed},
            {"twins", s.twins},
            {"tolerance_mm", s.tolerances.bound_t * 1e3},
            {"tolerance_deg", s.tolerances.bound_theta * 180.0 / M_PI},
            {"finished", s.finished},
            {"failed", s.failed},
            {"twin_seconds", StatsJson(s.twin_seconds)}};
  json failures = json::array();
  for (const auto& [twin, why] : s.failures) failures.push_back({{"twin", twin}, {"failure", why}});
  j["failures"] = failures;
  json methods = json::array();
  for (const StudyMethodSummary& m : s.methods) {
    methods.push_back({{"method", m.method},
                       {"passed_with_truth", m.passed_with_truth},
                       {"max_bounds_within_tolerance", m.max_within},
                       {"model_bounds_within_tolerance", m.model_within},
                       {"verdict_without_truth", ConfusionJson(m.confusion)},
                       {"max_bound_minus_true_t_mm", StatsJson(m.max_t)},
                       {"max_bound_minus_true_theta_deg", StatsJson(m.max_theta)},
                       {"model_bound_minus_true_t_mm", StatsJson(m.model_t)},
                       {"model_bound_minus_true_theta_deg", StatsJson(m.model_theta)},
                       {"success_percent", StatsJson(m.success_percent)}});
  }
  j["methods"] = methods;
  if (s.recover_confusion) {
    j["recover"] = {{"twins", s.recover_twins},
                    {"passed_with_truth", s.recover_passed_with_truth},
                    {"verdict_without_truth", ConfusionJson(*s.recover_confusion)}};
  }
  json parameters = json::array();
  for (const StudyParameterSummary& p : s.parameters) {
    parameters.push_back({{"job", p.job},
                          {"name", p.name},
                          {"unit", p.unit},
                          {"checked", p.checked},
                          {"covered_95", p.covered},
                          {"coverage_95", p.coverage()},
                          {"judged", p.judged},
                          {"within_tolerance", p.within},
                          {"error", StatsJson(p.error)},
                          {"z_scores", SortedZ(p.z)}});
  }
  j["parameters"] = parameters;
  json pooled = json::array();
  for (const StudySummary::Pooled& p : s.pooled) {
    pooled.push_back({{"job", p.job},
                      {"checked", p.checked},
                      {"covered_95", p.covered},
                      {"coverage_95", p.checked ? static_cast<double>(p.covered) / p.checked : 0.0},
                      {"judged", p.judged},
                      {"within_tolerance", p.within}});
  }
  j["pooled"] = pooled;
  return j;
}

}  // namespace twinbench
