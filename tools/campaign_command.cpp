// twinbench campaign: the verification campaign of Ch. 6-7 on the twin. Random poses in the
// verification volume, each rendered, filtered, registered to the hand model by the chosen
// methods from the FK pre-guess; the error tuple dT = TCP_reg^-1 TCP_fk beside the twin's
// true one; fitness rejection, success rate, bounds (Eq. 7.1) against the true bounds, and
// a verdict. Each pose's result is appended to poses.jsonl as soon as it is done.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <random>
#include <set>
#include <thread>

#include "core/identification/pose_design.hpp"
#include "core/kinematics/ik.hpp"
#include "core/math/statistics.hpp"
#include "core/perception/hand_cloud.hpp"
#include "core/registration/pipeline.hpp"
#include "core/verification/error_bounds.hpp"
#include "sim/hand_views.hpp"
#include "sim/urdf_kinematics.hpp"
#include "tools/campaign_data.hpp"
#include "tools/campaign_report.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"
#include "tools/tracker_run.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A random pose (Eq. 6.10-6.16): depth in the stable range, x / y inside the field of view
// shrunk by the hand's size, the first pose's orientation turned about the TCP z within the
// model's angle range, and a random null-space preference for the IK.
PoseConfig RandomPose(const Scenario& s, const RobotKinematics& nominal,
                      const VerificationConfig& o, double half_fov_x, double half_fov_y,
                      std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Isometry3d base = *s.poses[0].T_sensor_tcp;
  PoseConfig p;
  p.head = s.poses[0].head;
  if (o.head_range.any()) {  // drawn only then, so that fixed-head campaigns keep their poses
    for (int k = 0; k < 2; ++k) p.head[k] += o.head_range[k] * (2 * u(rng) - 1);
    p.head = p.head.cwiseMax(nominal.head_lower).cwiseMin(nominal.head_upper);
  }
  const double z = o.z_min + (o.z_max - o.z_min) * u(rng);
  const double xmax = std::max(0.0, z * std::tan(half_fov_x) - o.hand_margin);
  const double ymax = std::max(0.0, z * std::tan(half_fov_y) - o.hand_margin);
  Eigen::Isometry3d T = base;
  T.translation() = Eigen::Vector3d(xmax * (2 * u(rng) - 1), ymax * (2 * u(rng) - 1), z);
  const double a = o.angle_min + (o.angle_max - o.angle_min) * u(rng);
  T.linear() = base.linear() * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T_sensor_tcp = T;
  p.ik_preferred = RandomArmConfiguration(nominal, rng);
  return p;
}

// A pose the design chose: where the hand goes, the payload it holds and the IK's stream.
struct DesignedPose {
  PoseConfig pose;
  double payload = 0.0;
  unsigned stream = 0;
  int candidate = 0;
};

// The design's weights: each chosen parameter's tolerance in its report unit (percent for
// a stiffness), 0 for the TCP frame (never judged).
std::vector<double> DesignTolerances(const IdentificationChoice& choice,
                                     const IdentificationConfig& ic) {
  std::vector<double> out;
  for (const auto& [name, unit] : ChosenParameterNames(choice)) {
    out.push_back(name.rfind("tcp_", 0) == 0 ? 0.0 : ParameterTolerance(ic, name, 100.0));
  }
  return out;
}

