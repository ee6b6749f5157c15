// twinbench tracker-calib and tracker-errors (Ch. 5 on the twin): calibrating the tracker
// targets to hand and head (Sec. 5.2.4, Tables 5.1-5.2) and identifying the TCP error with
// the tracker (Sec. 5.3, Eq. 5.45-5.46, Table 5.3), each beside the twin's truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "core/kinematics/ik.hpp"
#include "sim/target_calibration.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"
#include "tools/tracker_run.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::filesystem::path OutDir(const std::string& given, const std::string& scenario,
                             const char* verb) {
  const std::filesystem::path out = OutputDir(given, scenario, verb);
  std::filesystem::create_directories(out);
  return out;
}

// Mean and sample standard deviation.
struct Stats {
  double mean = 0.0, std = 0.0, max = 0.0;
};
Stats StatsOf(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  for (const double x : v) s.mean += x / v.size();
  for (const double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / (v.size() - 1)) : 0.0;
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

// The robot positions in the room of Table 5.3: torso angle and where the robot stands.
struct RobotPosition {
  double torso_deg;
  Eigen::Vector2d xy;  ///< m, the robot's world origin in the room
};
constexpr int kPositions = 5;
const RobotPosition kTable53Positions[kPositions] = {{0.0, {0.0, 0.0}},
                                                     {90.0, {0.0, 0.0}},
                                                     {90.0, {0.4, 0.3}},
                                                     {-90.0, {0.0, 0.0}},
                                                     {90.0, {-0.3, -0.4}}};

Eigen::Isometry3d Placement(const Eigen::Vector2d& xy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
  return T;
}

nlohmann::json CalibrationJson(const TargetCalibration& c) {
  nlohmann::json j;
  j["ok"] = c.ok;
  if (!c.ok) j["failure"] = c.failure;
  if (c.ok) {
    j["T_target_joint_estimated"] = PoseJson(c.frame.mounting.T_target_joint);
    j["T_target_joint_true"] = PoseJson(c.T_target_joint_true);
    j["error"] = ErrorJson(c.error);
    j["axes_angle_deg"] = c.frame.axes_angle / kDeg;
    j["cor_rms_residual_mm"] = c.frame.cor.rmse * 1e3;
  }
  return j;
}

// Table 5.1 / 5.2: the spread of the estimates of T_joint_target. t: the sample standard
// deviation of the translations about their mean (mm); roll / pitch / yaw: of the rotation
// vector of R_mean^-1 R_i, about the mean frame's x / y / z (small angles, so this is what
// a roll-pitch-yaw spread means; RPY angles themselves are singular at the hand's 90 deg
// pitch). Beside it the estimates' errors against the true mounting.
void PrintDeviationTable(const char* title, const std::vector<TargetCalibration>& cs,
                         const double thesis[4]) {
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& c : cs) poses.push_back(c.frame.mounting.T_target_joint.inverse());
  const Eigen::Isometry3d mean = AveragePoses(poses);
  double sum_t = 0.0;
  Eigen::Vector3d sum_r = Eigen::Vector3d::Zero();
  std::vector<double> et, eth;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    sum_t += (poses[i].translation() - mean.translation()).squaredNorm();
    sum_r += RotationLog(mean.linear().transpose() * poses[i].linear()).cwiseAbs2();
    et.push_back(cs[i].error.e_t);
    eth.push_back(cs[i].error.e_theta);
  }
  const double dof = cs.size() > 1 ? static_cast<double>(cs.size() - 1) : 1.0;
  const Eigen::Vector3d std_r = (sum_r / dof).cwiseSqrt();
  std::printf("\n%s (%zu estimates of T_joint_target):\n", title, cs.size());
  std::printf("  %-26s %9s %9s %9s %9s\n", "", "t (mm)", "roll deg", "pitch deg", "yaw deg");
  std::printf("  %-26s %9.3f %9.3f %9.3f %9.3f\n", "std, twin", std::sqrt(sum_t / dof) * 1e3,
              std_r.x() / kDeg, std_r.y() / kDeg, std_r.z() / kDeg);
  std::printf("  %-26s %9.2f %9.3f %9.3f %9.3f\n", "std, thesis", thesis[0] * 10, thesis[1],
              thesis[2], thesis[3]);
  const Stats s_et = StatsOf(et), s_eth = StatsOf(eth);
  std::printf(
      "  error vs the true mounting: |e_t| mean %.3f max %.3f mm, e_theta mean %.3f max "
      "%.3f deg\n",
      s_et.mean * 1e3, s_et.max * 1e3, s_eth.mean / kDeg, s_eth.max / kDeg);
  const PoseError e_mean = ComputePoseError(mean.inverse(), cs[0].T_target_joint_true);
  std::printf("  mean estimate vs the true mounting: %.3f mm, %.3f deg\n", e_mean.e_t * 1e3,
              e_mean.e_theta / kDeg);
}

}  // namespace

