// twinbench recover: from a campaign's kept poses, attribute the TCP errors to joints through
// the nominal body Jacobian (the thesis's Ch. 8 proposal) and identify the parameters the
// scenario chooses (core/identification), from the registration, the tracker and the
// twin's truth in turn; compare the estimates with the injected truth, and check the
// correction on held-out poses.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/identification/kinematic_identification.hpp"
#include "sim/urdf_kinematics.hpp"
#include "tools/campaign_data.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"
#include "tools/recover_report.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The injected value of a parameter, in its report unit; NaN when it has none.
double TrueValue(const Scenario& sc, const std::string& name) {
  auto joint = [&](const char* prefix) {
    return std::stoi(name.substr(std::string(prefix).size())) - 1;
  };
  if (name.rfind("joint_offset_", 0) == 0) {
    return sc.errors.joint_offsets[joint("joint_offset_")] / kDeg;
  }
  if (name.rfind("stiffness_", 0) == 0) return sc.stiffness.k_true[joint("stiffness_")];
  if (name.rfind("link_d_", 0) == 0) return sc.errors.d_errors[joint("link_d_")] * 1e3;
  if (name.rfind("link_a_", 0) == 0) return sc.errors.a_errors[joint("link_a_")] * 1e3;
  for (const bool ext : {false, true}) {
    const std::string what = ext ? "extrinsics_" : "docking_";
    if (name.rfind(what, 0) != 0) continue;
    const Eigen::Isometry3d& T = ext ? sc.errors.extrinsics : sc.errors.docking;
    const char kind = name[what.size()];
    const int axis = name[what.size() + 1] - 'x';
    return kind == 't' ? T.translation()[axis] * 1e3 : RotationLog(T.linear())[axis] / kDeg;
  }
  return NAN;
}

struct Adequacy {
  bool known = false, adequate = true;
  double rms_t = 0.0, rms_rot = 0.0;  ///< m, rad: the truth fit's residual
};

// The spread of a source's own measurement error about its mean, in the TCP frame (the mean
// is a constant frame error the TCP correction takes up): RMS of |t| and |w|.
void MeasurementSpread(const std::vector<IdentificationSample>& measured,
                       const std::vector<Eigen::Isometry3d>& truth, double* t, double* rot) {
  std::vector<Vector6d> e;
  Vector6d mean = Vector6d::Zero();
  for (std::size_t i = 0; i < measured.size(); ++i) {
    e.push_back(PoseResidual(truth[i], measured[i].T_sensor_tcp));
    mean += e.back();
  }
  *t = *rot = 0.0;
  if (e.empty()) return;
  mean /= static_cast<double>(e.size());
  for (const auto& v : e) {
    *t += (v - mean).head<3>().squaredNorm();
    *rot += (v - mean).tail<3>().squaredNorm();
  }
  *t = std::sqrt(*t / e.size());
  *rot = std::sqrt(*rot / e.size());
}

struct HeldOut {
  double mean_before = 0.0, mean_after = 0.0;  ///< m: |t| of predicted vs reference
  std::vector<double> before, after;           ///< m, per sample
  int count = 0;
};

