// The identify verb and the two that write measurement logs with a known truth: tracker-log
// (the twin measured by its simulated tracker) and synth-log (any URDF, the calibration
// model itself at drawn perturbations).
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/identification/tree_simulation.hpp"
#include "core/kinematics/ik.hpp"
#include "core/math/pose.hpp"
#include "sim/random_streams.hpp"
#include "sim/scenario.hpp"
#include "sim/tracker.hpp"
#include "sim/twin.hpp"
#include "sim/urdf_tree.hpp"
#include "tools/engine/output_file.hpp"
#include "tools/identify_commands.hpp"
#include "tools/identify_output.hpp"
#include "tools/outputs.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A log written whole or not at all (WriteFileAtomically: a synced temporary file renamed
// into place; an OutputError naming the file and the reason).
void WriteLogAtomically(const fs::path& path, const KinematicTree& tree,
                        const std::vector<LogFrame>& frames, const std::vector<TreeSample>& samples,
                        const std::vector<bool>& effort_logged,
                        const std::vector<std::string>& names, const std::vector<double>& times) {
  WriteFileAtomically(path, MeasurementLogText(tree, frames, samples, effort_logged, names, times));
}

std::string Vec3(const Eigen::Vector3d& v, int digits) {
  char b[128];
  std::snprintf(b, sizeof b, "[%.*f, %.*f, %.*f]", digits, v.x(), digits, v.y(), digits, v.z());
  return b;
}

// A pose as the configs write it, rounded (the guess a person measures by hand).
std::string PoseYaml(const Eigen::Isometry3d& T, double round_mm, double round_deg, bool rotation) {
  auto round = [](const Eigen::Vector3d& v, double step) {
    return Eigen::Vector3d((v / step).array().round() * step);
  };
  std::string s = "{xyz_mm: " + Vec3(round(T.translation() * 1e3, round_mm), 1);
  if (rotation) s += ", rpy_deg: " + Vec3(round(RpyFromRotation(T.linear()) / kDeg, round_deg), 1);
  return s + "}";
}

}  // namespace

int RunIdentifyVerb(const IdentifyOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // Everything is read and checked before anything is written.
  const IdentifyInputs in = [&] {
    try {
      return LoadIdentifyInputs(o.config, o.log, o.truth);
    } catch (const YamlError& e) {
      throw IdentifyInputError(e.what());
    }
  }();
  const fs::path out = OutputDir(o.out_dir, o.config, "identify");
  std::printf(
      "twinbench identify %s -> %s\nrobot '%s' (%s): %d joints, %d variables; %zu frames; "
      "%zu rungs\n",
      in.config.path.c_str(), out.string().c_str(), in.robot_name.c_str(),
      in.config.urdf_path.c_str(), static_cast<int>(in.tree->joints().size()),
      in.tree->NumVariables(), in.problem.frames.size(), in.ladder.size());
  const IdentifyResult result = RunIdentify(in, [&](int rung, const std::string& stage) {
    std::fprintf(stderr, "  rung %d/%zu '%s': %s\n", rung + 1, in.ladder.size(),
                 in.ladder[rung].name.c_str(), stage.c_str());
  });
  PrintIdentifyResult(in, result);
  WriteIdentifyOutputs(out, in, result);
  std::printf("wrote %s/{identify.json, residuals.csv, %s, report.html, plots/} in %.2f s\n",
              out.string().c_str(), CalibratedUrdfName(in).c_str(), Seconds(t0));
  return 0;
}