// Pose design (verification.pose_design): candidates drawn like random campaign poses, each
// on its own stream, reached by IK and held on a twin of its own for the joint data the
// robot would report (motor angles and torques, with its payload); the identification's
// parameters chosen among them for the poses it fits. Returns the designed poses by
// campaign index and, in *report, what the design predicts beside random poses.
std::map<int, DesignedPose> DesignCampaignPoses(const Scenario& scenario,
                                                const VerificationConfig& vc,
                                                nlohmann::json* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const IdentificationConfig& ic = scenario.identification;
  std::vector<int> fitted;
  for (int i = 0; i < vc.poses; ++i) {
    if (!HeldOutPose(i, ic.held_out_every)) fitted.push_back(i);
  }
  if (vc.design_candidates < static_cast<int>(fitted.size())) {
    throw ScenarioError(scenario.path + ": verification.pose_design.candidates: " +
                        std::to_string(vc.design_candidates) + " candidates for " +
                        std::to_string(fitted.size()) + " fitted poses (expected at least " +
                        std::to_string(fitted.size()) + ")");
  }
  Twin twin = MakeTwin(scenario);
  const RobotKinematics& nominal = twin.nominal();
  std::vector<IdentificationSample> samples;
  std::vector<DesignedPose> candidates;
  int unreachable = 0;
  for (int c = 0; c < vc.design_candidates; ++c) {
    std::seed_seq seq{scenario.seed, 0xde51u, static_cast<unsigned>(c)};
    std::mt19937 rng(seq);
    DesignedPose d;
    d.candidate = c;
    d.stream = 0x40000000u + static_cast<unsigned>(c);
    if (vc.payload.any()) {
      std::seed_seq load_seq{scenario.seed, 0xde5au, static_cast<unsigned>(c)};
      std::mt19937 load_rng(load_seq);
      d.payload = std::uniform_real_distribution<double>(vc.payload[0], vc.payload[1])(load_rng);
    }
    std::optional<RobotConfiguration> q;
    for (int attempt = 0; attempt < 20 && !q; ++attempt) {
      d.pose = RandomPose(scenario, nominal, vc, 28.0 * kDeg, 21.6 * kDeg, rng);
      try {
        q = CommandedForPose(scenario, d.pose, d.stream, nominal);
      } catch (const std::runtime_error&) {
        ++unreachable;
      }
    }
    if (!q) continue;
    if (vc.payload.any()) twin.SetPayload(d.payload, vc.payload_offset);
    const HeldPose h = twin.Hold(*q, rng);
    IdentificationSample s;
    s.torso_yaw = q->torso_yaw;
    s.head = q->head;
    s.motor_angles = h.measured_motor_angles;
    s.torques = h.measured_torques;
    samples.push_back(s);
    candidates.push_back(d);
  }
  if (samples.size() < fitted.size()) {
    throw std::runtime_error("pose design: only " + std::to_string(samples.size()) + " of " +
                             std::to_string(vc.design_candidates) +
                             " candidates reachable, fewer than the " +
                             std::to_string(fitted.size()) + " poses to design");
  }
  PoseDesignSettings ds;
  ds.choice = SettingsOf(ic).choice;
  ds.sigma << vc.design_sigma_t, vc.design_sigma_rot;
  ds.tolerance = DesignTolerances(ds.choice, ic);
  const PoseDesign design = DesignPoses(nominal, scenario.stiffness.k_nominal, samples,
                                        static_cast<int>(fitted.size()), ds);
  std::map<int, DesignedPose> out;
  for (std::size_t k = 0; k < fitted.size(); ++k) out[fitted[k]] = candidates[design.chosen[k]];
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json params = nlohmann::json::array();
  std::printf(
      "pose design: %d of %zu candidates (%d unreachable draws) for the fitted poses, in "
      "%.0f ms;\n  predicted standard errors, random poses -> designed (all candidates):\n",
      static_cast<int>(fitted.size()), samples.size(), unreachable, ms);
  for (std::size_t k = 0; k < design.names.size(); ++k) {
    const bool stiffness = design.names[k].rfind("stiffness_", 0) == 0;
    const std::string unit = stiffness ? "%" : design.units[k];
    params.push_back({{"name", design.names[k]},
                      {"unit", unit},
                      {"tolerance", ds.tolerance[k]},
                      {"in_criterion", static_cast<bool>(design.in_criterion[k])},
                      {"se_random", design.se_first[k]},
                      {"se_designed", design.se_design[k]},
                      {"se_all_candidates", design.se_all[k]}});
    std::printf("    %-16s %9.4f -> %9.4f (%9.4f) %-3s%s\n", design.names[k].c_str(),
                design.se_first[k], design.se_design[k], design.se_all[k], unit.c_str(),
                design.in_criterion[k] ? "" : "  not in the criterion");
  }
  std::printf("  criterion (sum of (se / tolerance)^2): %.3f -> %.3f\n", design.criterion_first,
              design.criterion_design);
  std::vector<int> chosen;
  for (const auto& [i, d] : out) chosen.push_back(d.candidate);
  *report = {
      {"candidates", vc.design_candidates},
      {"reachable", samples.size()},
      {"fitted_poses", fitted},
      {"chosen_candidates", chosen},
      {"sigma_mm", std::vector<double>{vc.design_sigma_t[0] * 1e3, vc.design_sigma_t[1] * 1e3,
                                       vc.design_sigma_t[2] * 1e3}},
      {"sigma_deg",
       std::vector<double>{vc.design_sigma_rot[0] / kDeg, vc.design_sigma_rot[1] / kDeg,
                           vc.design_sigma_rot[2] / kDeg}},
      {"criterion_random", design.criterion_first},
      {"criterion_designed", design.criterion_design},
      {"parameters", params},
      {"ms", ms}};
  return out;
}

PoseError ErrFromJson(const nlohmann::json& j) {
  PoseError e;
  e.e_t = j.at("e_t_mm").get<double>() * 1e-3;
  e.e_theta = j.at("e_theta_deg").get<double>() * kDeg;
  return e;
}

// What the robot reports at the pose, for the identification of issue 7: the commanded
// configuration, measured motor angles and torques (and the twin's true link angles).
nlohmann::json JointsJson(const HeldPose& h) {
  auto deg = [](const auto& v) {
    std::vector<double> out;
    for (int k = 0; k < v.size(); ++k) out.push_back(v[k] / kDeg);
    return out;
  };
  return {{"torso_deg", h.commanded.torso_yaw / kDeg},
          {"head_deg", deg(h.commanded.head)},
          {"commanded_deg", deg(h.commanded.arm)},
          {"motor_deg", deg(h.measured_motor_angles)},
          {"torque_nm", std::vector<double>(h.measured_torques.data(),
                                            h.measured_torques.data() + h.measured_torques.size())},
          {"true_link_deg", deg(h.truth.arm)}};
}

std::filesystem::path ModelDir(const std::string& scenario, const std::string& given) {
  return OutputDir(given, scenario, "model_upright_fk-icp");
}

// The registration target: the built model (the thesis's) or the hand's design geometry
// build-model writes beside it; the model is built first when the default folder has none.
PointCloud LoadTarget(const std::string& scenario, const std::string& given_dir,
                      const std::string& target) {
  const std::filesystem::path model_dir = ModelDir(scenario, given_dir);
  if (!std::filesystem::exists(model_dir / "model_tcp.pcd")) {
    if (!given_dir.empty()) {
      throw std::runtime_error((model_dir / "model_tcp.pcd").string() + ": no model there");
    }
    std::printf("no hand model at %s: building it first\n", model_dir.string().c_str());
    BuildModelOptions b;
    b.scenario = scenario;
    b.out_dir = model_dir.string();
    RunBuildModel(b);
    std::printf("\n");
  }
  const std::string file = target == "design" ? "design_tcp.pcd" : "model_tcp.pcd";
  if (!std::filesystem::exists(model_dir / file)) {
    throw std::runtime_error((model_dir / file).string() +
                             ": not there (rerun build-model to write it)");
  }
  return ReadPcd((model_dir / file).string());
}