HeldOut Evaluate(const RobotKinematics& nominal, const KinematicParameters& start,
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

// Ch. 8: how much of the campaign's 6-D errors one joint's constant offset (column J_i) or
// its compliance (column tau_i J_i) explains on its own, the errors scaled by the sigmas.
struct Attribution {
  ArmVector offset = ArmVector::Zero(), compliance = ArmVector::Zero();  ///< fraction
  ArmVector offset_value = ArmVector::Zero();                            ///< rad
  /// Per sample: the same shares for that pose's error alone.
  std::vector<ArmVector> pose_offset, pose_compliance;
};

Attribution Attribute(const RobotKinematics& nominal, const ArmVector& k_nominal,
                      const std::vector<IdentificationSample>& samples, double sigma_t,
                      double sigma_rot) {
  Attribution a;
  const KinematicParameters start = NominalParameters(k_nominal);
  std::vector<Vector6d> errors;
  std::vector<ArmJacobian> jacobians;
  double total = 0.0;
  for (const auto& s : samples) {
    Vector6d e = PoseResidual(PredictSensorTcp(nominal, start, s), s.T_sensor_tcp);
    ArmJacobian J =
        ArmTcpBodyJacobian(nominal, s.motor_angles + s.torques.cwiseQuotient(k_nominal));
    e.head<3>() /= sigma_t;
    e.tail<3>() /= sigma_rot;
    J.topRows<3>() /= sigma_t;
    J.bottomRows<3>() /= sigma_rot;
    errors.push_back(e);
    jacobians.push_back(J);
    total += e.squaredNorm();
  }
  // Per pose: the best single-joint fit of that pose's error.
  for (std::size_t p = 0; p < samples.size(); ++p) {
    ArmVector off = ArmVector::Zero(), com = ArmVector::Zero();
    const double e2 = errors[p].squaredNorm();
    for (int i = 0; i < kArmDof && e2 > 0.0; ++i) {
      for (const bool with_torque : {false, true}) {
        const Vector6d col = jacobians[p].col(i) * (with_torque ? samples[p].torques[i] : 1.0);
        const double den = col.squaredNorm();
        const double alpha = den > 0.0 ? col.dot(errors[p]) / den : 0.0;
        (with_torque ? com : off)[i] = 1.0 - (errors[p] - alpha * col).squaredNorm() / e2;
      }
    }
    a.pose_offset.push_back(off);
    a.pose_compliance.push_back(com);
  }
  for (int i = 0; i < kArmDof; ++i) {
    for (const bool with_torque : {false, true}) {
      double num = 0.0, den = 0.0;
      for (std::size_t p = 0; p < samples.size(); ++p) {
        const Vector6d col = jacobians[p].col(i) * (with_torque ? samples[p].torques[i] : 1.0);
        num += col.dot(errors[p]);
        den += col.squaredNorm();
      }
      const double alpha = den > 0.0 ? num / den : 0.0;
      double left = 0.0;
      for (std::size_t p = 0; p < samples.size(); ++p) {
        const Vector6d col = jacobians[p].col(i) * (with_torque ? samples[p].torques[i] : 1.0);
        left += (errors[p] - alpha * col).squaredNorm();
      }
      const double explained = total > 0.0 ? 1.0 - left / total : 0.0;
      (with_torque ? a.compliance : a.offset)[i] = explained;
      if (!with_torque) a.offset_value[i] = alpha;
    }
  }
  return a;
}

}  // namespace

