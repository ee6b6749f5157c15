// The deflection recovery (tools/engine/recover_engine.hpp). Without the twin's truth (a
// replayed recording of a real robot) the truth source, the adequacy and the judgements
// are left out, and the judged source is checked against its own held-out measurements and
// the tracker.
#include "tools/engine/recover_engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/urdf_kinematics.hpp"

namespace twinbench {
namespace {

// The samples of one measurement source, split into the fitted and the held-out poses.
struct SourceSamples {
  MeasurementSource source = MeasurementSource::kRegistration;
  std::string name;
  std::vector<IdentificationSample> fit, held_out, held_out_truth;
  std::vector<Eigen::Isometry3d> fit_truth;    ///< the true TCP of each fitted pose
  std::vector<int> fit_poses, held_out_poses;  ///< campaign pose indices
};

// The robot part of an estimate: the TCP-frame correction (the measurement's own bias) is
// left out.
KinematicParameters RobotPart(const KinematicParameters& estimate) {
  KinematicParameters robot = estimate;
  robot.tcp = Eigen::Isometry3d::Identity();
  return robot;
}

// The source's TCP measurement at a pose, if it has one: the kept registration, the
// tracker when it saw the pose, the twin's truth.
std::optional<Eigen::Isometry3d> Measured(const SourceSamples& s, const PoseRecord& pose,
                                          RegistrationMethod method,
                                          const std::vector<int>& rejected) {
  switch (s.source) {
    case MeasurementSource::kRegistration: {
      const MethodRecord* r = pose.Method(method);
      const bool kept = std::find(rejected.begin(), rejected.end(), pose.pose) == rejected.end();
      if (kept && r && r->registered) return r->registered->T_sensor_tcp;
      return std::nullopt;
    }
    case MeasurementSource::kTracker:
      if (pose.tracker && pose.tracker->measurement) return pose.tracker->measurement->T_sensor_tcp;
      return std::nullopt;
    case MeasurementSource::kTruth:
      return pose.T_sensor_tcp_true;
  }
  return std::nullopt;
}

// The registration, the tracker and, when the poses have it, the truth.
std::vector<SourceSamples> CollectSources(const std::vector<PoseRecord>& poses,
                                          const MethodResult& method, const Scenario& scenario,
                                          bool truth) {
  std::vector<SourceSamples> sources(truth ? 3 : 2);
  sources[0].source = MeasurementSource::kRegistration;
  sources[0].name = std::string("registration (") + MethodName(method.method) + ")";
  sources[1].source = MeasurementSource::kTracker;
  sources[1].name = "tracker";
  if (truth) {
    sources[2].source = MeasurementSource::kTruth;
    sources[2].name = "truth";
  }
  for (SourceSamples& s : sources) {
    for (const PoseRecord& p : poses) {
      const std::optional<Eigen::Isometry3d> T =
          Measured(s, p, method.method, method.verdict.rejected_poses);
      if (!T) continue;
      // By pose index, so that a designed campaign's fitted poses are the designed ones.
      if (scenario.identification.HeldOut(p.pose)) {
        s.held_out.push_back(SampleOf(p, *T));
        s.held_out_poses.push_back(p.pose);
        if (truth) s.held_out_truth.push_back(SampleOf(p, p.T_sensor_tcp_true));
      } else {
        s.fit.push_back(SampleOf(p, *T));
        s.fit_poses.push_back(p.pose);
        if (truth) s.fit_truth.push_back(p.T_sensor_tcp_true);
      }
    }
  }
  return sources;
}

// Mean |t| of the predicted against the measured TCPs, before (start) and after
// (estimate) the correction.
struct HeldOut {
  double mean_before = 0.0, mean_after = 0.0;
  std::vector<double> before, after;
  int count = 0;
};

HeldOut EvaluateHeldOut(const RobotKinematics& nominal, const KinematicParameters& start,
                        const KinematicParameters& estimate,
                        const std::vector<IdentificationSample>& samples) {
  HeldOut h;
  for (const auto& s : samples) {
    h.before.push_back(
        PoseResidual(PredictSensorTcp(nominal, start, s), s.T_sensor_tcp).head<3>().norm());
    h.after.push_back(
        PoseResidual(PredictSensorTcp(nominal, estimate, s), s.T_sensor_tcp).head<3>().norm());
    h.mean_before += h.before.back();
    h.mean_after += h.after.back();
  }
  h.count = static_cast<int>(samples.size());
  if (h.count) {
    h.mean_before /= h.count;
    h.mean_after /= h.count;
  }
  return h;
}

// As EvaluateHeldOut, with each model's constant TCP-frame offset from the measurement taken
// out (the residuals' mean): against the tracker, whose hand target's calibrated mounting is
// a bias of its own (on recover_all_offsets 1.1 mm and 0.9 deg), not the robot's error.
HeldOut EvaluateCentred(const RobotKinematics& nominal, const KinematicParameters& start,
                        const KinematicParameters& estimate,
                        const std::vector<IdentificationSample>& samples) {
  HeldOut h;
  h.count = static_cast<int>(samples.size());
  if (!h.count) return h;
  for (const KinematicParameters* model : {&start, &estimate}) {
    std::vector<Vector6d> r;
    Vector6d mean = Vector6d::Zero();
    for (const auto& s : samples) {
      r.push_back(PoseResidual(PredictSensorTcp(nominal, *model, s), s.T_sensor_tcp));
      mean += r.back() / h.count;
    }
    std::vector<double>& e = model == &start ? h.before : h.after;
    double& m = model == &start ? h.mean_before : h.mean_after;
    for (const Vector6d& v : r) {
      e.push_back((v - mean).head<3>().norm());
      m += e.back() / h.count;
    }
  }
  return h;
}

// The spread of a source's own measurement error about its mean, in the TCP frame (the mean
// is a constant frame error the TCP correction takes up): RMS of |t| and |w|.
SourceFit::Spread MeasurementSpread(const std::vector<IdentificationSample>& measured,
                                    const std::vector<Eigen::Isometry3d>& truth) {
  std::vector<Vector6d> e;
  Vector6d mean = Vector6d::Zero();
  for (std::size_t i = 0; i < measured.size(); ++i) {
    e.push_back(PoseResidual(truth[i], measured[i].T_sensor_tcp));
    mean += e.back();
  }
  SourceFit::Spread s;
  if (e.empty()) return s;
  mean /= static_cast<double>(e.size());
  for (const auto& v : e) {
    s.t += (v - mean).head<3>().squaredNorm();
    s.rot += (v - mean).tail<3>().squaredNorm();
  }
  s.t = std::sqrt(s.t / e.size());
  s.rot = std::sqrt(s.rot / e.size());
  return s;
}

// A reference check from EvaluateHeldOut's errors at `poses`.
SourceFit::ReferenceCheck ReferenceCheckOf(const HeldOut& h, const std::vector<int>& poses) {
  SourceFit::ReferenceCheck c{h.mean_before, h.mean_after, {}};
  for (int k = 0; k < h.count; ++k) c.per_pose.push_back({poses[k], h.before[k], h.after[k]});
  return c;
}

// What recover works with throughout.
struct Setup {
  const Scenario& scenario;
  const std::vector<PoseRecord>& poses;
  RobotKinematics nominal;
  KinematicParameters start;
  bool truth = true;     ///< every pose has the twin's truth
  bool adequate = true;  ///< the model expresses the errors (true when unknown)
  /// The tracker's TCP at every pose it saw (its nominal sensor frame), by campaign pose.
  std::vector<IdentificationSample> tracker;
  std::vector<int> tracker_poses;
};

// One identified source's report: the fit, the held-out checks against the measurement and
// the truth, every parameter judged, the identified robot's bounds at every pose.
SourceFit ReportFit(const Setup& s, const SourceSamples& src, const IdentificationResult& r,
                    double ms) {
  SourceFit f;
  f.ms = ms;
  f.rank = r.rank;
  f.chosen = r.chosen;
  f.condition_number = r.condition_number;
  f.converged = r.converged;
  f.iterations = r.iterations;
  f.rms_t_before = r.rms_t_before;
  f.rms_t_after = r.rms_t_after;
  f.rms_rot_before = r.rms_rot_before;
  f.rms_rot_after = r.rms_rot_after;
  if (r.noise_iterations > 0) {
    f.noise =
        NoiseEstimate{r.noise_covariance.diagonal().cwiseSqrt(), r.noise_iterations, r.noise_full};
  }
  for (int k : r.outliers) f.outliers.push_back({src.fit_poses[k], r.residual_sigmas[k]});
  const HeldOut h_meas = EvaluateHeldOut(s.nominal, s.start, r.estimate, src.held_out);
  f.held_out_measurement_before = h_meas.mean_before;
  f.held_out_measurement_after = h_meas.mean_after;
  // Against the truth without the TCP-frame correction: that one stands for the
  // measurement's own bias (the hand model's origin), not for the robot.
  const KinematicParameters robot = RobotPart(r.estimate);
  if (s.truth) {
    f.vs_truth = ReferenceCheckOf(EvaluateHeldOut(s.nominal, s.start, robot, src.held_out_truth),
                                  src.held_out_poses);
    f.measurement_spread = MeasurementSpread(src.fit, src.fit_truth);
  }
  // The registration's robot against the tracker, which the fit did not see: in the tracker's
  // nominal sensor frame, the extrinsics correction left out as well.
  if (src.source == MeasurementSource::kRegistration && !s.tracker.empty()) {
    KinematicParameters arm = robot;
    arm.errors.extrinsics = Eigen::Isometry3d::Identity();
    f.vs_tracker =
        ReferenceCheckOf(EvaluateCentred(s.nominal, s.start, arm, s.tracker), s.tracker_poses);
  }
  const ParameterTolerances& tol = s.scenario.identification.rules.tolerances;
  const std::vector<ParameterJudgement> judgements =
      s.truth
          ? JudgeParameters(r.parameters, s.scenario.errors, s.scenario.stiffness, tol, s.adequate)
          : JudgeParametersWithoutTruth(r.parameters, tol);
  for (std::size_t k = 0; k < r.parameters.size(); ++k) {
    f.parameters.push_back({r.parameters[k], judgements[k]});
  }
  // Beside the thesis's bounds (the max of noisy per-pose tuples, Eq. 7.1): the bounds of
  // the identified model, its error tuples predicted at every campaign pose.
  std::vector<PoseError> errors;
  for (const PoseRecord& p : s.poses) {
    const IdentificationSample q = SampleOf(p, Eigen::Isometry3d::Identity());
    errors.push_back(ComputePoseError(PredictSensorTcp(s.nominal, robot, q),
                                      PredictSensorTcp(s.nominal, s.start, q)));
  }
  const ErrorBounds mb = BoundsOf(errors);
  f.model_max_e_t = mb.max_e_t;
  f.model_max_e_theta = mb.max_e_theta;
  return f;
}

// Each source identified once (the tracker measures from the head's joint frame: it cannot
// see the camera's extrinsics); none for a source with too few poses.
std::vector<std::optional<std::pair<IdentificationResult, double>>> IdentifySources(
    const Setup& s, const std::vector<SourceSamples>& sources) {
  std::vector<std::optional<std::pair<IdentificationResult, double>>> out;
  for (const SourceSamples& src : sources) {
    IdentificationSettings settings = s.scenario.identification.settings;
    if (src.source == MeasurementSource::kTracker) {
      settings.choice.Set(ParameterGroup::kExtrinsics, false);
    }
    const int chosen = ChosenParameterCount(settings.choice);
    if (src.fit.empty() || 6 * static_cast<int>(src.fit.size()) < chosen) {
      out.emplace_back();
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    IdentificationResult r =
        IdentifyKinematics(s.nominal, s.scenario.stiffness.k_nominal, src.fit, settings);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.emplace_back(std::make_pair(std::move(r), ms));
  }
  return out;
}

// A designed campaign: what the design predicted beside what the registration's fit got.
std::vector<DesignCheck> CheckDesign(const PoseDesignReport& design, const SourceFit& reg,
                                     const ArmVector& k_nominal) {
  std::vector<DesignCheck> rows;
  for (const PoseDesignReport::Parameter& d : design.parameters) {
    if (!d.in_criterion) continue;
    DesignCheck c{d.id, d.tolerance, d.se_random, d.se_designed, std::nullopt};
    for (const ParameterResult& p : reg.parameters) {
      if (p.estimate.id != d.id || !p.estimate.identifiable) continue;
      double achieved = p.estimate.standard_error;
      if (d.id.group == ParameterGroup::kStiffness) achieved *= 100.0 / k_nominal[d.id.index];
      c.se_achieved = achieved;
    }
    rows.push_back(c);
  }
  return rows;
}

// Attribution (Ch. 8) of one source's poses, fitted and held out.
AttributionResult Attribute(const Setup& s, const SourceSamples& src, const std::string& name) {
  std::vector<IdentificationSample> all = src.fit;
  all.insert(all.end(), src.held_out.begin(), src.held_out.end());
  AttributionResult a;
  a.source = name;
  a.poses = src.fit_poses;
  a.poses.insert(a.poses.end(), src.held_out_poses.begin(), src.held_out_poses.end());
  const IdentificationSettings& id = s.scenario.identification.settings;
  a.shares =
      AttributeToJoints(s.nominal, s.scenario.stiffness.k_nominal, all, id.sigma_t, id.sigma_rot);
  return a;
}

}  // namespace

RegistrationMethod RecoverMethod(const CampaignResult& campaign, const Scenario& scenario) {
  if (const std::optional<RegistrationMethod> m = scenario.identification.method) {
    if (!campaign.Method(*m)) {
      throw std::runtime_error(std::string("the campaign has no method '") + MethodName(*m) +
                               "' (identification.method)");
    }
    return *m;
  }
  if (campaign.methods.empty()) throw std::runtime_error("the campaign has no method");
  std::vector<std::string> names;
  for (const MethodResult& m : campaign.methods) names.push_back(MethodName(m.method));
  return *ParseMethod(*std::min_element(names.begin(), names.end()));
}

RecoverResult Recover(const std::vector<PoseRecord>& poses, const CampaignResult& campaign,
                      const Scenario& scenario, const std::string& campaign_dir,
                      const RobotKinematics* robot) {
  const IdentificationConfig& ic = scenario.identification;
  RecoverResult out;
  out.scenario = scenario.path;
  out.campaign = campaign_dir;
  out.method = RecoverMethod(campaign, scenario);
  out.judged_source = ic.source;
  out.expect_recovery = ic.rules.expect_recovery;
  Setup s{scenario,
          poses,
          robot ? *robot : NominalKinematicsFromUrdf(UrdfKinematics::Load(scenario.urdf_path)),
          NominalParameters(scenario.stiffness.k_nominal),
          true,
          true,
          {},
          {}};
  s.truth = !poses.empty() &&
            std::all_of(poses.begin(), poses.end(), [](const PoseRecord& p) { return p.truth; });
  out.truth = s.truth;
  for (const PoseRecord& p : poses) {
    if (p.tracker && p.tracker->measurement) {
      s.tracker.push_back(SampleOf(p, p.tracker->measurement->T_sensor_tcp));
      s.tracker_poses.push_back(p.pose);
    }
  }
  const std::vector<SourceSamples> sources =
      CollectSources(poses, *campaign.Method(out.method), scenario, s.truth);
  const auto fits = IdentifySources(s, sources);
  // Model adequacy, from the twin's truth: fitted to exact TCPs, the chosen parameters
  // leave only what they cannot express (e.g. lateral compliance). That residual is
  // reported as unexplained, and estimates that absorb it are not taken as recovered.
  if (s.truth && fits[2]) out.adequacy = AdequacyOf(fits[2]->first, ic.rules);
  s.adequate = !out.adequacy || out.adequacy->adequate;
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const SourceSamples& src = sources[k];
    SourceResult r;
    r.source = src.source;
    r.name = src.name;
    r.fit_poses = static_cast<int>(src.fit.size());
    r.held_out_poses = static_cast<int>(src.held_out.size());
    r.judged = src.source == ic.source;
    if (fits[k]) r.identified = ReportFit(s, src, fits[k]->first, fits[k]->second);
    if (r.identified && r.judged) {
      for (const ParameterResult& p : r.identified->parameters) {
        if (p.judgement.undetermined) r.identified->undetermined.push_back(p.estimate.id);
      }
    }
    if (r.judged) {
      std::vector<IdentifiedParameter> params;
      std::vector<ParameterJudgement> judgements;
      if (r.identified) {
        for (const ParameterResult& p : r.identified->parameters) {
          params.push_back(p.estimate);
          judgements.push_back(p.judgement);
        }
      }
      // Against the truth; without it, against the source's own measurement and the tracker.
      std::vector<HeldOutCheck> checks;
      if (const SourceFit* f = r.identified ? &*r.identified : nullptr) {
        if (f->vs_truth) {
          checks.push_back({static_cast<int>(f->vs_truth->per_pose.size()), f->vs_truth->after});
        } else {
          checks.push_back({r.held_out_poses, f->held_out_measurement_after, "the measurement"});
          if (f->vs_tracker) {
            checks.push_back({static_cast<int>(f->vs_tracker->per_pose.size()),
                              f->vs_tracker->after, "the tracker", "tracker-seen",
                              ic.rules.tracker_allowance});
          }
        }
      }
      for (std::string& why : SourceFailures(src.name, r.identified ? &params : nullptr, judgements,
                                             checks, s.adequate, ic.rules, s.truth)) {
        out.reasons.push_back(std::move(why));
      }
    }
    out.sources.push_back(std::move(r));
  }
  if (campaign.pose_design && out.sources[0].identified) {
    out.pose_design = CheckDesign(*campaign.pose_design, *out.sources[0].identified,
                                  scenario.stiffness.k_nominal);
  }
  if (out.adequacy) {
    if (auto why = AdequacyFailure(*out.adequacy, ic.rules)) out.reasons.push_back(*why);
  }
  if (!s.truth && ic.source == MeasurementSource::kTruth) {
    out.reasons.push_back(
        "the judged source (identification.source) is the truth, and the poses have none");
  }
  // Attribution (Ch. 8) on the registration's kept poses, and on the truth beside it.
  if (!sources[0].fit.empty() || !sources[0].held_out.empty()) {
    out.attribution.push_back(Attribute(s, sources[0], "registration"));
  }
  if (s.truth && (!sources[2].fit.empty() || !sources[2].held_out.empty())) {
    out.attribution.push_back(Attribute(s, sources[2], "truth"));
  }
  out.pass = out.reasons.empty();
  return out;
}

}  // namespace twinbench
