// The study engine (tools/engine/study_engine.hpp): a twin's jobs and the aggregation.
#include "tools/engine/study_engine.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "sim/scenario.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/identify_engine.hpp"
#include "tools/engine/pose_log.hpp"
#include "tools/engine/recover_engine.hpp"
#include "tools/engine/schema.hpp"
#include "tools/identify_commands.hpp"
#include "tools/outputs.hpp"
#include "tools/timing.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

CampaignOverrides StudyOverrides(const StudyConfig& c) {
  CampaignOverrides o;
  o.poses = c.poses;
  o.methods = c.methods;
  return o;
}

// The records as a real robot's recording would give them: no truth.
std::vector<PoseRecord> WithoutTruth(std::vector<PoseRecord> records) {
  for (PoseRecord& r : records) r.truth = false;
  return records;
}

TwinMethodOutcome MethodOutcome(const MethodResult& with, const MethodResult& without) {
  TwinMethodOutcome m;
  m.method = MethodName(with.method);
  const MethodVerdict& v = with.verdict;
  m.rejected = v.rejected;
  m.kept = v.bounds.count;
  m.success_percent = v.success_percent;
  m.bounds = v.bounds;
  if (with.model) m.model_bounds = with.model->bounds;
  m.pass = v.pass;
  m.reasons = v.reasons;
  m.pass_without_truth = without.verdict.pass;
  m.reasons_without_truth = without.verdict.reasons;
  return m;
}

const SourceResult* JudgedSource(const RecoverResult& r) {
  for (const SourceResult& s : r.sources) {
    if (s.judged) return &s;
  }
  return nullptr;
}

TwinRecoverOutcome RecoverOutcome(const RecoverResult& with, const RecoverResult& without) {
  TwinRecoverOutcome o;
  o.pass = with.pass;
  o.reasons = with.reasons;
  o.pass_without_truth = without.pass;
  o.reasons_without_truth = without.reasons;
  o.adequate = !with.adequacy || with.adequacy->adequate;
  const SourceResult* s = JudgedSource(with);
  if (!s) return o;
  o.source = s->name;
  if (!s->identified) return o;
  const SourceFit& fit = *s->identified;
  if (fit.vs_truth) o.held_out_after_mm = fit.vs_truth->after * 1e3;
  for (const ParameterResult& p : fit.parameters) {
    TwinParameterOutcome q;
    q.name = ParameterName(p.estimate.id);
    q.unit = ParameterUnit(p.estimate.id);
    q.estimate = p.estimate.value;
    q.standard_error = p.estimate.standard_error;
    q.tolerance = p.judgement.tolerance;
    q.checked = p.estimate.identifiable && p.judgement.truth && p.estimate.coupled_with.empty() &&
                p.estimate.standard_error > 0.0;
    if (p.judgement.truth) q.truth = *p.judgement.truth;
    q.judged = p.judgement.judged;
    q.within_tolerance = p.judgement.judged && p.judgement.within_tolerance;
    o.parameters.push_back(q);
  }
  return o;
}

// A tree estimate in its report unit beside its truth (the rung's projected truth): lengths
// in mm, angles in deg, a compliance as the stiffness 1/c; tolerances the scenario's.
std::optional<TwinParameterOutcome> TreeOutcome(const TreeEstimate& e, const EstimateTruth& t,
                                                const ParameterTolerances& tol) {
  TwinParameterOutcome q;
  const TreeParameter& p = e.parameter;
  q.name = p.name;
  q.checked = t.judged && t.projected_known && e.standard_error > 0.0;
  q.truth = t.projected;
  if (p.unit == "m") {
    q.unit = "mm";
    q.estimate = e.value * 1e3;
    q.standard_error = e.standard_error * 1e3;
    q.truth = t.projected * 1e3;
    q.tolerance = tol.translation * 1e3;
  } else if (p.unit == "rad") {
    q.unit = "deg";
    q.estimate = e.value / kDeg;
    q.standard_error = e.standard_error / kDeg;
    q.truth = t.projected / kDeg;
    q.tolerance = (p.name.rfind("offset.", 0) == 0 ? tol.joint_angle : tol.rotation) / kDeg;
  } else {
    // A compliance c (rad/Nm or m/N) as the stiffness K = 1/c, its standard error by the
    // delta method.
    const std::size_t dot = p.name.find('.');
    q.name = "stiffness" + (dot == std::string::npos ? "" : p.name.substr(dot));
    q.unit = p.unit == "rad/Nm" ? "Nm/rad" : "N/m";
    if (!(e.value > 0.0) || !(t.projected > 0.0)) {
      q.checked = false;
      return q;
    }
    q.estimate = 1.0 / e.value;
    q.standard_error = e.standard_error / (e.value * e.value);
    q.truth = 1.0 / t.projected;
    q.tolerance = tol.stiffness_fraction * q.truth;
  }
  q.judged = q.checked;
  q.within_tolerance = q.judged && std::abs(q.estimate - q.truth) <= q.tolerance;
  return q;
}

