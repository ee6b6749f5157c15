// The campaign's evaluation (tools/engine/campaign_engine.hpp): per method the rejection,
// the identified error model's bounds and the verdict (core/verification), the tracker's.
#include <algorithm>
#include <cmath>

#include "core/identification/kinematic_identification.hpp"
#include "sim/urdf_kinematics.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/json_reader.hpp"

namespace twinbench {
namespace {

// The robot part of an estimate: the TCP-frame correction (the measurement's own bias) is
// left out.
KinematicParameters RobotPart(const KinematicParameters& estimate) {
  KinematicParameters robot = estimate;
  robot.tcp = Eigen::Isometry3d::Identity();
  return robot;
}

// What one method measured at each pose, for the verdict.
std::vector<MethodPose> MethodPoses(RegistrationMethod method,
                                    const std::vector<PoseRecord>& records, double* mean_ms) {
  std::vector<MethodPose> out;
  *mean_ms = 0.0;
  for (const PoseRecord& rec : records) {
    const MethodRecord* r = rec.Method(method);
    if (!r) {
      throw RecordError("pose " + std::to_string(rec.pose) + " has no record of method " +
                        MethodName(method));
    }
    MethodPose p;
    p.pose = rec.pose;
    p.registered = r->registered && r->fitness > 0.0;
    if (p.registered) {
      p.fitness = r->fitness;
      p.estimated = r->registered->error.ToPoseError();
      p.registration_error = r->registered->registration_error.ToPoseError();
    }
    p.truth = rec.true_error.ToPoseError();
    p.hand_points = rec.hand_points;
    out.push_back(p);
    *mean_ms += r->ms / records.size();
  }
  return out;
}

// Fitted with the identification's error model on the kept poses' registered TCPs, the
// model-based bounds at every pose; none when the kept poses are too few for the model.
ModelBoundsInput MethodModelBounds(RegistrationMethod method,
                                   const std::vector<PoseRecord>& records,
                                   const std::vector<bool>& kept, const Scenario& scenario,
                                   const RobotKinematics& nominal,
                                   std::optional<ModelBoundsResult>* result) {
  std::vector<IdentificationSample> samples;
  for (std::size_t k = 0; k < records.size(); ++k) {
    const MethodRecord* r = records[k].Method(method);
    if (kept[k] && r->registered) {
      samples.push_back(SampleOf(records[k], r->registered->T_sensor_tcp));
    }
  }
  // Weighted by the sigmas, not by an estimated noise: with the default 46 parameters on 30
  // poses the whitening overfits and the rotation bound came out 0.05-0.09 deg under the
  // true one on four campaigns (fixed sigmas: -0.01 to +0.06 deg); a bound must not be low.
  IdentificationSettings settings = scenario.identification.settings;
  settings.estimate_noise = false;
  ModelBoundsInput in;
  in.parameters = ChosenParameterCount(settings.choice);
  if (samples.empty() || 6 * static_cast<int>(samples.size()) < 2 * in.parameters) return in;
  const ArmVector& k_nominal = scenario.stiffness.k_nominal;
  const IdentificationResult fit = IdentifyKinematics(nominal, k_nominal, samples, settings);
  ModelBoundsResult m;
  m.rank = fit.rank;
  m.parameters = in.parameters;
  std::vector<PoseError> errors;
  for (const PoseRecord& rec : records) {
    const IdentificationSample q = SampleOf(rec, Eigen::Isometry3d::Identity());
    errors.push_back(ComputePoseError(PredictSensorTcp(nominal, RobotPart(fit.estimate), q),
                                      PredictSensorTcp(nominal, NominalParameters(k_nominal), q)));
    m.per_pose.push_back({rec.pose, errors.back()});
  }
  m.bounds = BoundsOf(errors);
  in.bounds = m.bounds;
  *result = m;
  return in;
}

MethodResult EvaluateMethod(RegistrationMethod method, const std::vector<PoseRecord>& records,
                            const std::optional<ErrorBounds>& true_bounds, const Scenario& scenario,
                            const RobotKinematics& nominal) {
  const VerificationConfig& vc = scenario.verification;
  MethodResult out;
  out.method = method;
  out.estimator = vc.verdict.estimator;
  const std::vector<MethodPose> poses = MethodPoses(method, records, &out.mean_ms);
  // The thesis's rejection on fitness, and beside it the sparse clouds'.
  const PoseRejection rejection = RejectPoses(poses, {}, vc.min_points_fraction);
  const ModelBoundsInput model =
      MethodModelBounds(method, records, rejection.kept, scenario, nominal, &out.model);
  if (true_bounds) {
    out.verdict = JudgeMethod(poses, rejection, *true_bounds, model, vc.verdict);
    return out;
  }
  // Without the truth the tracker's bounds stand in for the true ones where it saw the
  // poses: Eq. 7.1 of this method and of the tracker on the poses both have, within the
  // tolerance widened by the tracker's own error.
  std::vector<PoseError> mine, tracker;
  for (std::size_t k = 0; k < records.size(); ++k) {
    const PoseRecord& r = records[k];
    if (!rejection.kept[k] || !r.tracker || !r.tracker->measurement) continue;
    mine.push_back(poses[k].estimated);
    tracker.push_back(r.tracker->measurement->error.ToPoseError());
  }
  std::optional<BoundsReference> ref;
  if (!mine.empty()) {
    ref.emplace();
    ref->bounds = BoundsOf(tracker);
    ref->name = "tracker's";
    ref->extra_t = vc.verdict.tracker_t;
    ref->extra_theta = vc.verdict.tracker_theta;
    ref->judged = BoundsOf(mine);
    ref->judged_name =
        "Eq. 7.1 on the " + std::to_string(mine.size()) + " kept poses the tracker saw";
  }
  out.verdict = JudgeMethodWithoutTruth(poses, rejection, ref, model, vc.verdict);
  return out;
}

// The tracker's error tuples over the poses it saw, beside the true ones (head joint frame)
// when there is the truth.
TrackerSummary TrackerSummaryOf(const std::vector<PoseRecord>& records, bool truth) {
  std::vector<PoseError> est, tru;
  TrackerSummary t;
  for (const PoseRecord& r : records) {
    if (!r.tracker || !r.tracker->measurement) continue;
    const TrackerTcpRecord& m = *r.tracker->measurement;
    est.push_back(m.error.ToPoseError());
    if (!truth) continue;
    tru.push_back(m.true_error_head_frame.ToPoseError());
    t.vs_truth_max_mm = std::max(t.vs_truth_max_mm, m.vs_truth.e_t_mm);
    t.vs_truth_max_deg = std::max(t.vs_truth_max_deg, m.vs_truth.e_theta_deg);
  }
  t.seen = static_cast<int>(est.size());
  t.bounds = BoundsOf(est);
  if (truth) t.true_bounds = BoundsOf(tru);
  return t;
}

}  // namespace

CampaignResult EvaluateCampaign(const std::vector<PoseRecord>& records,
                                const CampaignSettings& settings) {
  const Scenario& scenario = settings.scenario;
  const VerificationConfig& vc = scenario.verification;
  const RobotKinematics nominal =
      settings.robot ? *settings.robot
                     : NominalKinematicsFromUrdf(UrdfKinematics::Load(scenario.urdf_path));
  CampaignResult r;
  r.scenario = scenario.path;
  r.poses = static_cast<int>(records.size());
  r.target = vc.target;
  r.tolerances = vc.verdict;
  // The truth is there when every record has it (the twin's campaign or recording).
  r.truth =
      std::all_of(records.begin(), records.end(), [](const PoseRecord& p) { return p.truth; });
  std::optional<ErrorBounds> true_bounds;
  if (r.truth) {
    std::vector<PoseError> truth;
    for (const PoseRecord& rec : records) truth.push_back(rec.true_error.ToPoseError());
    r.true_bounds = BoundsOf(truth);
    true_bounds = r.true_bounds;
  }
  if (vc.tracker) r.tracker = TrackerSummaryOf(records, r.truth);
  r.pass = true;
  for (RegistrationMethod m : vc.methods) {
    r.methods.push_back(EvaluateMethod(m, records, true_bounds, scenario, nominal));
    r.pass = r.pass && r.methods.back().verdict.pass;
  }
  return r;
}

}  // namespace twinbench