// One pose through the pipeline: the hand's cloud of each frame (the same held pose, camera
// noise drawn anew per frame), every method from H_fk to the target on each, the frames'
// registered TCPs averaged (AveragePoses); the error tuples against FK beside the twin's
// true one and the registration's own error.
nlohmann::json ProcessPose(const std::vector<HandView>& frames, const Scenario& scenario,
                           const std::vector<RegistrationMethod>& methods,
                           const std::vector<std::string>& names,
                           const FineRegistrationTarget& target,
                           const RegistrationPipelineSettings& reg) {
  const auto tp = std::chrono::steady_clock::now();
  const HandView& v = frames.front();
  std::vector<HandCloudResult> hands;
  double perception_ms = 0.0;
  for (const HandView& f : frames) {
    hands.push_back(ExtractHandCloud(f.frame.left_rgb, f.frame.right_rgb, f.camera, f.baseline,
                                     f.held.T_sensor_tcp_fk, scenario.perception));
    perception_ms += hands.back().stereo_ms + hands.back().filters_ms;
  }
  nlohmann::json j;
  j["true_error"] = ErrorJson(v.held.tcp_error_sensor);
  j["T_sensor_tcp_true"] = PoseJson(v.held.T_sensor_tcp_true);
  j["T_sensor_tcp_fk"] = PoseJson(v.held.T_sensor_tcp_fk);
  j["hand_points"] = hands.front().cloud.size();
  j["frames"] = frames.size();
  j["perception_ms"] = perception_ms;
  const Eigen::Isometry3d H_fk = v.held.T_sensor_tcp_fk.inverse();
  for (std::size_t m = 0; m < methods.size(); ++m) {
    nlohmann::json r;
    const auto ta = std::chrono::steady_clock::now();
    std::vector<Eigen::Isometry3d> tcps;
    double fitness = 0.0;
    int iterations = 0;
    bool converged = true;
    for (const HandCloudResult& hand : hands) {
      RegistrationResult res;
      if (hand.cloud.size() >= 100) {
        res = RegisterWithMethod(methods[m], hand.cloud, target, H_fk, reg);
      } else {
        res.converged = false;
      }
      converged = converged && res.converged;
      iterations += res.iterations;
      // Not converged within the iteration limit is not failed: the fitness decides
      // (Sec. 6.5).
      if (std::isfinite(res.fitness) && res.T_target_source.matrix().allFinite()) {
        tcps.push_back(res.T_target_source.inverse());
        fitness += res.fitness;
      }
    }
    r["ms"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - ta).count();
    r["converged"] = converged;
    r["fitness"] = tcps.empty() ? -1.0 : fitness / tcps.size();
    r["iterations"] = iterations;
    r["frames_registered"] = tcps.size();
    if (!tcps.empty()) {
      const Eigen::Isometry3d tcp_reg = tcps.size() == 1 ? tcps.front() : AveragePoses(tcps);
      r["T_sensor_tcp"] = PoseJson(tcp_reg);
      r["error"] = ErrorJson(ComputePoseError(tcp_reg, v.held.T_sensor_tcp_fk));
      r["registration_error"] = ErrorJson(ComputePoseError(tcp_reg, v.held.T_sensor_tcp_true));
    }
    j["methods"][names[m]] = r;
  }
  j["pose_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tp).count();
  return j;
}

nlohmann::json BoundsJson(const ErrorBounds& b) {
  return {{"count", b.count},
          {"max_e_t_mm", b.max_e_t * 1e3},
          {"mean_e_t_mm", b.mean_e_t * 1e3},
          {"std_e_t_mm", b.std_e_t * 1e3},
          {"max_e_theta_deg", b.max_e_theta / kDeg},
          {"mean_e_theta_deg", b.mean_e_theta / kDeg},
          {"std_e_theta_deg", b.std_e_theta / kDeg}};
}

// One method over the campaign (Tables 6.3-6.8): fitness rejection (Sec. 6.5), success
// rate (Eq. 6.17), bounds (Eq. 7.1) against the true ones, what the rejection got wrong
// (the registration's own error, which only the twin knows) and the verdict with reasons.
// Fitted with the identification's error model on the kept poses' registered TCPs, the
// model-based bounds at every pose; nullopt when the kept poses are too few for the model.
std::optional<ErrorBounds> MethodModelBounds(const std::string& name,
                                             const std::vector<nlohmann::json>& poses,
                                             const std::vector<bool>& kept,
                                             const Scenario& scenario,
                                             const RobotKinematics& nominal, int* rank, int* chosen,
                                             std::vector<PoseError>* per_pose) {
  std::vector<IdentificationSample> samples;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const nlohmann::json& r = poses[k]["methods"][name];
    if (kept[k] && r.contains("T_sensor_tcp")) {
      samples.push_back(SampleOf(poses[k], PoseFromJson(r["T_sensor_tcp"])));
    }
  }
  // Weighted by the sigmas, not by an estimated noise: with the default 46 parameters on 30
  // poses the whitening overfits and the rotation bound came out 0.05-0.09 deg under the
  // true one on four campaigns (fixed sigmas: -0.01 to +0.06 deg); a bound must not be low.
  IdentificationSettings settings = SettingsOf(scenario.identification);
  settings.estimate_noise = false;
  *chosen = ChosenParameterCount(settings.choice);
  if (samples.empty() || 6 * static_cast<int>(samples.size()) < 2 * *chosen) return std::nullopt;
  const IdentificationResult r =
      IdentifyKinematics(nominal, scenario.stiffness.k_nominal, samples, settings);
  *rank = r.rank;
  *per_pose = ModelErrors(nominal, scenario.stiffness.k_nominal, RobotPart(r.estimate), poses);
  return BoundsOf(*per_pose);
}