TwinIdentifyOutcome IdentifyTwin(const StudyConfig& c, const Scenario& scenario,
                                 const fs::path& dir) {
  TrackerLogOptions tl;
  tl.samples = c.identify_samples;
  tl.frames = c.identify_frames;
  tl.payload_kg = c.identify_payload_kg;
  const TrackerLogCounts counts = WriteTrackerLog(scenario, tl, dir, /*progress=*/false);
  const IdentifyInputs in = LoadIdentifyInputs((dir / "identify.yaml").string());
  const IdentifyResult r = RunIdentify(in);
  TwinIdentifyOutcome o;
  o.samples = c.identify_samples;
  o.hand_seen = counts.hand_seen;
  const RungResult& rung = r.identification.rungs.back();
  o.rung = rung.name;
  if (!rung.cv_frames.empty()) {
    o.cv_rms_mm = rung.cv_frames[0].rms_t * 1e3;
    o.cv_rms_deg = rung.cv_frames[0].rms_r / kDeg;
  }
  o.urdf_check_mm = r.urdf_check_t * 1e3;
  const std::vector<EstimateTruth>* truth = r.truth.empty() ? nullptr : &r.truth.back();
  for (std::size_t i = 0; i < rung.parameters.size(); ++i) {
    const EstimateTruth t = truth && i < truth->size() ? (*truth)[i] : EstimateTruth{};
    if (auto q = TreeOutcome(rung.parameters[i], t, scenario.identification.rules.tolerances)) {
      o.parameters.push_back(*q);
    }
  }
  return o;
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double x = q * (sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(x));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (x - i) * (sorted[i + 1] - sorted[i]);
}

void Tally(VerdictConfusion& c, bool verdict, bool truth) {
  if (verdict) {
    (truth ? c.pass_right : c.pass_wrong)++;
  } else {
    (truth ? c.fail_wrong : c.fail_right)++;
  }
}

}  // namespace

StudySettings ResolveStudy(const std::string& study_file, const std::string& out_dir,
                           const std::string& model_dir) {
  StudySettings s;
  s.config = LoadStudyConfig(study_file);
  s.out_dir = OutputDir(out_dir, study_file, "study");
  const CampaignSettings base =
      ResolveCampaignSettings(s.config.base, StudyOverrides(s.config), "", model_dir);
  s.model_dir = base.model_dir;
  s.model_dir_given = !model_dir.empty();
  // Every twin's scenario read as the campaign will read it: a draw out of its key's range is
  // caught before any twin runs.
  const fs::path check =
      fs::temp_directory_path() / ("twinbench_study_check_" + std::to_string(::getpid()) + ".yaml");
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove(p, ec);
    }
  } remove{check};
  for (int k = 0; k < s.config.twins; ++k) {
    const TwinDraw draw = DrawTwin(s.config, k);
    WriteFileAtomically(check, draw.yaml);
    try {
      ResolveCampaignSettings(check.string(), StudyOverrides(s.config), "", s.model_dir.string());
    } catch (const YamlError& e) {
      std::string what = e.what();
      const std::string name = check.string();
      for (std::size_t at; (at = what.find(name)) != std::string::npos;) {
        what.replace(at, name.size(), "its scenario");
      }
      throw YamlError(study_file + ": twin " + std::to_string(k) +
                      ": the drawn scenario does not read (check vary:): " + what);
    }
  }
  return s;
}

PointCloud LoadStudyTarget(const StudySettings& s, const std::function<void()>& on_build) {
  const CampaignSettings base = ResolveCampaignSettings(
      s.config.base, StudyOverrides(s.config), "", s.model_dir_given ? s.model_dir.string() : "");
  return LoadRegistrationTarget(base, on_build);
}