int RunTrackerCalib(const TrackerCalibOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::filesystem::path out = OutDir(o.out_dir, o.scenario, "tracker_calib");
  std::printf("twinbench tracker-calib %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  std::printf("tracker: noise %.2f mm / %.2f deg per frame, cameras",
              scenario.tracker.translation_sigma * 1e3, scenario.tracker.rotation_sigma / kDeg);
  for (int c = 0; c < kTrackerCameras; ++c) {
    if (scenario.tracker.camera_enabled[c]) std::printf(" c%d", c + 1);
  }
  std::printf("\n");
  const auto t0 = std::chrono::steady_clock::now();
  TrackerRun run(scenario, RandomStream::kTrackerCalibration, o.configs, o.torso_positions,
                 o.frames_per_pose);
  const Calibrations& cal = run.cal;
  PrintCalibrationLog(cal);
  const double table51[4] = {0.119, 0.63, 0.34, 0.98};
  const double table52[4] = {0.31, 0.623, 0.579, 1.22};
  PrintDeviationTable("Table 5.1, hand mounting frame over arm configurations", cal.hand, table51);
  PrintDeviationTable("Table 5.2, head mounting frame over torso positions", cal.head, table52);
  nlohmann::json j;
  j["scenario"] = scenario.path;
  j["hand"] = nlohmann::json::array();
  for (const auto& c : cal.hand) j["hand"].push_back(CalibrationJson(c));
  j["head"] = nlohmann::json::array();
  for (std::size_t i = 0; i < cal.head.size(); ++i) {
    nlohmann::json h = CalibrationJson(cal.head[i]);
    h["torso_deg"] = cal.head_torso_deg[i];
    j["head"].push_back(h);
  }
  j["hand_rejected_references"] = cal.hand_rejected;
  j["T_handtarget_tcp_mean"] = PoseJson(cal.T_handtarget_tcp);
  j["T_headtarget_J_mean"] = PoseJson(cal.T_headtarget_J);
  WriteJson((out / "tracker_calib.json").string(), j);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\n%ld tracker frames, %.1f s; results in %s\n", run.frame, s,
              (out / "tracker_calib.json").string().c_str());
  return 0;
}

namespace {

// Random poses near the scenario's first one (the same joint angles at every position).
std::vector<RobotConfiguration> PosesNearTheFirst(const Scenario& scenario, Twin& twin, int count,
                                                  std::mt19937& rng) {
  const RobotConfiguration base = CommandedConfiguration(scenario, 0, twin.nominal());
  const Eigen::Isometry3d T_sensor_tcp0 = ComputeFrames(twin.nominal(), base).T_sensor_tcp;
  std::vector<RobotConfiguration> poses;
  int unreachable = 0;
  std::uniform_real_distribution<double> pan(-20 * kDeg, 20 * kDeg), tilt(15 * kDeg, 35 * kDeg);
  while (static_cast<int>(poses.size()) < count && unreachable < 50 * count) {
    RobotConfiguration b = base;
    // Tilt drawn before pan (core/math/draws.hpp: the order every log so far was made in).
    const double head_tilt = tilt(rng);
    const double head_pan = pan(rng);
    b.head = Eigen::Vector2d(head_pan, head_tilt);
    const auto c = RandomConfigurationNear(twin.nominal(), b, T_sensor_tcp0, 0.08, 25 * kDeg, rng);
    if (c) {
      poses.push_back(*c);
    } else {
      ++unreachable;
    }
  }
  std::printf("%zu random poses (%d unreachable draws)\n", poses.size(), unreachable);
  return poses;
}

// One robot position of Table 5.3: every pose measured by the tracker beside the truth; its
// table lines, its CSV rows appended, its JSON. `seen` and `worst_vs_truth` accumulate.
nlohmann::json MeasurePosition(int p, TrackerRun& run, const std::vector<RobotConfiguration>& poses,
                               const Scenario& scenario, int frames_per_pose,
                               std::vector<std::vector<double>>& rows, int* seen,
                               double* worst_vs_truth) {
  const double thesis_max_et[kPositions] = {8.6, 7.9, 7.9, 10.4, 8.2};
  const RobotPosition& pos = kTable53Positions[p];
  run.tracker.SetRobotPlacement(Placement(pos.xy));
  std::vector<double> tr_et, tr_eth, true_et, true_eth, vs_et, vs_eth;
  int unseen = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RobotConfiguration c = poses[i];
    c.torso_yaw = pos.torso_deg * kDeg;
    const TrackerErrorSample s =
        IdentifyTcpError(run.twin, run.tracker, c, run.cal.T_headtarget_J, run.cal.T_handtarget_tcp,
                         frames_per_pose, run.rng, &run.frame);
    if (!s.ok) {
      ++unseen;
      continue;
    }
    tr_et.push_back(s.tracker_error.e_t);
    tr_eth.push_back(s.tracker_error.e_theta);
    true_et.push_back(s.true_error.e_t);
    true_eth.push_back(s.true_error.e_theta);
    vs_et.push_back(s.tracker_vs_truth.e_t);
    vs_eth.push_back(s.tracker_vs_truth.e_theta);
    rows.push_back({double(p + 1), pos.torso_deg, double(i), s.tracker_error.e_t * 1e3,
                    s.tracker_error.e_theta / kDeg, s.true_error.e_t * 1e3,
                    s.true_error.e_theta / kDeg, s.tracker_vs_truth.e_t * 1e3,
                    s.tracker_vs_truth.e_theta / kDeg, double(s.head_cameras),
                    double(s.hand_cameras)});
  }
  *seen += static_cast<int>(tr_et.size());
  char name[48];
  std::snprintf(name, sizeof(name), "%d: torso %+.0f deg", p + 1, pos.torso_deg);
  auto line = [&](const char* what, const std::vector<double>& et, const std::vector<double>& eth) {
    const Stats a = StatsOf(et), b = StatsOf(eth);
    std::printf("  %-22s %-12s %8.2f %8.2f %8.2f %8.3f %8.3f %8.3f\n", name, what, a.max * 1e3,
                a.mean * 1e3, a.std * 1e3, b.max / kDeg, b.mean / kDeg, b.std / kDeg);
    name[0] = '\0';
  };
  line("tracker", tr_et, tr_eth);
  line("true", true_et, true_eth);
  line("trk vs true", vs_et, vs_eth);
  const Stats v = StatsOf(vs_et);
  *worst_vs_truth = std::max(*worst_vs_truth, v.max);
  std::printf("  %-22s %zu poses seen, %d not seen by >= %d cameras; thesis max e_t %.1f mm\n", "",
              tr_et.size(), unseen, scenario.tracker.min_cameras, thesis_max_et[p]);
  nlohmann::json jp;
  jp["torso_deg"] = pos.torso_deg;
  jp["placement_xy_m"] = {pos.xy.x(), pos.xy.y()};
  jp["poses_seen"] = tr_et.size();
  jp["poses_unseen"] = unseen;
  jp["tracker_max_e_t_mm"] = StatsOf(tr_et).max * 1e3;
  jp["true_max_e_t_mm"] = StatsOf(true_et).max * 1e3;
  jp["tracker_vs_true_max_e_t_mm"] = v.max * 1e3;
  jp["tracker_vs_true_max_e_theta_deg"] = StatsOf(vs_eth).max / kDeg;
  return jp;
}

}  // namespace