int RunRecover(const RecoverOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const IdentificationConfig& ic = scenario.identification;
  const std::filesystem::path campaign_dir = OutputDir(o.campaign_dir, o.scenario, "campaign");
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "recover");
  std::filesystem::create_directories(out);
  std::printf("twinbench recover %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  if (o.campaign_dir.empty()) {
    // The scenario's campaign, resumed: poses already done are not redone.
    CampaignOptions c;
    c.scenario = o.scenario;
    c.out_dir = campaign_dir.string();
    c.threads = o.threads;
    c.resume = !o.fresh;
    c.rerun_hint = "rerun recover with --fresh";
    RunCampaign(c);
    std::printf("\n");
  }
  const std::filesystem::path jsonl = campaign_dir / "poses.jsonl";
  const std::filesystem::path summary_file = campaign_dir / "summary.json";
  for (const auto& f : {jsonl, summary_file}) {
    if (!std::filesystem::exists(f)) {
      throw std::runtime_error(f.string() + ": not there (run the campaign first)");
    }
  }
  // In pose order: the held-out split must not depend on which worker finished first.
  std::vector<nlohmann::json> poses;
  for (auto& [index, record] : ReadPoseRecords(jsonl, /*skip_unreadable=*/false)) {
    poses.push_back(std::move(record));
  }
  nlohmann::json summary;
  {
    std::ifstream in(summary_file);
    summary = nlohmann::json::parse(in);
  }
  const std::string method = ic.method.empty() ? summary.at("methods").begin().key() : ic.method;
  if (!summary.at("methods").contains(method)) {
    throw std::runtime_error(summary_file.string() + ": the campaign has no method '" + method +
                             "'");
  }
  for (const auto& j : poses) {
    if (!j.contains("joints") || !j.contains("T_sensor_tcp_true")) {
      throw std::runtime_error(jsonl.string() + ": pose " +
                               j.value("pose", nlohmann::json()).dump() +
                               " has no joint data (an older campaign): rerun it without --resume");
    }
  }
  std::vector<int> rejected = summary["methods"][method]["rejected_poses"].get<std::vector<int>>();

  const RobotKinematics nominal =
      NominalKinematicsFromUrdf(UrdfKinematics::Load(scenario.urdf_path));
  const ArmVector& k_nominal = scenario.stiffness.k_nominal;
  const KinematicParameters start = NominalParameters(k_nominal);

  // The samples of each source: the kept registrations, the poses the tracker saw, the
  // truth at every pose; the truth of every pose for the held-out check.
  struct Source {
    std::string name;
    bool sees_extrinsics = true;  ///< the tracker measures from the head's joint frame
    std::vector<IdentificationSample> fit, held_out, held_out_truth;
    std::vector<Eigen::Isometry3d> fit_truth;    ///< the true TCP of each fitted pose
    std::vector<int> fit_poses, held_out_poses;  ///< campaign pose indices
    IdentificationSettings settings;
    std::optional<IdentificationResult> result;  ///< none: too few poses
    double ms = 0.0;
  };
  std::vector<Source> sources(3);
  sources[0].name = "registration (" + method + ")";
  sources[1].name = "tracker";
  sources[1].sees_extrinsics = false;
  sources[2].name = "truth";
  for (std::size_t s = 0; s < sources.size(); ++s) {
    for (const auto& j : poses) {
      std::optional<Eigen::Isometry3d> T;
      if (s == 0) {
        const nlohmann::json& r = j["methods"][method];
        const bool kept =
            std::find(rejected.begin(), rejected.end(), j["pose"].get<int>()) == rejected.end();
        if (kept && r.contains("T_sensor_tcp")) T = PoseFromJson(r["T_sensor_tcp"]);
      } else if (s == 1) {
        if (j.contains("tracker") && j["tracker"].value("seen", false)) {
          T = PoseFromJson(j["tracker"]["T_sensor_tcp"]);
        }
      } else {
        T = PoseFromJson(j["T_sensor_tcp_true"]);
      }
      if (!T) continue;
      // By pose index, so that a designed campaign's fitted poses are the designed ones.
      const bool hold = HeldOutPose(j["pose"].get<int>(), ic.held_out_every);
      (hold ? sources[s].held_out : sources[s].fit).push_back(SampleOf(j, *T));
      (hold ? sources[s].held_out_poses : sources[s].fit_poses).push_back(j["pose"].get<int>());
      if (!hold) sources[s].fit_truth.push_back(PoseFromJson(j["T_sensor_tcp_true"]));
      if (hold) {
        sources[s].held_out_truth.push_back(SampleOf(j, PoseFromJson(j["T_sensor_tcp_true"])));
      }
    }
  }

  // Each source identified once.
  for (Source& src : sources) {
    src.settings = SettingsOf(ic);
    if (!src.sees_extrinsics) src.settings.choice.extrinsics = false;
    const int chosen = ChosenParameterCount(src.settings.choice);
    if (src.fit.empty() || 6 * static_cast<int>(src.fit.size()) < chosen) continue;
    const auto t_id = std::chrono::steady_clock::now();
    src.result = IdentifyKinematics(nominal, k_nominal, src.fit, src.settings);
    src.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_id).count();
  }

  // Model adequacy, from the twin's truth: fitted to exact TCPs, the chosen parameters
  // leave only what they cannot express (e.g. lateral compliance). That residual is
  // reported as unexplained, and estimates that absorb it are not taken as recovered.
  Adequacy adequacy;
  if (const auto& tr = sources[2].result) {
    adequacy.rms_t = tr->rms_t_after;
    adequacy.rms_rot = tr->rms_rot_after;
    adequacy.adequate =
        adequacy.rms_t <= ic.max_unexplained_t && adequacy.rms_rot <= ic.max_unexplained_rot;
    adequacy.known = true;
  }
  nlohmann::json report;
  report["scenario"] = scenario.path;
  report["campaign"] = campaign_dir.string();
  report["method"] = method;
  bool pass = true;
  nlohmann::json reasons = nlohmann::json::array();
  for (const Source& src : sources) {
    nlohmann::json sj;
    sj["fit_poses"] = src.fit.size();
    sj["held_out_poses"] = src.held_out.size();
    std::printf("\n%s: %zu poses to fit, %zu held out\n", src.name.c_str(), src.fit.size(),
                src.held_out.size());
    if (!src.result) {
      std::printf("  too few poses for %d parameters: not identified\n",
                  ChosenParameterCount(src.settings.choice));
      sj["identified"] = false;
      if (src.name.rfind(ic.source, 0) == 0) {
        pass = false;
        reasons.push_back(src.name + ": too few poses");
      }
      report["sources"][src.name] = sj;
      continue;
    }
    const IdentificationResult& r = *src.result;
    const double id_ms = src.ms;
    const HeldOut h_meas = Evaluate(nominal, start, r.estimate, src.held_out);
    // Against the truth without the TCP-frame correction: that one stands for the
    // measurement's own bias (the hand model's origin), not for the robot.
    const KinematicParameters robot = RobotPart(r.estimate);
    const HeldOut h_true = Evaluate(nominal, start, robot, src.held_out_truth);
    std::printf(
        "  rank %d of %d, condition number %.3g, %d iterations%s in %.0f ms; RMS fit residual %.3f "
        "-> %.3f mm, %.3f -> %.3f deg\n",
        r.rank, r.chosen, r.condition_number, r.iterations, r.converged ? "" : " (not converged)",
        id_ms, r.rms_t_before * 1e3, r.rms_t_after * 1e3, r.rms_rot_before / kDeg,
        r.rms_rot_after / kDeg);
    nlohmann::json outliers = nlohmann::json::array();
    for (int k : r.outliers) {
      outliers.push_back({{"pose", src.fit_poses[k]}, {"sigmas", r.residual_sigmas[k]}});
      std::printf(
          "  pose %d dropped as a gross outlier: its residual is %.1f sigmas (limit %.1f)\n",
          src.fit_poses[k], r.residual_sigmas[k], src.settings.outlier_sigmas);
    }
    sj["outlier_poses"] = outliers;
    std::printf(
        "  held out: mean |e_t| against the measurement %.3f -> %.3f mm, against the truth "
        "%.3f -> %.3f mm\n",
        h_meas.mean_before * 1e3, h_meas.mean_after * 1e3, h_true.mean_before * 1e3,
        h_true.mean_after * 1e3);
    if (r.noise_iterations > 0) {
      const Vector6d sd = r.noise_covariance.diagonal().cwiseSqrt();
      std::printf(
          "  noise estimated from the fit (%s, %d re-weightings), sigma in the TCP frame: %.3f "
          "%.3f %.3f mm, %.3f %.3f %.3f deg\n",
          r.noise_full ? "full 6x6 covariance" : "diagonal", r.noise_iterations, sd[0] * 1e3,
          sd[1] * 1e3, sd[2] * 1e3, sd[3] / kDeg, sd[4] / kDeg, sd[5] / kDeg);
    }
    double spread_t = 0.0, spread_rot = 0.0;
    MeasurementSpread(src.fit, src.fit_truth, &spread_t, &spread_rot);
    if (adequacy.known) {
      std::printf(
          "  the measurement's own error (spread about its mean, the twin's truth): %.3f mm, %.3f "
          "deg; unexplained by the model (its fit to the truth): %.3f mm, %.3f deg%s\n",
          spread_t * 1e3, spread_rot / kDeg, adequacy.rms_t * 1e3, adequacy.rms_rot / kDeg,
          adequacy.adequate ? "" : ": the model cannot express the errors");
    }
    std::printf("  %-18s %12s %10s %12s %10s %8s\n", "parameter", "estimate", "std err", "true",
                "tolerance", "");
    const bool judged = src.name.rfind(ic.source, 0) == 0;
    nlohmann::json params = nlohmann::json::array();
    std::vector<std::string> undetermined;
    int judged_count = 0;
    for (const IdentifiedParameter& p : r.parameters) {
      const double truth = TrueValue(scenario, p.name);
      const double tol = ParameterTolerance(ic, p.name, truth);
      // Judged: identifiable, with a truth (the TCP frame's has none), not absorbing an
      // unidentifiable parameter's effect.
      // Not either when the model cannot express the errors: the estimate then takes up
      // what it can of the unexplained part.
      // Nor when its standard error exceeds the tolerance: the poses see it, but too little
      // to tell an estimate within the tolerance from one outside (e.g. the stiffness of a
      // joint the loads hardly reach); it is reported as undetermined.
      const bool determined = p.standard_error <= tol;
      const bool judge_it = p.identifiable && std::isfinite(truth) && p.coupled_with.empty() &&
                            adequacy.adequate && determined;
      const bool ok = !judge_it || std::abs(p.value - truth) <= tol;
      std::string coupled;
      for (const auto& c : p.coupled_with) coupled += (coupled.empty() ? "" : ", ") + c;
      if (p.identifiable) {
        std::string note = coupled.empty() ? "" : "  absorbs " + coupled;
        if (coupled.empty() && std::isfinite(truth) && !determined && adequacy.adequate) {
          note = "  undetermined: std err over the tolerance";
          if (judged) undetermined.push_back(p.name);
        }
        if (!adequacy.adequate && coupled.empty() && std::isfinite(truth)) {
          char text[96];
          std::snprintf(text, sizeof text, "  off by %.4f: takes up unexplained error",
                        std::abs(p.value - truth));
          note = text;
        }
        std::printf("  %-18s %12.4f %10.4f %12.4f %10.4f %8s %s%s\n", p.name.c_str(), p.value,
                    p.standard_error, truth, tol,
                    !judge_it ? "-"
                    : ok      ? "ok"
                              : "OFF",
                    p.unit.c_str(), note.c_str());
      } else {
        std::printf("  %-18s %12s %10s %12.4f %10s %8s %s  not identifiable%s%s\n", p.name.c_str(),
                    "-", "-", truth, "-", "", p.unit.c_str(),
                    coupled.empty() ? "" : ", seen through ", coupled.c_str());
      }
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"identifiable", p.identifiable},
                        {"estimate", p.value},
                        {"standard_error", p.standard_error},
                        {"true", std::isfinite(truth) ? nlohmann::json(truth) : nlohmann::json()},
                        {"coupled_with", p.coupled_with},
                        {"judged", judge_it},
                        {"determined", determined},
                        {"tolerance", tol},
                        {"within_tolerance", ok}});
      if (judged && judge_it) ++judged_count;
      if (judged && !ok) {
        pass = false;
        reasons.push_back(src.name + ": " + p.name + " off by " +
                          std::to_string(std::abs(p.value - truth)) + " " + p.unit);
      }
    }
    if (!undetermined.empty()) {
      std::string list;
      for (const auto& n : undetermined) list += (list.empty() ? "" : ", ") + n;
      std::printf("  not judged, undetermined (standard error over the tolerance): %s\n",
                  list.c_str());
    }
    sj["undetermined"] = undetermined;
    if (judged && adequacy.adequate && ic.expect == "recovery" && judged_count == 0) {
      pass = false;
      reasons.push_back(src.name + ": no parameter determined to its tolerance");
    }
    if (judged && h_true.count > 0 && h_true.mean_after > ic.max_held_out_error) {
      pass = false;
      reasons.push_back(src.name + ": held-out mean TCP error after correction " +
                        std::to_string(h_true.mean_after * 1e3) + " mm");
    }
    // Beside the thesis's bounds (the max of noisy per-pose tuples, Eq. 7.1): the bounds of
    // the identified model, its error tuples predicted at every campaign pose.
    const ErrorBounds mb = ModelBounds(nominal, k_nominal, robot, poses);
    const double max_t = mb.max_e_t, max_theta = mb.max_e_theta;
    const double true_t = summary["true_bounds"]["max_e_t_mm"].get<double>();
    const double true_theta = summary["true_bounds"]["max_e_theta_deg"].get<double>();
    std::printf(
        "  model-based bounds (the identified model at all %zu poses): max |e_t| %.3f mm (true "
        "%.3f), max e_theta %.3f deg (true %.3f)\n",
        poses.size(), max_t * 1e3, true_t, max_theta / kDeg, true_theta);
    sj["model_bounds"] = {{"max_e_t_mm", max_t * 1e3}, {"max_e_theta_deg", max_theta / kDeg}};
    sj["identified"] = true;
    sj["ms"] = id_ms;
    sj["rank"] = r.rank;
    sj["chosen"] = r.chosen;
    sj["condition_number"] = r.condition_number;
    sj["converged"] = r.converged;
    sj["rms_fit_mm"] = {r.rms_t_before * 1e3, r.rms_t_after * 1e3};
    sj["rms_fit_deg"] = {r.rms_rot_before / kDeg, r.rms_rot_after / kDeg};
    sj["held_out_vs_measurement_mm"] = {h_meas.mean_before * 1e3, h_meas.mean_after * 1e3};
    sj["held_out_vs_truth_mm"] = {h_true.mean_before * 1e3, h_true.mean_after * 1e3};
    nlohmann::json per_pose = nlohmann::json::array();
    for (int k = 0; k < h_true.count; ++k) {
      per_pose.push_back({{"pose", src.held_out_poses[k]},
                          {"before_mm", h_true.before[k] * 1e3},
                          {"after_mm", h_true.after[k] * 1e3}});
    }
    sj["held_out_vs_truth_per_pose"] = per_pose;
    sj["judged"] = judged;
    sj["measurement_spread_mm"] = spread_t * 1e3;
    sj["measurement_spread_deg"] = spread_rot / kDeg;
    if (r.noise_iterations > 0) {
      const Vector6d sd = r.noise_covariance.diagonal().cwiseSqrt();
      sj["noise_sigma_tcp_frame"] = {{"t_mm", {sd[0] * 1e3, sd[1] * 1e3, sd[2] * 1e3}},
                                     {"w_deg", {sd[3] / kDeg, sd[4] / kDeg, sd[5] / kDeg}},
                                     {"reweightings", r.noise_iterations},
                                     {"full_covariance", r.noise_full}};
    }
    sj["parameters"] = params;
    report["sources"][src.name] = sj;
  }

  // A designed campaign: what the design predicted beside what the registration's fit got.
  if (summary.contains("pose_design") && report["sources"].contains(sources[0].name) &&
      report["sources"][sources[0].name].value("identified", false)) {
    const nlohmann::json& reg = report["sources"][sources[0].name]["parameters"];
    nlohmann::json rows = nlohmann::json::array();
    std::printf(
        "\npose design (%d of %d candidates): standard errors predicted for random poses, for "
        "the design, and the registration's\n",
        static_cast<int>(summary["pose_design"]["fitted_poses"].size()),
        summary["pose_design"]["candidates"].get<int>());
    for (const auto& d : summary["pose_design"]["parameters"]) {
      if (!d["in_criterion"].get<bool>()) continue;
      const std::string name = d["name"].get<std::string>();
      double achieved = NAN;
      for (const auto& p : reg) {
        if (p["name"] != name || !p["identifiable"].get<bool>()) continue;
        achieved = p["standard_error"].get<double>();
        if (name.rfind("stiffness_", 0) == 0) {
          achieved *= 100.0 / k_nominal[std::stoi(name.substr(10)) - 1];
        }
      }
      rows.push_back(
          {{"name", name},
           {"unit", d["unit"]},
           {"tolerance", d["tolerance"]},
           {"se_random", d["se_random"]},
           {"se_designed", d["se_designed"]},
           {"se_achieved", std::isfinite(achieved) ? nlohmann::json(achieved) : nlohmann::json()}});
      std::printf("  %-16s %9.4f %9.4f %9.4f %s (tolerance %.4f)\n", name.c_str(),
                  d["se_random"].get<double>(), d["se_designed"].get<double>(), achieved,
                  d["unit"].get<std::string>().c_str(), d["tolerance"].get<double>());
    }
    report["pose_design"] = rows;
  }

  if (adequacy.known) {
    std::printf(
        "\nmodel adequacy (the chosen parameters fitted to the true TCPs): %.3f mm, %.3f deg "
        "unexplained (at most %.3f mm, %.3f deg): %s\n",
        adequacy.rms_t * 1e3, adequacy.rms_rot / kDeg, ic.max_unexplained_t * 1e3,
        ic.max_unexplained_rot / kDeg,
        adequacy.adequate ? "the model expresses the errors"
                          : "UNEXPLAINED residual: the errors include what the model cannot "
                            "express; its estimates are not recovered values");
    report["adequacy"] = {{"unexplained_rms_mm", adequacy.rms_t * 1e3},
                          {"unexplained_rms_deg", adequacy.rms_rot / kDeg},
                          {"adequate", adequacy.adequate},
                          {"expect", ic.expect}};
    const bool want_adequate = ic.expect == "recovery";
    if (adequacy.adequate != want_adequate) {
      pass = false;
      reasons.push_back(want_adequate
                            ? "the model leaves " + std::to_string(adequacy.rms_t * 1e3) +
                                  " mm unexplained: the errors are not the chosen parameters'"
                            : "the scenario expects an unexplained residual, the model "
                              "explains the errors");
    }
  }

  // Attribution (Ch. 8) on the registration's kept poses, and on the truth beside it.
  std::vector<std::vector<double>> rows;
  PlotSpec plot;
  plot.title = "share of the campaign's TCP errors one joint explains alone (Ch. 8)";
  plot.xlabel = "joint";
  plot.ylabel = "explained (%)";
  plot.extra = {"set boxwidth 0.2", "set style fill solid 0.6", "set xrange [0.5:7.5]",
                "set yrange [0:100]", "set xtics 1"};
  const char* names[] = {"registration", "truth"};
  for (int s = 0; s < 2; ++s) {
    const Source& src = sources[s == 0 ? 0 : 2];
    std::vector<IdentificationSample> all = src.fit;
    all.insert(all.end(), src.held_out.begin(), src.held_out.end());
    std::vector<int> ids = src.fit_poses;
    ids.insert(ids.end(), src.held_out_poses.begin(), src.held_out_poses.end());
    if (all.empty()) continue;
    const Attribution a = Attribute(nominal, k_nominal, all, ic.sigma_t, ic.sigma_rot);
    PlotSeries off{std::string(names[s]) + ": offset", {}, {}, "boxes"};
    PlotSeries com{std::string(names[s]) + ": compliance", {}, {}, "boxes"};
    std::printf("\nattribution, %s (%zu poses): explained %% by joint offset / compliance alone\n",
                names[s], all.size());
    for (int i = 0; i < kArmDof; ++i) {
      std::printf("  joint %d: %6.1f %% (offset %.3f deg)  %6.1f %%\n", i + 1, 100 * a.offset[i],
                  a.offset_value[i] / kDeg, 100 * a.compliance[i]);
      rows.push_back({double(s), double(i + 1), 100 * a.offset[i], a.offset_value[i] / kDeg,
                      100 * a.compliance[i]});
      off.x.push_back(i + 1 - 0.3 + 0.4 * s);
      off.y.push_back(std::max(0.0, 100 * a.offset[i]));
      com.x.push_back(i + 1 - 0.1 + 0.4 * s);
      com.y.push_back(std::max(0.0, 100 * a.compliance[i]));
    }
    plot.series.push_back(off);
    plot.series.push_back(com);
    nlohmann::json per_pose = nlohmann::json::array();
    for (std::size_t p = 0; p < all.size(); ++p) {
      per_pose.push_back(
          {{"pose", ids[p]},
           {"offset_explained",
            std::vector<double>(a.pose_offset[p].data(), a.pose_offset[p].data() + kArmDof)},
           {"compliance_explained", std::vector<double>(a.pose_compliance[p].data(),
                                                        a.pose_compliance[p].data() + kArmDof)}});
    }
    report["attribution"][names[s]]["per_pose"] = per_pose;
    report["attribution"][names[s]]["offset_explained"] =
        std::vector<double>(a.offset.data(), a.offset.data() + kArmDof);
    report["attribution"][names[s]]["compliance_explained"] =
        std::vector<double>(a.compliance.data(), a.compliance.data() + kArmDof);
  }
  WriteCsv(
      (out / "attribution.csv").string(),
      {"source", "joint", "offset_explained_percent", "offset_deg", "compliance_explained_percent"},
      rows);
  if (!plot.series.empty()) Plot((out / "attribution").string(), plot);
  report["verdict"] = pass ? "pass" : "fail";
  report["reasons"] = reasons;
  report["judged_source"] = ic.source;
  WriteJson((out / "recover.json").string(), report);
  WriteRecoverReport(out, report, scenario);
  std::printf("\nverdict (%s): %s\n", ic.source.c_str(), pass ? "pass" : "FAIL");
  for (const auto& r : reasons) std::printf("  %s\n", r.get<std::string>().c_str());
  std::printf("results in %s (report.html)\n", out.string().c_str());
  return (o.verify && !pass) ? 3 : 0;
}

}  // namespace twinbench
