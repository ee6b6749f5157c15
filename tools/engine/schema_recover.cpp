// recover.json: the RecoverResult.
#include "tools/engine/schema.hpp"
#include "tools/engine/schema_parts.hpp"

namespace twinbench {

using schema::kDeg;

namespace {

nlohmann::json Pair(double before, double after, double scale, bool divide = false) {
  return divide ? std::vector<double>{before / scale, after / scale}
                : std::vector<double>{before * scale, after * scale};
}

nlohmann::json ParameterJson(const ParameterResult& p) {
  const IdentifiedParameter& e = p.estimate;
  const ParameterJudgement& j = p.judgement;
  std::vector<std::string> coupled;
  for (const ParameterId& c : e.coupled_with) coupled.push_back(ParameterName(c));
  return {{"name", ParameterName(e.id)},
          {"unit", ParameterUnit(e.id)},
          {"identifiable", e.identifiable},
          {"estimate", e.value},
          {"standard_error", e.standard_error},
          {"true", j.truth ? nlohmann::json(*j.truth) : nlohmann::json()},
          {"coupled_with", coupled},
          {"judged", j.judged},
          {"determined", j.determined},
          {"tolerance", j.tolerance},
          {"within_tolerance", j.within_tolerance}};
}

ParameterId ParameterFrom(const JsonIn& j) {
  const std::optional<ParameterId> id = ParseParameterName(j.String());
  if (!id) j.Fail("not a parameter name");
  return *id;
}

ParameterResult ParameterFrom(const JsonIn& j, bool adequate, bool truth) {
  j.OnlyKeys({"name", "unit", "identifiable", "estimate", "standard_error", "true", "coupled_with",
              "judged", "determined", "tolerance", "within_tolerance"});
  ParameterResult p;
  p.estimate.id = ParameterFrom(j.At("name"));
  if (j.At("unit").String() != ParameterUnit(p.estimate.id)) j.At("unit").Fail("wrong unit");
  p.estimate.identifiable = j.At("identifiable").Bool();
  p.estimate.value = j.At("estimate").Number();
  p.estimate.standard_error = j.At("standard_error").Number();
  for (const JsonIn& c : j.At("coupled_with").Array()) {
    p.estimate.coupled_with.push_back(ParameterFrom(c));
  }
  ParameterJudgement& q = p.judgement;
  if (const auto t = j.FindNonNull("true")) q.truth = t->Number();
  q.judged = j.At("judged").Bool();
  q.determined = j.At("determined").Bool();
  q.tolerance = j.At("tolerance").Number();
  q.within_tolerance = j.At("within_tolerance").Bool();
  // As JudgeParameters and JudgeParametersWithoutTruth have it.
  q.undetermined = p.estimate.identifiable && (q.truth || !truth) &&
                   p.estimate.coupled_with.empty() && adequate && !q.determined;
  return p;
}

// A reference check as `<key>_mm` (before, after) and `<key>_per_pose`.
void ReferenceJson(const SourceFit::ReferenceCheck& c, const std::string& key, nlohmann::json& j) {
  j[key + "_mm"] = Pair(c.before, c.after, 1e3);
  nlohmann::json per_pose = nlohmann::json::array();
  for (const auto& h : c.per_pose) {
    per_pose.push_back(
        {{"pose", h.pose}, {"before_mm", h.before * 1e3}, {"after_mm", h.after * 1e3}});
  }
  j[key + "_per_pose"] = per_pose;
}

std::pair<double, double> PairFrom(const JsonIn& j, double scale);

std::optional<SourceFit::ReferenceCheck> ReferenceFrom(const JsonIn& j, const std::string& key) {
  const auto pair = j.Find(key + "_mm");
  const auto per_pose = j.Find(key + "_per_pose");
  if (!pair && !per_pose) return std::nullopt;
  SourceFit::ReferenceCheck c;
  std::tie(c.before, c.after) = PairFrom(j.At(key + "_mm"), 1e-3);
  for (const JsonIn& h : j.At(key + "_per_pose").Array()) {
    h.OnlyKeys({"pose", "before_mm", "after_mm"});
    c.per_pose.push_back(
        {h.At("pose").Int(), h.At("before_mm").Number() * 1e-3, h.At("after_mm").Number() * 1e-3});
  }
  return c;
}

nlohmann::json FitJson(const SourceFit& f) {
  nlohmann::json j;
  nlohmann::json outliers = nlohmann::json::array();
  for (const auto& o : f.outliers) outliers.push_back({{"pose", o.pose}, {"sigmas", o.sigmas}});
  j["outlier_poses"] = outliers;
  std::vector<std::string> undetermined;
  for (const ParameterId& id : f.undetermined) undetermined.push_back(ParameterName(id));
  j["undetermined"] = undetermined;
  j["model_bounds"] = {{"max_e_t_mm", f.model_max_e_t * 1e3},
                       {"max_e_theta_deg", f.model_max_e_theta / kDeg}};
  j["identified"] = true;
  j["ms"] = f.ms;
  j["rank"] = f.rank;
  j["chosen"] = f.chosen;
  j["condition_number"] = f.condition_number;
  j["converged"] = f.converged;
  j["iterations"] = f.iterations;
  j["rms_fit_mm"] = Pair(f.rms_t_before, f.rms_t_after, 1e3);
  j["rms_fit_deg"] = Pair(f.rms_rot_before, f.rms_rot_after, kDeg, true);
  j["held_out_vs_measurement_mm"] =
      Pair(f.held_out_measurement_before, f.held_out_measurement_after, 1e3);
  if (f.vs_truth) ReferenceJson(*f.vs_truth, "held_out_vs_truth", j);
  if (f.vs_tracker) ReferenceJson(*f.vs_tracker, "vs_tracker", j);
  if (f.measurement_spread) {
    j["measurement_spread_mm"] = f.measurement_spread->t * 1e3;
    j["measurement_spread_deg"] = f.measurement_spread->rot / kDeg;
  }
  if (f.noise) {
    const Vector6d& sd = f.noise->sigma;
    j["noise_sigma_tcp_frame"] = {{"t_mm", {sd[0] * 1e3, sd[1] * 1e3, sd[2] * 1e3}},
                                  {"w_deg", {sd[3] / kDeg, sd[4] / kDeg, sd[5] / kDeg}},
                                  {"reweightings", f.noise->reweightings},
                                  {"full_covariance", f.noise->full_covariance}};
  }
  nlohmann::json params = nlohmann::json::array();
  for (const ParameterResult& p : f.parameters) params.push_back(ParameterJson(p));
  j["parameters"] = params;
  return j;
}

std::pair<double, double> PairFrom(const JsonIn& j, double scale) {
  const std::vector<JsonIn> a = j.Array(2);
  return {a[0].Number() * scale, a[1].Number() * scale};
}

SourceFit FitFrom(const JsonIn& j, bool adequate, bool truth) {
  SourceFit f;
  for (const JsonIn& o : j.At("outlier_poses").Array()) {
    o.OnlyKeys({"pose", "sigmas"});
    f.outliers.push_back({o.At("pose").Int(), o.At("sigmas").Number()});
  }
  for (const JsonIn& u : j.At("undetermined").Array()) f.undetermined.push_back(ParameterFrom(u));
  const JsonIn mb = j.At("model_bounds");
  mb.OnlyKeys({"max_e_t_mm", "max_e_theta_deg"});
  f.model_max_e_t = mb.At("max_e_t_mm").Number() * 1e-3;
  f.model_max_e_theta = mb.At("max_e_theta_deg").Number() * kDeg;
  f.ms = j.At("ms").Number();
  f.rank = j.At("rank").Int();
  f.chosen = j.At("chosen").Int();
  f.condition_number = j.At("condition_number").NumberOrInfinity();
  f.converged = j.At("converged").Bool();
  f.iterations = j.At("iterations").Int();
  std::tie(f.rms_t_before, f.rms_t_after) = PairFrom(j.At("rms_fit_mm"), 1e-3);
  std::tie(f.rms_rot_before, f.rms_rot_after) = PairFrom(j.At("rms_fit_deg"), kDeg);
  std::tie(f.held_out_measurement_before, f.held_out_measurement_after) =
      PairFrom(j.At("held_out_vs_measurement_mm"), 1e-3);
  f.vs_truth = ReferenceFrom(j, "held_out_vs_truth");
  f.vs_tracker = ReferenceFrom(j, "vs_tracker");
  if (j.Find("measurement_spread_mm") || j.Find("measurement_spread_deg")) {
    f.measurement_spread = SourceFit::Spread{j.At("measurement_spread_mm").Number() * 1e-3,
                                             j.At("measurement_spread_deg").Number() * kDeg};
  }
  if (const auto n = j.Find("noise_sigma_tcp_frame")) {
    n->OnlyKeys({"t_mm", "w_deg", "reweightings", "full_covariance"});
    NoiseEstimate e;
    e.sigma << n->At("t_mm").Numbers<3>(1e-3), n->At("w_deg").Numbers<3>(kDeg);
    e.reweightings = n->At("reweightings").Int();
    e.full_covariance = n->At("full_covariance").Bool();
    f.noise = e;
  }
  for (const JsonIn& p : j.At("parameters").Array()) {
    f.parameters.push_back(ParameterFrom(p, adequate, truth));
  }
  return f;
}

nlohmann::json SourceJson(const SourceResult& s) {
  nlohmann::json j = s.identified ? FitJson(*s.identified) : nlohmann::json::object();
  j["fit_poses"] = s.fit_poses;
  j["held_out_poses"] = s.held_out_poses;
  j["identified"] = s.identified.has_value();
  if (s.identified) j["judged"] = s.judged;
  return j;
}

SourceResult SourceFrom(const std::string& name, const JsonIn& j, bool adequate, bool truth,
                        MeasurementSource judged) {
  SourceResult s;
  s.name = name;
  bool known = false;
  for (MeasurementSource m : schema::kSources) {
    if (name.rfind(MeasurementSourceName(m), 0) == 0) {
      s.source = m;
      known = true;
    }
  }
  if (!known) j.Fail("not a source (registration (<method>), tracker or truth)");
  s.fit_poses = j.At("fit_poses").Int();
  s.held_out_poses = j.At("held_out_poses").Int();
  s.judged = s.source == judged;
  if (!j.At("identified").Bool()) {
    j.OnlyKeys({"fit_poses", "held_out_poses", "identified"});
    return s;
  }
  j.OnlyKeys({"fit_poses",
              "held_out_poses",
              "identified",
              "outlier_poses",
              "undetermined",
              "model_bounds",
              "ms",
              "rank",
              "chosen",
              "condition_number",
              "converged",
              "iterations",
              "rms_fit_mm",
              "rms_fit_deg",
              "held_out_vs_measurement_mm",
              "held_out_vs_truth_mm",
              "held_out_vs_truth_per_pose",
              "vs_tracker_mm",
              "vs_tracker_per_pose",
              "judged",
              "measurement_spread_mm",
              "measurement_spread_deg",
              "noise_sigma_tcp_frame",
              "parameters"});
  if (j.At("judged").Bool() != s.judged) j.At("judged").Fail("differs from judged_source");
  s.identified = FitFrom(j, adequate, truth);
  return s;
}

nlohmann::json Shares(const ArmVector& v) {
  return std::vector<double>(v.data(), v.data() + kArmDof);
}

nlohmann::json AttributionJson(const AttributionResult& a) {
  nlohmann::json per_pose = nlohmann::json::array();
  for (std::size_t p = 0; p < a.poses.size(); ++p) {
    per_pose.push_back({{"pose", a.poses[p]},
                        {"offset_explained", Shares(a.shares.pose_offset[p])},
                        {"compliance_explained", Shares(a.shares.pose_compliance[p])}});
  }
  std::vector<double> offset_deg;
  for (int i = 0; i < kArmDof; ++i) offset_deg.push_back(a.shares.offset_value[i] / kDeg);
  return {{"per_pose", per_pose},
          {"offset_explained", Shares(a.shares.offset)},
          {"compliance_explained", Shares(a.shares.compliance)},
          {"offset_deg", offset_deg}};
}

AttributionResult AttributionFrom(const std::string& source, const JsonIn& j) {
  j.OnlyKeys({"per_pose", "offset_explained", "compliance_explained", "offset_deg"});
  AttributionResult a;
  a.source = source;
  for (const JsonIn& p : j.At("per_pose").Array()) {
    p.OnlyKeys({"pose", "offset_explained", "compliance_explained"});
    a.poses.push_back(p.At("pose").Int());
    a.shares.pose_offset.push_back(p.At("offset_explained").Numbers<kArmDof>());
    a.shares.pose_compliance.push_back(p.At("compliance_explained").Numbers<kArmDof>());
  }
  a.shares.offset = j.At("offset_explained").Numbers<kArmDof>();
  a.shares.compliance = j.At("compliance_explained").Numbers<kArmDof>();
  a.shares.offset_value = j.At("offset_deg").Numbers<kArmDof>(kDeg);
  return a;
}

nlohmann::json DesignJson(const std::vector<DesignCheck>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const DesignCheck& d : rows) {
    out.push_back(
        {{"name", ParameterName(d.id)},
         {"unit", d.id.group == ParameterGroup::kStiffness ? "%" : ParameterUnit(d.id)},
         {"tolerance", d.tolerance},
         {"se_random", d.se_random},
         {"se_designed", d.se_designed},
         {"se_achieved", d.se_achieved ? nlohmann::json(*d.se_achieved) : nlohmann::json()}});
  }
  return out;
}

std::vector<DesignCheck> DesignFrom(const JsonIn& j) {
  std::vector<DesignCheck> rows;
  for (const JsonIn& d : j.Array()) {
    d.OnlyKeys({"name", "unit", "tolerance", "se_random", "se_designed", "se_achieved"});
    DesignCheck c;
    c.id = ParameterFrom(d.At("name"));
    d.At("unit").String();
    c.tolerance = d.At("tolerance").Number();
    c.se_random = d.At("se_random").Number();
    c.se_designed = d.At("se_designed").Number();
    if (const auto a = d.FindNonNull("se_achieved")) c.se_achieved = a->Number();
    rows.push_back(c);
  }
  return rows;
}

}  // namespace