fs::path TwinDir(const StudySettings& s, int twin) {
  char name[16];
  std::snprintf(name, sizeof name, "%04d", twin);
  return s.out_dir / "twins" / name;
}

TwinResult RunTwin(const StudySettings& s, const PointCloud& target, int twin) {
  const auto t0 = std::chrono::steady_clock::now();
  const StudyConfig& c = s.config;
  TwinResult r;
  r.twin = twin;
  const TwinDraw draw = DrawTwin(c, twin);
  r.scenario_seed = draw.scenario_seed;
  r.drawn = draw.values;
  const fs::path dir = TwinDir(s, twin);
  try {
    fs::create_directories(dir / "campaign");
    WriteFileAtomically(dir / "scenario.yaml", draw.yaml);
    const CampaignSettings cs =
        ResolveCampaignSettings((dir / "scenario.yaml").string(), StudyOverrides(c),
                                (dir / "campaign").string(), s.model_dir.string());
    // The campaign, as `twinbench campaign` writes it (its folder can be resumed or
    // recovered by the verbs).
    CampaignContext context = PrepareCampaign(cs, target, true, /*alongside=*/true);
    WriteJsonFile(cs.out_dir / "campaign.json", CampaignFingerprint(cs));
    PoseLog log(cs.out_dir / "poses.jsonl", /*resume=*/false);
    std::vector<int> poses;
    for (int i = 0; i < cs.verification().poses; ++i) poses.push_back(i);
    std::map<int, PoseRecord> done;
    const PoseRunStats stats =
        RunCampaignPoses(context, poses, 1, [&](const PoseRecord& p, const PoseProgress&) {
          log.Append(p);
          done.emplace(p.pose, p);
        });
    FinishTrackerCalibration(context);
    std::vector<PoseRecord> records;
    for (auto& [i, p] : done) records.push_back(std::move(p));
    CampaignResult campaign = EvaluateCampaign(records, cs);
    campaign.run = {stats.wall_s, stats.processed, stats.threads};
    campaign.pose_design = context.design;
    if (campaign.tracker) campaign.tracker->calibration_failure = context.tracker_failure;
    WriteJsonFile(cs.out_dir / "summary.json", ToJson(campaign));
    const std::vector<PoseRecord> blind = WithoutTruth(records);
    const CampaignResult campaign_blind = EvaluateCampaign(blind, cs);
    r.poses = campaign.poses;
    r.true_bounds = campaign.true_bounds;
    for (std::size_t m = 0; m < campaign.methods.size(); ++m) {
      r.methods.push_back(MethodOutcome(campaign.methods[m], campaign_blind.methods[m]));
    }
    r.timing.campaign_s = SecondsSince(t0);

    if (c.Has(StudyJob::kRecover)) {
      const auto t1 = std::chrono::steady_clock::now();
      const RecoverResult with = Recover(records, campaign, cs.scenario, cs.out_dir.string());
      const RecoverResult without =
          Recover(blind, campaign_blind, cs.scenario, cs.out_dir.string());
      fs::create_directories(dir / "recover");
      WriteJsonFile(dir / "recover" / "recover.json", ToJson(with));
      r.recover = RecoverOutcome(with, without);
      r.timing.recover_s = SecondsSince(t1);
    }
    if (c.Has(StudyJob::kIdentify)) {
      const auto t1 = std::chrono::steady_clock::now();
      r.identify = IdentifyTwin(c, cs.scenario, dir / "tracker_log");
      r.timing.identify_s = SecondsSince(t1);
    }
  } catch (const OutputError&) {
    throw;  // the machine's failure (a full disk), not the twin's: the study stops
  } catch (const std::exception& e) {
    r.failure = e.what();
    r.methods.clear();
    r.recover.reset();
    r.identify.reset();
  }
  r.timing.total_s = SecondsSince(t0);
  return r;
}

SampleStats StatsOf(std::vector<double> v) {
  SampleStats s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  s.min = v.front();
  s.max = v.back();
  s.p05 = Quantile(v, 0.05);
  s.median = Quantile(v, 0.5);
  s.p95 = Quantile(v, 0.95);
  return s;
}

