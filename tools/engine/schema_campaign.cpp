// summary.json: the CampaignResult.

#include "tools/engine/output_file.hpp"
#include "tools/engine/schema.hpp"
#include "tools/engine/schema_parts.hpp"

namespace twinbench {

using schema::kDeg;

namespace {

nlohmann::json ModelBoundsJson(const ModelBoundsResult& m) {
  nlohmann::json j = schema::Bounds(m.bounds);
  j["rank"] = m.rank;
  j["parameters"] = m.parameters;
  j["per_pose"] = nlohmann::json::array();
  for (const auto& p : m.per_pose) {
    j["per_pose"].push_back(
        {{"pose", p.pose}, {"e_t_mm", p.error.e_t * 1e3}, {"e_theta_deg", p.error.e_theta / kDeg}});
  }
  return j;
}

ModelBoundsResult ModelBoundsFrom(const JsonIn& j) {
  ModelBoundsResult m;
  m.rank = j.At("rank").Int();
  m.parameters = j.At("parameters").Int();
  for (const JsonIn& p : j.At("per_pose").Array()) {
    p.OnlyKeys({"pose", "e_t_mm", "e_theta_deg"});
    ModelBoundsResult::PoseTuple t;
    t.pose = p.At("pose").Int();
    t.error.e_t = p.At("e_t_mm").Number() * 1e-3;
    t.error.e_theta = p.At("e_theta_deg").Number() * kDeg;
    m.per_pose.push_back(t);
  }
  j.OnlyKeys({"count", "max_e_t_mm", "mean_e_t_mm", "std_e_t_mm", "max_e_theta_deg",
              "mean_e_theta_deg", "std_e_theta_deg", "rank", "parameters", "per_pose"});
  m.bounds.count = j.At("count").Int();
  m.bounds.max_e_t = j.At("max_e_t_mm").Number() * 1e-3;
  m.bounds.mean_e_t = j.At("mean_e_t_mm").Number() * 1e-3;
  m.bounds.std_e_t = j.At("std_e_t_mm").Number() * 1e-3;
  m.bounds.max_e_theta = j.At("max_e_theta_deg").Number() * kDeg;
  m.bounds.mean_e_theta = j.At("mean_e_theta_deg").Number() * kDeg;
  m.bounds.std_e_theta = j.At("std_e_theta_deg").Number() * kDeg;
  return m;
}

nlohmann::json MethodJson(const MethodResult& m) {
  const MethodVerdict& v = m.verdict;
  nlohmann::json j = {{"success_percent", v.success_percent},
                      {"bounds", schema::Bounds(v.bounds)},
                      {"model_bounds", m.model ? ModelBoundsJson(*m.model) : nlohmann::json()},
                      {"bound_estimator", BoundEstimatorName(m.estimator)},
                      {"median_abs_e_t_difference_mm", v.median_abs_e_t_difference * 1e3},
                      {"registration_error_max_mm", v.registration_error_max_t * 1e3},
                      {"registration_error_max_deg", v.registration_error_max_theta / kDeg},
                      {"fitness_threshold", v.fitness_threshold},
                      {"fitness_center", v.fitness_center},
                      {"mean_fitness", v.mean_fitness},
                      {"rejected", v.rejected},
                      {"rejected_poses", v.rejected_poses},
                      {"rejected_sparse_poses", v.rejected_sparse_poses},
                      {"rejected_but_right", static_cast<int>(v.rejected_but_right_poses.size())},
                      {"rejected_but_right_poses", v.rejected_but_right_poses},
                      {"kept_but_wrong", static_cast<int>(v.kept_but_wrong_poses.size())},
                      {"kept_but_wrong_poses", v.kept_but_wrong_poses},
                      {"mean_ms", m.mean_ms},
                      {"pass", v.pass},
                      {"reasons", v.reasons}};
  if (!v.truth) {
    // Without the truth: what needs it is not there, and what could not be judged is said.
    for (const char* key : {"median_abs_e_t_difference_mm", "registration_error_max_mm",
                            "registration_error_max_deg", "rejected_but_right",
                            "rejected_but_right_poses", "kept_but_wrong", "kept_but_wrong_poses"}) {
      j.erase(key);
    }
  }
  if (!v.not_judged.empty()) j["not_judged"] = v.not_judged;
  return j;
}

MethodResult MethodFrom(const std::string& name, const JsonIn& j) {
  j.OnlyKeys({"success_percent",
              "bounds",
              "model_bounds",
              "bound_estimator",
              "median_abs_e_t_difference_mm",
              "registration_error_max_mm",
              "registration_error_max_deg",
              "fitness_threshold",
              "fitness_center",
              "mean_fitness",
              "rejected",
              "rejected_poses",
              "rejected_sparse_poses",
              "rejected_but_right",
              "rejected_but_right_poses",
              "kept_but_wrong",
              "kept_but_wrong_poses",
              "mean_ms",
              "pass",
              "reasons",
              "not_judged"});
  MethodResult m;
  const std::optional<RegistrationMethod> method = ParseMethod(name);
  if (!method) j.Fail("not a registration method (fk-icp, sift, fpfh, shot, cshot)");
  m.method = *method;
  MethodVerdict& v = m.verdict;
  v.success_percent = j.At("success_percent").Number();
  v.bounds = schema::Bounds(j.At("bounds"));
  if (const auto b = j.FindNonNull("model_bounds")) m.model = ModelBoundsFrom(*b);
  m.estimator = schema::Named(j.At("bound_estimator"),
                              {BoundEstimator::kModel, BoundEstimator::kMax}, &BoundEstimatorName);
  // Without the truth (a real robot's recording) its keys are not there.
  v.truth = j.Find("registration_error_max_mm").has_value();
  if (v.truth) {
    v.median_abs_e_t_difference = j.At("median_abs_e_t_difference_mm").Number() * 1e-3;
    v.registration_error_max_t = j.At("registration_error_max_mm").Number() * 1e-3;
    v.registration_error_max_theta = j.At("registration_error_max_deg").Number() * kDeg;
  }
  v.fitness_threshold = j.At("fitness_threshold").Number();
  v.fitness_center = j.At("fitness_center").Number();
  v.mean_fitness = j.At("mean_fitness").Number();
  v.rejected = j.At("rejected").Int();
  v.rejected_poses = j.At("rejected_poses").Ints();
  v.rejected_sparse_poses = j.At("rejected_sparse_poses").Ints();
  if (v.truth) {
    v.rejected_but_right_poses = j.At("rejected_but_right_poses").Ints();
    v.kept_but_wrong_poses = j.At("kept_but_wrong_poses").Ints();
    if (j.At("rejected_but_right").Int() != static_cast<int>(v.rejected_but_right_poses.size()) ||
        j.At("kept_but_wrong").Int() != static_cast<int>(v.kept_but_wrong_poses.size())) {
      j.Fail("counts that differ from their pose lists");
    }
  }
  if (const auto n = j.Find("not_judged")) v.not_judged = schema::Strings(*n);
  m.mean_ms = j.At("mean_ms").Number();
  v.pass = j.At("pass").Bool();
  v.reasons = schema::Strings(j.At("reasons"));
  return m;
}

nlohmann::json TrackerJson(const TrackerSummary& t, bool truth) {
  nlohmann::json j = {{"seen", t.seen}, {"bounds", schema::Bounds(t.bounds)}};
  if (truth) {
    j["true_bounds"] = schema::Bounds(t.true_bounds);
    j["vs_truth_max_mm"] = t.vs_truth_max_mm;
    j["vs_truth_max_deg"] = t.vs_truth_max_deg;
  }
  if (t.calibration_failure) j["calibration_failure"] = *t.calibration_failure;
  if (t.calibration) {
    const TrackerCalibrationReport& c = *t.calibration;
    j["calibration"] = {{"hand_calibrations", c.hand_calibrations},
                        {"hand_reference_poses", c.hand_reference_poses},
                        {"head_calibrations", c.head_calibrations},
                        {"head_torso_angles", c.head_torso_angles},
                        {"summary", c.summary},
                        {"rejected", c.rejected}};
  }
  return j;
}

TrackerSummary TrackerFrom(const JsonIn& j, bool truth) {
  j.OnlyKeys({"seen", "bounds", "true_bounds", "vs_truth_max_mm", "vs_truth_max_deg",
              "calibration_failure", "calibration"});
  TrackerSummary t;
  t.seen = j.At("seen").Int();
  t.bounds = schema::Bounds(j.At("bounds"));
  if (truth) {
    t.true_bounds = schema::Bounds(j.At("true_bounds"));
    t.vs_truth_max_mm = j.At("vs_truth_max_mm").Number();
    t.vs_truth_max_deg = j.At("vs_truth_max_deg").Number();
  }
  if (const auto f = j.Find("calibration_failure")) t.calibration_failure = f->String();
  if (const auto c = j.Find("calibration")) {
    c->OnlyKeys({"hand_calibrations", "hand_reference_poses", "head_calibrations",
                 "head_torso_angles", "summary", "rejected"});
    TrackerCalibrationReport r;
    r.hand_calibrations = c->At("hand_calibrations").Int();
    r.hand_reference_poses = c->At("hand_reference_poses").Int();
    r.head_calibrations = c->At("head_calibrations").Int();
    r.head_torso_angles = c->At("head_torso_angles").Int();
    r.summary = schema::Strings(c->At("summary"));
    r.rejected = schema::Strings(c->At("rejected"));
    t.calibration = r;
  }
  return t;
}

nlohmann::json DesignJson(const PoseDesignReport& d) {
  nlohmann::json params = nlohmann::json::array();
  for (const auto& p : d.parameters) {
    params.push_back(
        {{"name", ParameterName(p.id)},
         {"unit", p.id.group == ParameterGroup::kStiffness ? "%" : ParameterUnit(p.id)},
         {"tolerance", p.tolerance},
         {"in_criterion", p.in_criterion},
         {"se_random", p.se_random},
         {"se_designed", p.se_designed},
         {"se_all_candidates", p.se_all_candidates}});
  }
  return {
      {"candidates", d.candidates},
      {"reachable", d.reachable},
      {"unreachable_draws", d.unreachable_draws},
      {"fitted_poses", d.fitted_poses},
      {"chosen_candidates", d.chosen_candidates},
      {"sigma_mm", std::vector<double>{d.sigma_t[0] * 1e3, d.sigma_t[1] * 1e3, d.sigma_t[2] * 1e3}},
      {"sigma_deg",
       std::vector<double>{d.sigma_rot[0] / kDeg, d.sigma_rot[1] / kDeg, d.sigma_rot[2] / kDeg}},
      {"criterion_random", d.criterion_random},
      {"criterion_designed", d.criterion_designed},
      {"parameters", params},
      {"ms", d.ms}};
}

PoseDesignReport DesignFrom(const JsonIn& j) {
  j.OnlyKeys({"candidates", "reachable", "unreachable_draws", "fitted_poses", "chosen_candidates",
              "sigma_mm", "sigma_deg", "criterion_random", "criterion_designed", "parameters",
              "ms"});
  PoseDesignReport d;
  d.candidates = j.At("candidates").Int();
  d.reachable = j.At("reachable").Int();
  d.unreachable_draws = j.At("unreachable_draws").Int();
  d.fitted_poses = j.At("fitted_poses").Ints();
  d.chosen_candidates = j.At("chosen_candidates").Ints();
  d.sigma_t = j.At("sigma_mm").Numbers<3>(1e-3);
  d.sigma_rot = j.At("sigma_deg").Numbers<3>(kDeg);
  d.criterion_random = j.At("criterion_random").Number();
  d.criterion_designed = j.At("criterion_designed").Number();
  for (const JsonIn& p : j.At("parameters").Array()) {
    p.OnlyKeys({"name", "unit", "tolerance", "in_criterion", "se_random", "se_designed",
                "se_all_candidates"});
    PoseDesignReport::Parameter q;
    const std::optional<ParameterId> id = ParseParameterName(p.At("name").String());
    if (!id) p.At("name").Fail("not a parameter name");
    q.id = *id;
    p.At("unit").String();
    q.tolerance = p.At("tolerance").Number();
    q.in_criterion = p.At("in_criterion").Bool();
    q.se_random = p.At("se_random").Number();
    q.se_designed = p.At("se_designed").Number();
    q.se_all_candidates = p.At("se_all_candidates").Number();
    d.parameters.push_back(q);
  }
  d.ms = j.At("ms").Number();
  return d;
}

}  // namespace

const MethodResult* CampaignResult::Method(RegistrationMethod m) const {
  for (const MethodResult& r : methods) {
    if (r.method == m) return &r;
  }
  return nullptr;
}

nlohmann::json ToJson(const CampaignResult& r) {
  nlohmann::json j;
  j["schema_version"] = kSchemaVersion;
  j["scenario"] = r.scenario;
  j["poses"] = r.poses;
  j["target"] = RegistrationTargetName(r.target);
  j["wall_s"] = r.run.wall_s;
  j["processed_now"] = r.run.processed_now;
  j["threads"] = r.run.threads;
  if (r.truth) {
    j["true_bounds"] = schema::Bounds(r.true_bounds);
  } else {
    j["truth"] = false;  // a real robot's recording: nothing against the truth
  }
  j["tolerances"] = {{"bound_mm", r.tolerances.bound_t * 1e3},
                     {"bound_deg", r.tolerances.bound_theta / kDeg},
                     {"min_success_percent", r.tolerances.min_success_percent}};
  if (r.pose_design) j["pose_design"] = DesignJson(*r.pose_design);
  if (r.tracker) j["tracker"] = TrackerJson(*r.tracker, r.truth);
  j["methods"] = nlohmann::json::object();
  for (const MethodResult& m : r.methods) j["methods"][MethodName(m.method)] = MethodJson(m);
  if (!r.skipped_samples.empty()) {
    nlohmann::json skipped = nlohmann::json::array();
    for (const SkippedSample& k : r.skipped_samples) {
      skipped.push_back({{"pose", k.pose}, {"reason", k.reason}});
    }
    j["skipped_samples"] = skipped;
  }
  j["verdict"] = r.pass ? "pass" : "fail";
  return j;
}

CampaignResult CampaignResultFromJson(const nlohmann::json& json, const std::string& where) {
  const JsonIn j(json, where);
  CheckSchemaVersion(j, kSchemaVersion);
  j.OnlyKeys({"schema_version", "scenario", "poses", "target", "wall_s", "processed_now", "threads",
              "true_bounds", "truth", "tolerances", "pose_design", "tracker", "methods",
              "skipped_samples", "verdict"});
  CampaignResult r;
  r.scenario = j.At("scenario").String();
  r.poses = j.At("poses").Int();
  r.target =
      schema::Named(j.At("target"), {RegistrationTarget::kModel, RegistrationTarget::kDesign},
                    &RegistrationTargetName);
  r.run.wall_s = j.At("wall_s").Number();
  r.run.processed_now = j.At("processed_now").Int();
  r.run.threads = j.At("threads").Int();
  r.truth = true;
  if (const auto t = j.Find("truth")) {
    if (t->Bool()) t->Fail("expected false (a campaign with the truth has true_bounds instead)");
    r.truth = false;
  }
  if (r.truth) r.true_bounds = schema::Bounds(j.At("true_bounds"));
  const JsonIn tol = j.At("tolerances");
  tol.OnlyKeys({"bound_mm", "bound_deg", "min_success_percent"});
  r.tolerances.bound_t = tol.At("bound_mm").Number() * 1e-3;
  r.tolerances.bound_theta = tol.At("bound_deg").Number() * kDeg;
  r.tolerances.min_success_percent = tol.At("min_success_percent").Number();
  if (const auto d = j.Find("pose_design")) r.pose_design = DesignFrom(*d);
  if (const auto t = j.Find("tracker")) r.tracker = TrackerFrom(*t, r.truth);
  for (const auto& [name, m] : j.At("methods").Members()) r.methods.push_back(MethodFrom(name, m));
  if (!r.methods.empty()) r.tolerances.estimator = r.methods.front().estimator;
  if (const auto k = j.Find("skipped_samples")) {
    for (const JsonIn& e : k->Array()) {
      e.OnlyKeys({"pose", "reason"});
      r.skipped_samples.push_back({e.At("pose").Int(), e.At("reason").String()});
    }
  }
  const std::string verdict = j.At("verdict").String();
  if (verdict != "pass" && verdict != "fail") j.At("verdict").Fail("expected pass or fail");
  r.pass = verdict == "pass";
  return r;
}

CampaignResult ReadCampaignResult(const std::filesystem::path& file) {
  return CampaignResultFromJson(ParseJsonFile(file.string()), file.string());
}

void WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& j) {
  WriteFileAtomically(file, j.dump(2) + '\n');
}

}  // namespace twinbench