nlohmann::json ToJson(const RecoverResult& r) {
  nlohmann::json j;
  j["schema_version"] = kSchemaVersion;
  j["scenario"] = r.scenario;
  j["campaign"] = r.campaign;
  j["method"] = MethodName(r.method);
  j["sources"] = nlohmann::json::object();
  for (const SourceResult& s : r.sources) j["sources"][s.name] = SourceJson(s);
  if (r.pose_design) j["pose_design"] = DesignJson(*r.pose_design);
  if (r.adequacy) {
    j["adequacy"] = {{"unexplained_rms_mm", r.adequacy->rms_t * 1e3},
                     {"unexplained_rms_deg", r.adequacy->rms_rot / kDeg},
                     {"adequate", r.adequacy->adequate},
                     {"expect", r.expect_recovery ? "recovery" : "unexplained"}};
  }
  for (const AttributionResult& a : r.attribution) j["attribution"][a.source] = AttributionJson(a);
  j["verdict"] = r.pass ? "pass" : "fail";
  j["reasons"] = r.reasons;
  j["judged_source"] = MeasurementSourceName(r.judged_source);
  if (!r.truth) j["truth"] = false;  // a real robot's recording: nothing against the truth
  return j;
}

RecoverResult RecoverResultFromJson(const nlohmann::json& json, const std::string& where) {
  const JsonIn j(json, where);
  CheckSchemaVersion(j, kSchemaVersion);
  j.OnlyKeys({"schema_version", "scenario", "campaign", "method", "sources", "pose_design",
              "adequacy", "attribution", "verdict", "reasons", "judged_source", "truth"});
  RecoverResult r;
  r.scenario = j.At("scenario").String();
  r.campaign = j.At("campaign").String();
  const std::optional<RegistrationMethod> method = ParseMethod(j.At("method").String());
  if (!method) j.At("method").Fail("not a registration method");
  r.method = *method;
  r.judged_source = schema::Named(j.At("judged_source"), schema::kSources, &MeasurementSourceName);
  if (const auto t = j.Find("truth")) {
    if (t->Bool()) t->Fail("written only as false (no truth)");
    r.truth = false;
  }
  if (const auto a = j.Find("adequacy")) {
    a->OnlyKeys({"unexplained_rms_mm", "unexplained_rms_deg", "adequate", "expect"});
    Adequacy q;
    q.rms_t = a->At("unexplained_rms_mm").Number() * 1e-3;
    q.rms_rot = a->At("unexplained_rms_deg").Number() * kDeg;
    q.adequate = a->At("adequate").Bool();
    const std::string expect = a->At("expect").String();
    if (expect != "recovery" && expect != "unexplained") a->At("expect").Fail("unknown");
    r.expect_recovery = expect == "recovery";
    r.adequacy = q;
  }
  const bool adequate = !r.adequacy || r.adequacy->adequate;
  for (const auto& [name, s] : j.At("sources").Members()) {
    r.sources.push_back(SourceFrom(name, s, adequate, r.truth, r.judged_source));
  }
  if (const auto d = j.Find("pose_design")) r.pose_design = DesignFrom(*d);
  if (const auto a = j.Find("attribution")) {
    for (const auto& [name, s] : a->Members()) r.attribution.push_back(AttributionFrom(name, s));
  }
  const std::string verdict = j.At("verdict").String();
  if (verdict != "pass" && verdict != "fail") j.At("verdict").Fail("expected pass or fail");
  r.pass = verdict == "pass";
  for (const JsonIn& reason : j.At("reasons").Array()) r.reasons.push_back(reason.String());
  return r;
}

RecoverResult ReadRecoverResult(const std::filesystem::path& file) {
  return RecoverResultFromJson(ParseJsonFile(file.string()), file.string());
}

}  // namespace twinbench