nlohmann::json MethodSummary(const std::string& name, const std::vector<nlohmann::json>& poses,
                             const ErrorBounds& true_bounds, const Scenario& scenario,
                             const RobotKinematics& nominal) {
  const VerificationConfig& vc = scenario.verification;
  std::vector<double> fitness;
  std::vector<PoseError> est, tru, regerr;
  double ms = 0.0;
  for (const auto& j : poses) {
    const nlohmann::json& r = j["methods"][name];
    const bool reg = r.contains("error") && r["fitness"].get<double>() > 0.0;
    fitness.push_back(reg ? r["fitness"].get<double>() : std::numeric_limits<double>::infinity());
    est.push_back(reg ? ErrFromJson(r["error"]) : PoseError{});
    regerr.push_back(reg ? ErrFromJson(r["registration_error"]) : PoseError{});
    tru.push_back(ErrFromJson(j["true_error"]));
    ms += r.value("ms", 0.0) / poses.size();
  }
  // The thesis's rejection on fitness, and beside it the sparse clouds'.
  FitnessRejection rej = RejectByFitness(fitness);
  std::vector<double> counts;
  for (const auto& j : poses) counts.push_back(j["hand_points"].get<double>());
  const std::vector<bool> dense = KeepByPointCount(counts, vc.min_points_fraction);
  std::vector<int> sparse;
  for (std::size_t k = 0; k < dense.size(); ++k) {
    if (dense[k] || !rej.kept[k]) continue;
    rej.kept[k] = false;
    ++rej.rejected;
    sparse.push_back(poses[k]["pose"].get<int>());
  }
  const ErrorBounds b = BoundsOf(est, rej.kept);
  const ErrorBounds rb = BoundsOf(regerr, rej.kept);
  std::vector<double> diffs;
  std::vector<int> rejected, rejected_right, kept_wrong;
  double mean_fitness = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const int pose = poses[k]["pose"].get<int>();
    const bool right = std::isfinite(fitness[k]) && regerr[k].e_t <= vc.tolerance_t;
    if (rej.kept[k]) {
      diffs.push_back(std::abs(est[k].e_t - tru[k].e_t));
      mean_fitness += fitness[k];
      if (!right) kept_wrong.push_back(pose);
    } else {
      rejected.push_back(pose);
      if (right) rejected_right.push_back(pose);
    }
  }
  if (!diffs.empty()) mean_fitness /= diffs.size();
  const double success = SuccessRate(static_cast<int>(est.size()), rej.rejected);
  nlohmann::json reasons = nlohmann::json::array();
  char line[256];
  if (success < vc.min_success_percent) {
    std::snprintf(line, sizeof line, "success rate %.1f %% below %.0f %%", success,
                  vc.min_success_percent);
    reasons.push_back(line);
  }
  // The bounds the verdict judges: the identified model's (default) or Eq. 7.1's.
  int rank = 0, chosen = 0;
  std::vector<PoseError> model_errors;
  const std::optional<ErrorBounds> mb =
      MethodModelBounds(name, poses, rej.kept, scenario, nominal, &rank, &chosen, &model_errors);
  const bool by_model = vc.bound_estimator == "model";
  if (by_model && !mb) {
    std::snprintf(line, sizeof line,
                  "%d kept poses are too few for the model-based bounds (%d parameters; at "
                  "least %d poses)",
                  b.count, chosen, (2 * chosen + 5) / 6);
    reasons.push_back(line);
  }
  const ErrorBounds judged = by_model && mb ? *mb : b;
  const char* which = by_model ? "model-based" : "Eq. 7.1";
  if ((!by_model || mb) && std::abs(judged.max_e_t - true_bounds.max_e_t) > vc.tolerance_t) {
    std::snprintf(line, sizeof line,
                  "%s translational bound %.3f mm is %.3f mm off the true %.3f mm (tolerance "
                  "%.2f)",
                  which, judged.max_e_t * 1e3, std::abs(judged.max_e_t - true_bounds.max_e_t) * 1e3,
                  true_bounds.max_e_t * 1e3, vc.tolerance_t * 1e3);
    reasons.push_back(line);
  }
  if ((!by_model || mb) &&
      std::abs(judged.max_e_theta - true_bounds.max_e_theta) > vc.tolerance_theta) {
    std::snprintf(line, sizeof line,
                  "%s rotational bound %.3f deg is %.3f deg off the true %.3f deg (tolerance "
                  "%.2f)",
                  which, judged.max_e_theta / kDeg,
                  std::abs(judged.max_e_theta - true_bounds.max_e_theta) / kDeg,
                  true_bounds.max_e_theta / kDeg, vc.tolerance_theta / kDeg);
    reasons.push_back(line);
  }
  nlohmann::json model_json = nullptr;
  if (mb) {
    model_json = BoundsJson(*mb);
    model_json["rank"] = rank;
    model_json["parameters"] = chosen;
    model_json["per_pose"] = nlohmann::json::array();
    for (std::size_t k = 0; k < model_errors.size(); ++k) {
      model_json["per_pose"].push_back({{"pose", poses[k]["pose"]},
                                        {"e_t_mm", model_errors[k].e_t * 1e3},
                                        {"e_theta_deg", model_errors[k].e_theta / kDeg}});
    }
  }
  return {{"success_percent", success},
          {"bounds", BoundsJson(b)},
          {"model_bounds", model_json},
          {"bound_estimator", vc.bound_estimator},
          {"median_abs_e_t_difference_mm", Median(diffs) * 1e3},
          {"registration_error_max_mm", rb.max_e_t * 1e3},
          {"registration_error_max_deg", rb.max_e_theta / kDeg},
          {"fitness_threshold", rej.threshold},
          {"fitness_center", rej.center},
          {"mean_fitness", mean_fitness},
          {"rejected", rej.rejected},
          {"rejected_poses", rejected},
          {"rejected_sparse_poses", sparse},
          {"rejected_but_right", static_cast<int>(rejected_right.size())},
          {"rejected_but_right_poses", rejected_right},
          {"kept_but_wrong", static_cast<int>(kept_wrong.size())},
          {"kept_but_wrong_poses", kept_wrong},
          {"mean_ms", ms},
          {"pass", reasons.empty()},
          {"reasons", reasons}};
}