int RunTrackerErrors(const TrackerErrorsOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::filesystem::path out = OutDir(o.out_dir, o.scenario, "tracker_errors");
  std::printf("twinbench tracker-errors %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  TrackerRun run(scenario, RandomStream::kTrackerErrorsCalibration, o.configs, o.torso_positions,
                 o.frames_per_pose);
  const Calibrations& cal = run.cal;
  PrintCalibrationLog(cal);
  const PoseError hand_err =
      ComputePoseError(cal.T_handtarget_tcp, cal.hand[0].T_target_joint_true);
  const PoseError head_err = ComputePoseError(cal.T_headtarget_J, cal.head[0].T_target_joint_true);
  std::printf(
      "\ncalibration used (means): hand %.3f mm / %.3f deg, head %.3f mm / %.3f deg "
      "from the true mountings\n",
      hand_err.e_t * 1e3, hand_err.e_theta / kDeg, head_err.e_t * 1e3, head_err.e_theta / kDeg);
  const std::vector<RobotConfiguration> poses =
      PosesNearTheFirst(scenario, run.twin, o.poses, run.rng);
  std::vector<std::vector<double>> rows;
  nlohmann::json j;
  j["scenario"] = scenario.path;
  j["positions"] = nlohmann::json::array();
  std::printf(
      "\nTable 5.3 on the twin: tracker-based error (TCP_art vs TCP_fk), the true error "
      "(TCP_true vs TCP_fk), and the tracker's TCP vs the true TCP\n");
  std::printf("  %-22s %-12s %8s %8s %8s %8s %8s %8s\n", "position", "", "max e_t", "mean e_t",
              "std e_t", "max e_th", "mean e_th", "std e_th");
  double worst_vs_truth = 0.0;
  int seen_total = 0;
  for (int p = 0; p < kPositions; ++p) {
    j["positions"].push_back(MeasurePosition(p, run, poses, scenario, o.frames_per_pose, rows,
                                             &seen_total, &worst_vs_truth));
    // Written after each position, so that an interrupted run keeps what it measured.
    WriteCsv((out / "tracker_errors.csv").string(),
             {"position", "torso_deg", "pose", "tracker_e_t_mm", "tracker_e_theta_deg",
              "true_e_t_mm", "true_e_theta_deg", "tracker_vs_true_e_t_mm",
              "tracker_vs_true_e_theta_deg", "head_cameras", "hand_cameras"},
             rows);
    WriteJson((out / "tracker_errors.json").string(), j);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nworst tracker TCP vs true TCP over %d seen poses: %.3f mm (target <= 1.5 mm)\n",
              seen_total, worst_vs_truth * 1e3);
  std::printf("%ld tracker frames, %.1f s; results in %s\n", run.frame, s, out.string().c_str());
  return 0;
}

}  // namespace twinbench