double NormalQuantile(double p) {
  // Bisection on the CDF, 0.5 erfc(-x / sqrt 2).
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double VerdictConfusion::correct_fraction() const {
  return total() ? static_cast<double>(pass_right + fail_right) / total() : 0.0;
}

StudySummary AggregateStudy(const StudyConfig& config, const std::vector<TwinResult>& twins,
                            const VerdictTolerances& tolerances) {
  StudySummary s;
  s.tolerances = tolerances;
  s.study = config.path;
  s.base = config.base;
  s.seed = config.seed;
  s.twins = config.twins;
  std::vector<TwinResult> sorted = twins;
  std::sort(sorted.begin(), sorted.end(),
            [](const TwinResult& a, const TwinResult& b) { return a.twin < b.twin; });
  std::map<std::string, std::size_t> method_at, parameter_at;
  std::vector<double> seconds;
  auto parameter = [&](const std::string& job, const TwinParameterOutcome& p) {
    const std::string key = job + "/" + p.name;
    auto [it, fresh] = parameter_at.emplace(key, s.parameters.size());
    if (fresh) s.parameters.push_back({job, p.name, p.unit, {}, {}, {}, 0, 0, 0, 0});
    StudyParameterSummary& q = s.parameters[it->second];
    if (p.checked) {
      const double z = (p.estimate - p.truth) / p.standard_error;
      q.errors.push_back(p.estimate - p.truth);
      q.z.push_back(z);
      ++q.checked;
      q.covered += std::abs(z) <= 1.959964;
    }
    if (p.judged) {
      ++q.judged;
      q.within += p.within_tolerance;
    }
  };
  for (const TwinResult& t : sorted) {
    ++s.finished;
    seconds.push_back(t.timing.total_s);
    if (t.failure) {
      ++s.failed;
      s.failures.emplace_back(t.twin, *t.failure);
      continue;
    }
    for (const TwinMethodOutcome& m : t.methods) {
      auto [it, fresh] = method_at.emplace(m.method, s.methods.size());
      if (fresh) s.methods.push_back({});
      StudyMethodSummary& q = s.methods[it->second];
      q.method = m.method;
      q.max_dt_mm.push_back((m.bounds.max_e_t - t.true_bounds.max_e_t) * 1e3);
      q.max_dtheta_deg.push_back((m.bounds.max_e_theta - t.true_bounds.max_e_theta) / kDeg);
      if (m.model_bounds) {
        q.model_dt_mm.push_back((m.model_bounds->max_e_t - t.true_bounds.max_e_t) * 1e3);
        q.model_dtheta_deg.push_back((m.model_bounds->max_e_theta - t.true_bounds.max_e_theta) /
                                     kDeg);
      }
      auto within = [&](const ErrorBounds& b) {
        return std::abs(b.max_e_t - t.true_bounds.max_e_t) <= tolerances.bound_t &&
               std::abs(b.max_e_theta - t.true_bounds.max_e_theta) <= tolerances.bound_theta;
      };
      q.max_within += within(m.bounds);
      if (m.model_bounds) q.model_within += within(*m.model_bounds);
      q.success.push_back(m.success_percent);
      q.passed_with_truth += m.pass;
      Tally(q.confusion, m.pass_without_truth, m.pass);
    }
    if (t.recover) {
      if (!s.recover_confusion) s.recover_confusion.emplace();
      Tally(*s.recover_confusion, t.recover->pass_without_truth, t.recover->pass);
      ++s.recover_twins;
      s.recover_passed_with_truth += t.recover->pass;
      for (const TwinParameterOutcome& p : t.recover->parameters) parameter("recover", p);
    }
    if (t.identify) {
      for (const TwinParameterOutcome& p : t.identify->parameters) parameter("identify", p);
    }
  }
  for (StudyMethodSummary& q : s.methods) {
    q.max_t = StatsOf(q.max_dt_mm);
    q.max_theta = StatsOf(q.max_dtheta_deg);
    q.model_t = StatsOf(q.model_dt_mm);
    q.model_theta = StatsOf(q.model_dtheta_deg);
    q.success_percent = StatsOf(q.success);
  }
  for (StudyParameterSummary& q : s.parameters) {
    q.error = StatsOf(q.errors);
    auto it = std::find_if(s.pooled.begin(), s.pooled.end(),
                           [&](const StudySummary::Pooled& p) { return p.job == q.job; });
    if (it == s.pooled.end()) it = s.pooled.insert(s.pooled.end(), {q.job, 0, 0, 0, 0});
    it->checked += q.checked;
    it->covered += q.covered;
    it->judged += q.judged;
    it->within += q.within;
  }
  s.twin_seconds = StatsOf(seconds);
  return s;
}

}  // namespace twinbench