TrackerLogCounts WriteTrackerLog(const Scenario& scenario, const TrackerLogOptions& o,
                                 const fs::path& out, bool progress) {
  const KinematicTree tree = LoadUrdfTree(scenario.urdf_path);
  Twin twin = MakeTwin(scenario);
  TrackerSim tracker(twin.model(), scenario.tracker);
  std::mt19937 rng = StreamRng(scenario.seed, RandomStream::kTrackerLog);
  if (o.payload_kg > 0.0) twin.SetPayload(0.0, o.payload_offset);

  // The log's variables from the robot's joints, by name.
  const int n = tree.NumVariables();
  std::vector<int> arm(kArmDof, -1);
  int torso = -1, pan = -1, tilt = -1;
  for (int v = 0; v < n; ++v) {
    const std::string& name = tree.joints()[tree.variables()[v]].name;
    if (name == "torso_yaw") torso = v;
    if (name == "head_pan") pan = v;
    if (name == "head_tilt") tilt = v;
    for (int i = 0; i < kArmDof; ++i) {
      if (name == "arm" + std::to_string(i + 1)) arm[i] = v;
    }
  }
  if (torso < 0 || pan < 0 || tilt < 0 || std::find(arm.begin(), arm.end(), -1) != arm.end() ||
      n != kArmDof + 3) {
    throw std::runtime_error(scenario.urdf_path +
                             ": not the twin's URDF (expected the joints torso_yaw, head_pan, "
                             "head_tilt and arm1..arm7)");
  }
  const std::vector<LogFrame> frames = {{"hand_target", true}, {"head_target", true}};
  std::vector<bool> effort_logged(n, false);
  for (int v : arm) effort_logged[v] = true;

  std::uniform_real_distribution<double> torso_yaw(-o.torso_range_deg * kDeg,
                                                   o.torso_range_deg * kDeg);
  std::uniform_real_distribution<double> head_pan(-30 * kDeg, 30 * kDeg), head_tilt(0, 35 * kDeg);
  std::uniform_real_distribution<double> payload(0.0, o.payload_kg);
  std::vector<TreeSample> samples;
  std::vector<std::string> names;
  std::vector<double> times;
  int hand_seen = 0, head_seen = 0, none_seen = 0;
  for (int s = 0; s < o.samples; ++s) {
    RobotConfiguration c;
    c.torso_yaw = torso_yaw(rng);
    // Tilt drawn before pan (core/math/draws.hpp: the order every log so far was made in).
    const double tilt_drawn = head_tilt(rng);
    const double pan_drawn = head_pan(rng);
    c.head = Eigen::Vector2d(pan_drawn, tilt_drawn);
    c.arm = RandomArmConfiguration(twin.nominal(), rng);
    if (o.payload_kg > 0.0) twin.SetPayload(payload(rng), o.payload_offset);
    const HeldPose held = twin.Hold(c, rng);
    TreeSample sample;
    sample.q = Eigen::VectorXd::Zero(n);
    sample.effort = Eigen::VectorXd::Constant(n, NAN);
    sample.q[torso] = c.torso_yaw;
    sample.q[pan] = c.head.x();
    sample.q[tilt] = c.head.y();
    for (int i = 0; i < kArmDof; ++i) {
      sample.q[arm[i]] = held.measured_motor_angles[i];
      sample.effort[arm[i]] = held.measured_torques[i];
    }
    // One sample a second at 100 Hz: the mean of the first o.frames tracker frames that see
    // the target (Eq. 4.13-4.17), as a person averages a held configuration.
    const long frame = 100L * s;
    auto measure = [&](TrackerTarget target) -> std::optional<Eigen::Isometry3d> {
      std::vector<Eigen::Isometry3d> seen;
      for (int k = 0; k < o.frames; ++k) {
        const TrackerMeasurement m = tracker.Measure(twin.data(), target, frame + k, rng);
        if (m.valid) seen.push_back(m.T_tracker_target);
      }
      if (seen.empty()) return std::nullopt;
      return AveragePoses(seen);
    };
    const std::optional<Eigen::Isometry3d> hand = measure(TrackerTarget::kHand);
    const std::optional<Eigen::Isometry3d> head = measure(TrackerTarget::kHead);
    sample.measured = {hand, head};
    hand_seen += hand.has_value();
    head_seen += head.has_value();
    none_seen += !hand && !head;
    samples.push_back(std::move(sample));
    names.push_back(std::to_string(s));
    times.push_back(frame / scenario.tracker.rate_hz);
    if (progress && ((s + 1) % 100 == 0 || s + 1 == o.samples)) {
      std::fprintf(stderr, "  %d/%d configurations\n", s + 1, o.samples);
    }
  }

  // The truth in the calibration model's terms (tree_model.hpp): the log's joint positions
  // are the motor angles, so that theta = q + offset + tau / K_true.
  TruthSidecar truth;
  truth.source =
      "twinbench tracker-log " + scenario.path + " (seed " + std::to_string(scenario.seed) + ")";
  truth.base = scenario.tracker.T_world_tracker.inverse();
  truth.frames["hand_target"] = scenario.tracker.T_tcp_target;
  truth.frames["head_target"] = scenario.tracker.T_head_target;
  const KinematicErrors& e = scenario.errors;
  for (int i = 0; i < kArmDof; ++i) {
    const std::string j = "arm" + std::to_string(i + 1);
    truth.parameters["offset." + j] = e.joint_offsets[i];
    truth.parameters["dh.d." + j] = e.d_errors[i];
    truth.parameters["dh.a." + j] = e.a_errors[i];
    truth.parameters["compliance." + j] = 1.0 / scenario.stiffness.k_true[i];
  }
  const Eigen::Matrix<double, 6, 1> docking = CorrectionOf(e.docking);
  const char* comp[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  for (int k = 0; k < 6; ++k)
    truth.parameters[std::string("origin.") + comp[k] + ".arm_base_fixed"] = docking[k];
  // The standard ladder's geometry: dh on the joints whose origins are modified DH rows (the
  // arm's, head pan and tilt, torso yaw), origins on the rest.
  TreeProblem frames_only;
  frames_only.tree = &tree;
  frames_only.frames = {{"hand_target", tree.LinkIndex("tcp"), true, {}},
                        {"head_target", tree.LinkIndex("head"), true, {}}};
  const std::vector<int> dh = GroupJoints(frames_only, TreeGroup::kDh);
  for (std::size_t j = 0; j < tree.joints().size(); ++j) {
    const bool is_dh = std::find(dh.begin(), dh.end(), static_cast<int>(j)) != dh.end();
    truth.geometry[tree.joints()[j].name] = is_dh ? "dh" : "origins";
  }

  fs::create_directories(out);
  WriteLogAtomically(out / "log.csv", tree, frames, samples, effort_logged, names, times);
  WriteTruthSidecar((out / "truth.json").string(), truth);
  std::ostringstream y;
  // The noise of a mean of o.frames frames.
  const double sigma_mm =
      std::max(1e-3, scenario.tracker.translation_sigma * 1e3 / std::sqrt(o.frames));
  const double sigma_deg =
      std::max(1e-4, scenario.tracker.rotation_sigma / kDeg / std::sqrt(o.frames));
  y << "# Written by twinbench tracker-log from " << scenario.path
    << ": the twin's arm, head and\n"
       "# torso at "
    << o.samples
    << " random configurations, its tracker's hand and head targets\n"
       "# (each the mean of "
    << o.frames
    << " frames).\n"
       "# The targets' offsets are guesses rounded to 10 mm and 5 deg, as measured by hand; the\n"
       "# log's arm columns are the motor angles and their efforts the torque sensors'.\n"
    << "urdf: " << fs::absolute(scenario.urdf_path).lexically_normal().string() << "\n"
    << "log: log.csv\ntruth: truth.json\nframes:\n"
    << "  - {name: hand_target, link: tcp, type: pose, offset: "
    << PoseYaml(scenario.tracker.T_tcp_target, 10, 5, true) << "}\n"
    << "  - {name: head_target, link: head, type: pose, offset: "
    << PoseYaml(scenario.tracker.T_head_target, 10, 5, true) << "}\n"
    << "base_guess: auto\n"
    << "noise: {sigma_mm: " << sigma_mm << ", sigma_deg: " << sigma_deg << "}\n"
    << "loads: {torques: measured}\n"
    << "cross_validation: {folds: 5, seed: 1}\n";
  WriteFileAtomically(out / "identify.yaml", y.str());
  return {hand_seen, head_seen, none_seen};
}

int RunTrackerLog(const TrackerLogOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario scenario = LoadScenario(o.scenario);
  const fs::path out = OutputDir(o.out_dir, o.scenario, "tracker_log");
  std::printf("twinbench tracker-log %s -> %s: %d random configurations\n", scenario.path.c_str(),
              out.string().c_str(), o.samples);
  const TrackerLogCounts n = WriteTrackerLog(scenario, o, out, /*progress=*/true);
  std::printf("hand target seen in %d, head target in %d, neither in %d of %d configurations\n",
              n.hand_seen, n.head_seen, n.none_seen, o.samples);
  std::printf("wrote %s/{log.csv, truth.json, identify.yaml} in %.2f s\n", out.string().c_str(),
              Seconds(t0));
  return 0;
}

int RunSynthLog(const SynthLogOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // The config without its log: the robot, frames, loads and ladder say what to perturb.
  const IdentifyConfig config = [&] {
    try {
      return LoadIdentifyConfig(o.config);
    } catch (const YamlError& e) {
      throw IdentifyInputError(e.what());
    }
  }();
  const std::string xml = [&] {
    std::ifstream f(config.urdf_path);
    if (!f) throw UrdfError(config.urdf_path + ": cannot open");
    std::ostringstream text;
    text << f.rdbuf();
    return text.str();
  }();
  const KinematicTree tree = ParseUrdfTree(xml, config.urdf_path);
  const std::string robot = UrdfRobotName(xml, config.urdf_path);
  const fs::path out = OutputDir(o.out_dir, o.config, "synth_log");
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal;
  TreeProblem truth;
  truth.tree = &tree;
  truth.load = ConfigLoad(config, tree);
  auto draw = [&](double t_sigma, double r_sigma) {
    Eigen::Matrix<double, 6, 1> x;
    for (int k = 0; k < 6; ++k) x[k] = (k < 3 ? t_sigma : r_sigma) * normal(rng);
    return Correction(x);
  };
  truth.base = config.base_guess.value_or(Eigen::Isometry3d::Identity()) * draw(0.02, 2 * kDeg);
  TruthSidecar sidecar;
  sidecar.source = "twinbench synth-log " + config.path + " (seed " + std::to_string(o.seed) + ")";
  sidecar.base = truth.base;
  std::vector<LogFrame> frames;
  for (MeasuredFrame f : ConfigFrames(config, tree)) {
    f.offset = f.offset * draw(o.perturbation * 3e-3, f.pose ? o.perturbation * kDeg : 0.0);
    if (!f.pose) f.offset.linear().setIdentity();
    sidecar.frames[f.name] = f.offset;
    frames.push_back({f.name, f.pose});
    truth.frames.push_back(std::move(f));
  }
  // Every joint parameter of the ladder, drawn at typical sizes times --perturbation: offsets
  // 0.1 deg, lengths 0.5 mm, angles 0.05 deg, stiffness log-uniform in [2000, 20000] Nm/rad.
  std::vector<GroupSelection> selections;
  for (const LadderRung& r : ResolveIdentifyLadder(config, truth)) {
    for (const GroupSelection& g : r.add) {
      if (g.group != TreeGroup::kBase && g.group != TreeGroup::kFrames) selections.push_back(g);
    }
  }
  const std::vector<TreeParameter> params = TreeParameters(truth, selections, {});
  Eigen::VectorXd x(params.size());
  std::uniform_real_distribution<double> log_k(std::log(2000.0), std::log(20000.0));
  for (std::size_t k = 0; k < params.size(); ++k) {
    const TreeParameter& p = params[k];
    if (p.group == TreeGroup::kCompliance) {
      x[k] = 1.0 / std::exp(log_k(rng));
      if (p.unit == "m/N") x[k] *= 1e-3;
    } else if (p.group == TreeGroup::kJointOffsets) {
      x[k] = o.perturbation * (p.unit == "m" ? 0.5e-3 : 0.1 * kDeg) * normal(rng);
    } else {
      x[k] = o.perturbation * (p.unit == "m" ? 0.5e-3 : 0.05 * kDeg) * normal(rng);
    }
    sidecar.parameters[p.name] = x[k];
    if (p.group == TreeGroup::kDh || p.group == TreeGroup::kOrigins) {
      sidecar.geometry[tree.joints()[p.joint].name] = TreeGroupName(p.group);
    }
  }
  TreeSimulationSettings sim;
  sim.samples = o.samples;
  sim.seed = o.seed;
  sim.sigma_t = o.noise_mm * 1e-3;
  sim.sigma_rot = o.noise_deg * kDeg;
  sim.occlusion = o.occlusion;
  sim.effort_sigma = config.torques == TorqueSource::kMeasured ? o.effort_sigma : -1.0;
  const std::vector<TreeSample> samples = SimulateTreeSamples(truth, params, x, sim);
  std::vector<bool> effort_logged(tree.NumVariables(), sim.effort_sigma >= 0.0);

  fs::create_directories(out);
  WriteLogAtomically(out / "log.csv", tree, frames, samples, effort_logged, {}, {});
  WriteTruthSidecar((out / "truth.json").string(), sidecar);
  YAML::Node node = LoadYamlDocument(config.path);
  node["urdf"] = fs::absolute(config.urdf_path).lexically_normal().string();
  node["log"] = "log.csv";
  node["truth"] = "truth.json";
  YAML::Emitter emit;
  emit << node;
  WriteFileAtomically(out / "identify.yaml",
                      "# Written by twinbench synth-log from " + config.path + " (robot '" + robot +
                          "', seed " + std::to_string(o.seed) + ")\n" + emit.c_str() + "\n");
  std::printf(
      "twinbench synth-log %s -> %s: %d samples of '%s', %zu perturbed parameters, noise "
      "%.3g mm / %.3g deg, occlusion %.2f; %.2f s\n",
      config.path.c_str(), out.string().c_str(), o.samples, robot.c_str(), params.size(),
      o.noise_mm, o.noise_deg, o.occlusion, Seconds(t0));
  return 0;
}

}  // namespace twinbench