// The tracker's error tuples over the poses it saw, beside the true ones (head joint frame).
nlohmann::json TrackerSummary(const std::vector<nlohmann::json>& poses) {
  std::vector<PoseError> est, tru;
  double vs_mm = 0.0, vs_deg = 0.0;
  for (const auto& j : poses) {
    if (!j.contains("tracker") || !j["tracker"]["seen"].get<bool>()) continue;
    est.push_back(ErrFromJson(j["tracker"]["error"]));
    tru.push_back(ErrFromJson(j["tracker"]["true_error_head_frame"]));
    vs_mm = std::max(vs_mm, j["tracker"]["vs_truth"]["e_t_mm"].get<double>());
    vs_deg = std::max(vs_deg, j["tracker"]["vs_truth"]["e_theta_deg"].get<double>());
  }
  return {{"seen", static_cast<int>(est.size())},
          {"bounds", BoundsJson(BoundsOf(est))},
          {"true_bounds", BoundsJson(BoundsOf(tru))},
          {"vs_truth_max_mm", vs_mm},
          {"vs_truth_max_deg", vs_deg}};
}

}  // namespace

int RunCampaign(const CampaignOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  // The scenario's verification block, with the command line's overrides.
  VerificationConfig vc = scenario.verification;
  if (!o.methods.empty()) vc.methods = o.methods;
  if (!o.target.empty()) vc.target = o.target;
  if (!o.bounds.empty()) vc.bound_estimator = o.bounds;
  if (o.poses > 0) vc.poses = o.poses;
  if (o.tolerance_mm > 0.0) vc.tolerance_t = o.tolerance_mm * 1e-3;
  if (o.tolerance_deg > 0.0) vc.tolerance_theta = o.tolerance_deg * kDeg;
  if (!scenario.poses[0].T_sensor_tcp) {
    throw std::invalid_argument(scenario.path + ": poses[0] must be a tcp_in_sensor pose");
  }
  std::vector<RegistrationMethod> methods;
  for (const std::string& name : vc.methods) {
    const auto m = ParseMethod(name);
    if (!m) throw std::invalid_argument("--methods: unknown method '" + name + "'");
    methods.push_back(*m);
  }
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "campaign");
  std::filesystem::create_directories(out);
  std::printf("twinbench campaign %s -> %s (%d poses, methods", scenario.path.c_str(),
              out.string().c_str(), vc.poses);
  for (const auto& n : vc.methods) std::printf(" %s", n.c_str());
  std::printf(")\n");

  const std::string model_scenario = vc.model_from.empty() ? o.scenario : vc.model_from;
  const PointCloud model = LoadTarget(model_scenario, o.model_dir, vc.target);
  RegistrationPipelineSettings reg = scenario.registration;
  const FineRegistrationTarget target(model, reg.fine);
  std::printf("target: %s, %zu points from %s; fine stage %s, d_max %.3f m\n", vc.target.c_str(),
              model.size(), ModelDir(model_scenario, o.model_dir).string().c_str(),
              FineResidualName(reg.fine.residual), reg.fine.max_correspondence_distance);

  // What the poses depend on: the scenario as read (but for its identification block, which
  // only `recover` reads), the methods and the target. A resume against a different one
  // would mix poses of two campaigns.
  const nlohmann::json fingerprint = {
      // A pose design chooses the poses for the identification block's parameters.
      {"scenario", ResolvedScenarioYaml(scenario.path,
                                        /*without_identification=*/vc.design_candidates == 0)},
      {"methods", vc.methods},
      {"target", vc.target},
      {"model", std::filesystem::absolute(ModelDir(model_scenario, o.model_dir)).string()}};
  const std::filesystem::path fingerprint_file = out / "campaign.json";
  if (o.resume && std::filesystem::exists(fingerprint_file)) {
    std::ifstream in(fingerprint_file);
    nlohmann::json before;
    try {
      before = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      throw std::runtime_error(fingerprint_file.string() + ": unreadable (" + e.what() + ")");
    }
    for (const auto& [key, value] : fingerprint.items()) {
      if (before.value(key, nlohmann::json()) != value) {
        throw std::runtime_error(out.string() + ": its poses were made with another " + key +
                                 " than this run's; " + o.rerun_hint + " (or use another --out)");
      }
    }
  }

  // Resume: the poses already in poses.jsonl are kept and not redone.
  const std::filesystem::path jsonl = out / "poses.jsonl";
  std::map<int, nlohmann::json> done;
  if (o.resume && std::filesystem::exists(jsonl) && !std::filesystem::exists(fingerprint_file)) {
    throw std::runtime_error(out.string() +
                             ": poses without a campaign.json (an older "
                             "campaign): " +
                             o.rerun_hint);
  }
  WriteJson(fingerprint_file.string(), fingerprint);
  if (o.resume && std::filesystem::exists(jsonl)) {
    done = ReadPoseRecords(jsonl, /*skip_unreadable=*/true);  // a cut line's pose is redone
    std::printf("resume: %zu poses already done\n", done.size());
  } else {
    std::ofstream(jsonl, std::ios::trunc);
  }
  std::ofstream log(jsonl, std::ios::app);
  if (!log) throw std::runtime_error(jsonl.string() + ": cannot write");

  // Poses in parallel: a worker per thread with its own twin, renderer (OSMesa context) and
  // tracker. Every pose's draws, noise and registration depend on its index only, and
  // every registration runs on one thread, so the results do not depend on the thread
  // count; OpenCV's 3-way SGBM cuts the image into getNumThreads() stripes, so that is
  // fixed too.
  cv::setNumThreads(2);
  struct Worker {
    HandViewRenderer renderer;
    std::optional<TrackerSim> tracker;
    explicit Worker(const Scenario& s) : renderer(s, /*camera_noise=*/true) {}
  };
  reg.fine.num_threads = reg.sift.num_threads = 1;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 1;
  const std::set<int> done_before = [&] {
    std::set<int> d;
    for (const auto& [i, j] : done) d.insert(i);
    return d;
  }();
  const int to_process =
      vc.poses - static_cast<int>(std::count_if(done_before.begin(), done_before.end(),
                                                [&](int i) { return i < vc.poses; }));
  // The tracker (Sec. 5.3): both targets calibrated once, on a twin of its own.
  // When the targets cannot be calibrated (no reference pose shows a target to enough
  // cameras) the campaign goes on without the tracker and says so in its summary.
  std::optional<Calibrations> tracker_cal;
  std::string tracker_failure;
  if (vc.tracker && to_process > 0) {
    const auto tc = std::chrono::steady_clock::now();
    try {
      TrackerRun run(scenario, 0x7a3c1u, vc.tracker_hand_configurations, 1, 10);
      tracker_cal = run.cal;
      std::printf("tracker targets calibrated in %.1f s (%ld frames)\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count(),
                  run.frame);
    } catch (const std::runtime_error& e) {
      tracker_failure = e.what();
      std::fflush(stdout);
      std::fprintf(stderr, "\nwarning: %s: the campaign goes on without the tracker\n",
                   tracker_failure.c_str());
    }
  }

  nlohmann::json design_report;
  std::map<int, DesignedPose> designed;
  if (vc.design_candidates > 0) {
    designed = DesignCampaignPoses(scenario, vc, &design_report);
  }

  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::min(o.threads > 0 ? o.threads : hw, to_process);
  std::printf("%d poses to process on %d thread%s\n", to_process, workers, workers == 1 ? "" : "s");
  std::mutex mu;  // guards done, log, the counters and stdout
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  const auto t0 = std::chrono::steady_clock::now();
  int unreachable = 0, processed = 0;
  auto work = [&] {
    try {
      std::unique_ptr<Worker> w;
      {
        std::lock_guard<std::mutex> lock(mu);  // model loading and GL set-up one at a time
        w = std::make_unique<Worker>(scenario);
        if (tracker_cal) w->tracker.emplace(w->renderer.twin().model(), scenario.tracker);
      }
      const RobotKinematics& nominal = w->renderer.twin().nominal();
      for (int i = next++; i < vc.poses && !stop; i = next++) {
        if (done_before.count(i)) continue;
        // Every pose draws from its own stream, so resumed and fresh runs agree.
        std::seed_seq pose_seq{scenario.seed, 0xca3u, static_cast<unsigned>(i)};
        std::mt19937 pose_rng(pose_seq);
        // The payload from a stream of its own (drawn only when there is one, so that
        // campaigns without keep their poses).
        const auto designed_pose = designed.find(i);
        double payload = 0.0;
        if (designed_pose != designed.end()) {
          payload = designed_pose->second.payload;
        } else if (vc.payload.any()) {
          std::seed_seq load_seq{scenario.seed, 0x10adu, static_cast<unsigned>(i)};
          std::mt19937 load_rng(load_seq);
          payload = std::uniform_real_distribution<double>(vc.payload[0], vc.payload[1])(load_rng);
        }
        if (vc.payload.any()) w->renderer.twin().SetPayload(payload, vc.payload_offset);
        PoseConfig pose;
        HandView v;
        bool ok = false;
        int misses = 0;
        // A designed pose is the candidate's, reached by the same IK stream as in the design.
        const bool is_designed = designed_pose != designed.end();
        const unsigned ik_stream =
            is_designed ? designed_pose->second.stream : static_cast<unsigned>(i);
        for (int attempt = 0; attempt < (is_designed ? 1 : 20) && !ok; ++attempt) {
          pose = is_designed
                     ? designed_pose->second.pose
                     : RandomPose(scenario, nominal, vc, 28.0 * kDeg, 21.6 * kDeg, pose_rng);
          try {
            v = w->renderer.RenderPose(pose, ik_stream, 100 + i);
            ok = true;
          } catch (const std::runtime_error&) {
            ++misses;
          }
        }
        if (!ok) {
          throw std::runtime_error(
              "campaign: pose " + std::to_string(i) +
              (is_designed ? " (designed) unreachable" : " unreachable in 20 draws"));
        }
        // Further frames of the same hold: the camera noise differs, nothing else.
        std::vector<HandView> frames = {v};
        for (int f = 1; f < vc.frames_per_pose; ++f) {
          frames.push_back(w->renderer.RenderPose(pose, ik_stream, 100 + i + 100000ull * f));
        }
        nlohmann::json j = ProcessPose(frames, scenario, methods, vc.methods, target, reg);
        j["pose"] = i;
        j["T_sensor_tcp_commanded"] = PoseJson(*pose.T_sensor_tcp);
        j["joints"] = JointsJson(v.held);
        j["joints"]["payload_kg"] = payload;
        if (is_designed) j["design_candidate"] = designed_pose->second.candidate;
        if (tracker_cal) {
          std::seed_seq tseq{scenario.seed, 0x7ac4u, static_cast<unsigned>(i)};
          std::mt19937 trng(tseq);
          long frame = 1000L * i;
          const TrackerErrorSample t = IdentifyTcpError(
              w->renderer.twin(), *w->tracker, v.held.commanded, tracker_cal->T_headtarget_J,
              tracker_cal->T_handtarget_tcp, 10, trng, &frame);
          j["tracker"] = {
              {"seen", t.ok}, {"head_cameras", t.head_cameras}, {"hand_cameras", t.hand_cameras}};
          if (t.ok) {
            j["tracker"]["error"] = ErrorJson(t.tracker_error);
            j["tracker"]["vs_truth"] = ErrorJson(t.tracker_vs_truth);
            j["tracker"]["true_error_head_frame"] = ErrorJson(t.true_error);
            // The tracker's TCP in the sensor frame of the nominal model: it cannot see
            // the camera's extrinsic error.
            j["tracker"]["T_sensor_tcp"] = PoseJson(nominal.T_head_sensor.inverse() *
                                                    HeadFrameToJointFrame() * t.T_J_tcp_tracker);
          }
        }
        std::lock_guard<std::mutex> lock(mu);
        unreachable += misses;
        log << j.dump() << '\n';
        log.flush();
        done[i] = j;
        ++processed;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = processed / s;
        const nlohmann::json& first = j["methods"][vc.methods[0]];
        const double est_mm =
            first.contains("error") ? first["error"]["e_t_mm"].get<double>() : NAN;
        std::printf("  [%d/%d] pose %d: %s |e_t| %.2f mm (true %.2f), %.2f poses/s, ETA %.0f s\n",
                    processed, to_process, i, vc.methods[0].c_str(), est_mm,
                    v.held.tcp_error_sensor.e_t * 1e3, rate, (to_process - processed) / rate);
        std::fflush(stdout);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < workers; ++k) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Rejection, bounds and the verdict, per method.
  const RobotKinematics nominal_model =
      NominalKinematicsFromUrdf(UrdfKinematics::Load(scenario.urdf_path));
  Scenario judged_scenario = scenario;  // with the command line's overrides
  judged_scenario.verification = vc;
  std::vector<nlohmann::json> poses;
  for (const auto& [i, j] : done) poses.push_back(j);
  std::vector<PoseError> truth;
  for (const auto& j : poses) truth.push_back(ErrFromJson(j["true_error"]));
  const ErrorBounds true_bounds = BoundsOf(truth);
  std::printf("\n%d poses (%d processed now in %.1f s, %.2f s per pose; %d unreachable draws)\n",
              static_cast<int>(poses.size()), processed, total_s,
              processed ? total_s / processed : 0.0, unreachable);
  std::printf("true bounds: max |e_t| %.3f mm, max e_theta %.3f deg\n", true_bounds.max_e_t * 1e3,
              true_bounds.max_e_theta / kDeg);
  nlohmann::json summary;
  summary["scenario"] = scenario.path;
  summary["poses"] = poses.size();
  summary["target"] = vc.target;
  summary["wall_s"] = total_s;
  summary["processed_now"] = processed;
  summary["threads"] = workers;
  summary["true_bounds"] = BoundsJson(true_bounds);
  summary["tolerances"] = {{"bound_mm", vc.tolerance_t * 1e3},
                           {"bound_deg", vc.tolerance_theta / kDeg},
                           {"min_success_percent", vc.min_success_percent}};
  if (!design_report.is_null()) summary["pose_design"] = design_report;
  if (vc.tracker) {
    summary["tracker"] = TrackerSummary(poses);
    if (!tracker_failure.empty()) summary["tracker"]["calibration_failure"] = tracker_failure;
  }

  std::printf("\n  %-7s %8s %9s %9s %9s %9s %9s %10s %10s %9s\n", "method", "success", "max e_t",
              "true", "max e_th", "true", "med |de_t|", "reg err max", "mean ms", "verdict");
  bool all_pass = true;
  std::vector<std::vector<double>> rows;
  for (std::size_t m = 0; m < vc.methods.size(); ++m) {
    const std::string& name = vc.methods[m];
    const nlohmann::json ms =
        MethodSummary(name, poses, true_bounds, judged_scenario, nominal_model);
    const nlohmann::json& b = ms["bounds"];
    std::printf("  %-7s %7.1f%% %9.3f %9.3f %9.3f %9.3f %10.3f %11.3f %10.0f %9s\n", name.c_str(),
                ms["success_percent"].get<double>(), b["max_e_t_mm"].get<double>(),
                true_bounds.max_e_t * 1e3, b["max_e_theta_deg"].get<double>(),
                true_bounds.max_e_theta / kDeg, ms["median_abs_e_t_difference_mm"].get<double>(),
                ms["registration_error_max_mm"].get<double>(), ms["mean_ms"].get<double>(),
                ms["pass"].get<bool>() ? "pass" : "FAIL");
    std::printf(
        "          rejected %d (threshold %.3g m^2): %d of them right; kept but off by > "
        "%.1f mm: %d\n",
        ms["rejected"].get<int>(), ms["fitness_threshold"].get<double>(),
        ms["rejected_but_right"].get<int>(), vc.tolerance_t * 1e3, ms["kept_but_wrong"].get<int>());
    if (!ms["model_bounds"].is_null()) {
      std::printf(
          "          model-based bounds (error model fitted to the kept poses, rank %d of %d): "
          "max |e_t| %.3f mm, max e_theta %.3f deg\n",
          ms["model_bounds"]["rank"].get<int>(), ms["model_bounds"]["parameters"].get<int>(),
          ms["model_bounds"]["max_e_t_mm"].get<double>(),
          ms["model_bounds"]["max_e_theta_deg"].get<double>());
    }
    for (const auto& r : ms["reasons"]) std::printf("          %s\n", r.get<std::string>().c_str());
    all_pass = all_pass && ms["pass"].get<bool>();
    for (const auto& j : poses) {
      const nlohmann::json& r = j["methods"][name];
      const bool has = r.contains("error");
      const PoseError e = has ? ErrFromJson(r["error"]) : PoseError{};
      const PoseError g = has ? ErrFromJson(r["registration_error"]) : PoseError{};
      const PoseError t = ErrFromJson(j["true_error"]);
      const bool kept = std::find(ms["rejected_poses"].begin(), ms["rejected_poses"].end(),
                                  j["pose"]) == ms["rejected_poses"].end();
      rows.push_back({double(m), j["pose"].get<double>(), has ? e.e_t * 1e3 : NAN,
                      has ? e.e_theta / kDeg : NAN, t.e_t * 1e3, t.e_theta / kDeg,
                      has ? g.e_t * 1e3 : NAN, has ? g.e_theta / kDeg : NAN,
                      r["fitness"].get<double>(), kept ? 1.0 : 0.0});
    }
    summary["methods"][name] = ms;
  }
  summary["verdict"] = all_pass ? "pass" : "fail";
  WriteJson((out / "summary.json").string(), summary);
  WriteCsv((out / "errors.csv").string(),
           {"method", "pose", "e_t_mm", "e_theta_deg", "true_e_t_mm", "true_e_theta_deg",
            "registration_error_mm", "registration_error_deg", "fitness", "kept"},
           rows);
  if (vc.tracker) {
    const nlohmann::json& t = summary["tracker"];
    std::printf(
        "\ntracker (Eq. 5.45-5.46, head joint frame): %d of %d poses seen; max |e_t| %.3f mm "
        "(true %.3f on the same poses), max e_theta %.3f deg (true %.3f); tracker TCP vs the "
        "true TCP max %.3f mm / %.3f deg\n",
        t["seen"].get<int>(), static_cast<int>(poses.size()),
        t["bounds"]["max_e_t_mm"].get<double>(), t["true_bounds"]["max_e_t_mm"].get<double>(),
        t["bounds"]["max_e_theta_deg"].get<double>(),
        t["true_bounds"]["max_e_theta_deg"].get<double>(), t["vs_truth_max_mm"].get<double>(),
        t["vs_truth_max_deg"].get<double>());
    if (t.contains("calibration_failure")) {
      std::printf("tracker not used: %s\n", t["calibration_failure"].get<std::string>().c_str());
    }
  }
  WriteCampaignReport(out, summary, poses, scenario);
  std::printf(
      "\nverdict: %s (bounds within %.1f mm / %.2f deg of the true ones, success >= %.0f "
      "%%); results in %s (report.html)\n",
      all_pass ? "pass" : "FAIL", vc.tolerance_t * 1e3, vc.tolerance_theta / kDeg,
      vc.min_success_percent, out.string().c_str());
  return (o.verify && !all_pass) ? 3 : 0;
}

int RunDepthSweep(const DepthSweepOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  if (!scenario.poses[0].T_sensor_tcp) {
    throw std::invalid_argument(scenario.path + ": poses[0] must be a tcp_in_sensor pose");
  }
  const std::vector<std::string>& names = scenario.verification.methods;
  std::vector<RegistrationMethod> methods;
  for (const auto& n : names) methods.push_back(*ParseMethod(n));
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "depth_sweep");
  std::filesystem::create_directories(out);
  std::printf("twinbench depth-sweep %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  const std::string& from = scenario.verification.model_from;
  const PointCloud model =
      LoadTarget(from.empty() ? o.scenario : from, o.model_dir, scenario.verification.target);
  RegistrationPipelineSettings reg = scenario.registration;
  reg.fine.num_threads = reg.sift.num_threads = 2;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 2;
  const FineRegistrationTarget target(model, reg.fine);
  HandViewRenderer renderer(scenario, /*camera_noise=*/true);
  // Sec. 6.3: the first pose's TCP moved along its line of sight.
  const Eigen::Vector3d ray = scenario.poses[0].T_sensor_tcp->translation().normalized();
  std::printf("  %-6s %8s", "z (m)", "true mm");
  for (const auto& n : names) std::printf("  %8s reg mm  reg deg", n.c_str());
  std::printf("\n");
  std::vector<std::vector<double>> rows;
  std::vector<double> zs;
  std::vector<bool> good;
  PlotSpec plot;
  plot.title = "registration error against the truth along the line of sight (Sec. 6.3)";
  plot.xlabel = "TCP depth (m)";
  plot.ylabel = "|e_t| of the registered TCP (mm)";
  std::vector<PlotSeries> series(names.size());
  for (std::size_t m = 0; m < names.size(); ++m) series[m].title = names[m];
  for (int k = 0; 0.20 + 0.02 * k <= 0.6001; ++k) {
    const double z = 0.20 + 0.02 * k;
    PoseConfig pose = scenario.poses[0];
    pose.T_sensor_tcp->translation() = ray * (z / ray.z());
    HandView v;
    try {
      v = renderer.RenderPose(pose, 1000u + k, 500 + k);
    } catch (const std::runtime_error& e) {
      std::printf("  %.2f   unreachable\n", z);
      continue;
    }
    const nlohmann::json j = ProcessPose({v}, scenario, methods, names, target, reg);
    std::printf("  %.2f   %8.2f", z, v.held.tcp_error_sensor.e_t * 1e3);
    std::vector<double> row = {z, v.held.tcp_error_sensor.e_t * 1e3,
                               v.held.tcp_error_sensor.e_theta / kDeg};
    bool all_good = true;
    for (std::size_t m = 0; m < names.size(); ++m) {
      const nlohmann::json& r = j["methods"][names[m]];
      const bool ok = r.contains("registration_error");
      const double et = ok ? r["registration_error"]["e_t_mm"].get<double>() : -1.0;
      const double eth = ok ? r["registration_error"]["e_theta_deg"].get<double>() : -1.0;
      std::printf("  %15.3f %8.3f", et, eth);
      row.push_back(et);
      row.push_back(eth);
      all_good = all_good && ok && et <= scenario.verification.tolerance_t * 1e3;
      if (ok) {
        series[m].x.push_back(z);
        series[m].y.push_back(et);
      }
    }
    std::printf("\n");
    rows.push_back(row);
    zs.push_back(z);
    good.push_back(all_good);
  }
  // The stable range: the longest run of depths where every method is within the tolerance.
  std::size_t best_start = 0, best_len = 0;
  for (std::size_t a = 0; a < good.size();) {
    if (!good[a]) {
      ++a;
      continue;
    }
    std::size_t b = a;
    while (b < good.size() && good[b]) ++b;
    if (b - a > best_len) {
      best_len = b - a;
      best_start = a;
    }
    a = b;
  }
  std::vector<std::string> header = {"z_m", "true_e_t_mm", "true_e_theta_deg"};
  for (const auto& n : names) {
    header.push_back(n + "_registration_e_t_mm");
    header.push_back(n + "_registration_e_theta_deg");
  }
  WriteCsv((out / "depth_sweep.csv").string(), header, rows);
  plot.series = series;
  Plot((out / "depth_sweep").string(), plot);
  if (best_len == 0) {
    std::printf("\nno depth where every method is within %.1f mm of the truth\n",
                scenario.verification.tolerance_t * 1e3);
  } else {
    std::printf(
        "\nstable range (every method within %.1f mm of the truth): %.2f-%.2f m (thesis: "
        "0.32-0.55 m); the scenario's campaign draws depths from %.2f-%.2f m\n",
        scenario.verification.tolerance_t * 1e3, zs[best_start], zs[best_start + best_len - 1],
        scenario.verification.z_min, scenario.verification.z_max);
  }
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace twinbench
