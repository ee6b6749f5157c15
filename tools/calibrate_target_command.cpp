// twinbench calibrate-target and target-log: the tracker target calibration of Sec. 5.2
// (core/calibration) on a recording, and the twin's recordings with their truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/calibration/frame_estimation.hpp"
#include "core/calibration/hinge.hpp"
#include "core/math/pose.hpp"
#include "sim/scenario.hpp"
#include "tools/calibration_log.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/file_commands.hpp"
#include "tools/outputs.hpp"
#include "tools/tracker_run.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// PoseJson's {matrix: 16 numbers, row-major, ...}.
Eigen::Isometry3d PoseFrom(const JsonIn& j) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const std::vector<JsonIn> m = j.At("matrix").Array(16);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[4 * r + c].Number();
  }
  return T;
}

// The log's rows as Alg. 6's grid: the outer joint's distinct angles (N), the inner's (M),
// every pair once.
SphereJointGrid GridOf(const CalibrationLog& log, const std::string& path, InnerAxis inner) {
  SphereJointGrid g;
  g.inner_axis = inner;
  auto distinct = [&](int k) {
    std::vector<double> v;
    for (const auto& a : log.angles) v.push_back(a[k]);
    std::sort(v.begin(), v.end());
    v.erase(
        std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
        v.end());
    return v;
  };
  g.z_angles = distinct(0);
  g.inner_angles = distinct(1);
  const std::size_t n = g.z_angles.size(), m = g.inner_angles.size();
  if (n < 3 || m < 3) {
    throw InputError(path + ": " + std::to_string(n) + " angles of " + log.joints[0] + " and " +
                     std::to_string(m) + " of " + log.joints[1] +
                     ": Alg. 6 needs at least 3 of each (a circle per angle)");
  }
  if (log.T_art_target.size() != n * m) {
    throw InputError(path + ": " + std::to_string(log.T_art_target.size()) + " rows, but " +
                     std::to_string(n) + " x " + std::to_string(m) +
                     " distinct angles make a grid of " + std::to_string(n * m) + " poses");
  }
  g.T_art_target.assign(n * m, Eigen::Isometry3d::Identity());
  std::vector<int> seen(n * m, 0);
  auto index = [](const std::vector<double>& v, double a) {
    return static_cast<std::size_t>(
        std::find_if(v.begin(), v.end(), [&](double b) { return std::abs(a - b) < 1e-9; }) -
        v.begin());
  };
  for (std::size_t r = 0; r < log.T_art_target.size(); ++r) {
    const std::size_t i = index(g.z_angles, log.angles[r][0]);
    const std::size_t j = index(g.inner_angles, log.angles[r][1]);
    if (seen[i * m + j]++) {
      throw InputError(path + ": line " + std::to_string(log.lines[r]) + ": the pose (" +
                       std::to_string(log.angles[r][0]) + ", " + std::to_string(log.angles[r][1]) +
                       ") is in the log twice");
    }
    g.T_art_target[i * m + j] = log.T_art_target[r];
  }
  return g;
}

// The angle of each circle's axis to their mean (rad): the spread over the circles.
nlohmann::json CirclesJson(const std::vector<AxisFitResult>& circles, const Eigen::Vector3d& mean,
                           double* rms) {
  nlohmann::json out = nlohmann::json::array();
  double sum = 0.0;
  for (const AxisFitResult& c : circles) {
    const double angle =
        std::acos(std::clamp(c.axis.normalized().dot(mean.normalized()), -1.0, 1.0));
    sum += angle * angle;
    out.push_back({{"axis", {c.axis.x(), c.axis.y(), c.axis.z()}},
                   {"angle_to_mean_deg", angle / kDeg},
                   {"radius_m", c.radius},
                   {"planar_rms_m", c.planar_rms},
                   {"radial_rms_m", c.radial_rms},
                   {"swept_deg", c.swept_angle / kDeg},
                   {"converged", c.converged}});
  }
  *rms = circles.empty() ? 0.0 : std::sqrt(sum / circles.size());
  return out;
}

// One joint turning: its axis and the target's circle (core/calibration/hinge).
int CalibrateHinge(const CalibrateTargetOptions& o, const CalibrationLog& log) {
  std::vector<double> angles;
  for (const auto& a : log.angles) angles.push_back(a[0]);
  HingeResult h;
  try {
    h = FitHinge(log.T_art_target, angles);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.log + ": " + e.what());
  }
  std::printf(
      "twinbench calibrate-target %s (%s): %zu poses while %s turns %.1f deg\naxis of rotation "
      "%.6f %.6f %.6f (the poses' motion axes spread %.4f deg); circle centre %.6f %.6f %.6f m, "
      "radius %.2f mm (radial RMS %.4f mm, along the axis %.4f mm); measured against commanded "
      "turn RMS %.4f deg\n",
      o.log.c_str(), o.frame.c_str(), log.T_art_target.size(), o.joints[0].c_str(), h.swept / kDeg,
      h.axis.x(), h.axis.y(), h.axis.z(), h.axis_spread / kDeg, h.p_art_centre.x(),
      h.p_art_centre.y(), h.p_art_centre.z(), h.radius * 1e3, h.radial_rms * 1e3,
      h.planar_rms * 1e3, h.angle_rms / kDeg);
  std::printf("(one joint fixes the axis, not the joint frame: the mounting needs two)\n");
  nlohmann::json j;
  j["schema"] = "twinbench.calibrate_target/1";
  j["log"] = o.log;
  j["frame"] = o.frame;
  j["joints"] = o.joints;
  j["hinge"] = {{"axis", {h.axis.x(), h.axis.y(), h.axis.z()}},
                {"p_art_centre_m", {h.p_art_centre.x(), h.p_art_centre.y(), h.p_art_centre.z()}},
                {"radius_m", h.radius},
                {"radial_rms_m", h.radial_rms},
                {"planar_rms_m", h.planar_rms},
                {"axis_spread_deg", h.axis_spread / kDeg},
                {"angle_rms_deg", h.angle_rms / kDeg},
                {"swept_deg", h.swept / kDeg},
                {"rank", h.rank}};
  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  WriteJson((out / "calibration.json").string(), j);
  std::printf("results in %s (calibration.json)\n", out.string().c_str());
  return 0;
}

}  // namespace

int RunCalibrateTarget(const CalibrateTargetOptions& o) {
  if (o.joints.size() != 1 && o.joints.size() != 2) {
    throw InputError("--joints: expected the joint that turns, or the two (outer, inner), got " +
                     std::to_string(o.joints.size()));
  }
  if (o.inner_axis != "x" && o.inner_axis != "y") {
    throw InputError("--inner-axis " + o.inner_axis + ": expected x (a hand) or y (a head)");
  }
  const auto& methods = kCorMethods;
  FrameEstimationSettings settings =
      o.config.empty() ? FrameEstimationSettings{} : LoadCoreSettings(o.config).calibration;
  if (!o.method.empty()) {
    const CorMethod* chosen =
        std::find_if(std::begin(methods), std::end(methods),
                     [&](CorMethod m) { return o.method == CorMethodName(m); });
    if (chosen == std::end(methods)) {
      throw InputError("--method " + o.method + ": expected HSE, HSA, SFE or SFA");
    }
    settings.cor.method = *chosen;
  }
  CalibrationLog log;
  try {
    log = ReadCalibrationLog(o.log, o.frame, o.joints);
  } catch (const CalibrationLogError& e) {
    throw InputError(e.what());
  }
  if (o.joints.size() == 1) return CalibrateHinge(o, log);
  const InnerAxis inner = o.inner_axis == "x" ? InnerAxis::kX : InnerAxis::kY;
  const SphereJointGrid grid = GridOf(log, o.log, inner);
  std::printf("twinbench calibrate-target %s (%s): %zu x %zu grid of %s and %s\n", o.log.c_str(),
              o.frame.c_str(), grid.z_angles.size(), grid.inner_angles.size(), o.joints[0].c_str(),
              o.joints[1].c_str());

  nlohmann::json j;
  j["schema"] = "twinbench.calibrate_target/1";
  j["log"] = o.log;
  j["frame"] = o.frame;
  j["joints"] = o.joints;
  j["inner_axis"] = o.inner_axis;
  j["grid"] = {grid.z_angles.size(), grid.inner_angles.size()};
  // The CoR by each method (Sec. 5.2.1-5.2.2), from all the grid's poses.
  std::printf("\ncentre of rotation (tracker frame, m) from all %zu poses:\n",
              grid.T_art_target.size());
  for (CorMethod m : methods) {
    CenterOfRotationSettings s = settings.cor;
    s.method = m;
    const CenterOfRotationResult c = EstimateCenterOfRotation(grid.T_art_target, s);
    j["center_of_rotation"][CorMethodName(m)] = {
        {"p_art_m", {c.p_art_cor.x(), c.p_art_cor.y(), c.p_art_cor.z()}},
        {"rmse_m", c.rmse},
        {"converged", c.converged}};
    std::printf("  %s  %10.6f %10.6f %10.6f   residual RMS %.4f mm%s\n", CorMethodName(m),
                c.p_art_cor.x(), c.p_art_cor.y(), c.p_art_cor.z(), c.rmse * 1e3,
                c.converged ? "" : "  (not converged)");
  }
  // Alg. 6 on the chosen CoR.
  FrameEstimationResult f;
  try {
    f = EstimateJointFrame(grid, settings);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.log + ": " + e.what());
  }
  double z_spread = 0.0, inner_spread = 0.0;
  // The inner circles' axes turned back by -z about AoR_z are the ones averaged.
  std::vector<AxisFitResult> inner_back = f.inner_circles;
  for (std::size_t i = 0; i < inner_back.size(); ++i) {
    inner_back[i].axis =
        Eigen::AngleAxisd(-grid.z_angles[i], f.aor_z.normalized()) * inner_back[i].axis;
  }
  j["aor_z"] = {{"axis", {f.aor_z.x(), f.aor_z.y(), f.aor_z.z()}},
                {"circles", CirclesJson(f.z_circles, f.aor_z, &z_spread)}};
  j["aor_inner"] = {{"axis", {f.aor_inner.x(), f.aor_inner.y(), f.aor_inner.z()}},
                    {"circles", CirclesJson(inner_back, f.aor_inner, &inner_spread)}};
  j["axes_angle_deg"] = f.axes_angle / kDeg;
  j["T_art_joint"] = PoseJson(f.T_art_joint);
  j["T_target_joint"] = PoseJson(f.mounting.T_target_joint);
  j["mounting_spread"] = {{"rms_translation_m", f.mounting.rms_translation},
                          {"rms_rotation_deg", f.mounting.rms_rotation / kDeg}};
  j["converged"] = f.converged;
  j["cor_method"] = CorMethodName(settings.cor.method);
  std::printf(
      "\naxes of rotation (Sec. 5.2.3): z %.6f %.6f %.6f (%zu circles, spread %.4f deg), inner "
      "%.6f %.6f %.6f (%zu circles, spread %.4f deg), %.4f deg apart\n",
      f.aor_z.x(), f.aor_z.y(), f.aor_z.z(), f.z_circles.size(), z_spread / kDeg, f.aor_inner.x(),
      f.aor_inner.y(), f.aor_inner.z(), f.inner_circles.size(), inner_spread / kDeg,
      f.axes_angle / kDeg);
  j["aor_z"]["spread_deg"] = z_spread / kDeg;
  j["aor_inner"]["spread_deg"] = inner_spread / kDeg;
  const Eigen::Isometry3d& M = f.mounting.T_target_joint;
  const Eigen::Vector3d rpy = RpyFromRotation(M.linear()) / kDeg;
  std::printf(
      "joint frame (Alg. 6, CoR by %s): origin %.6f %.6f %.6f m\ntarget mounting T_target_joint: "
      "xyz %.6f %.6f %.6f m, rpy %.4f %.4f %.4f deg; spread over the poses %.4f mm, %.4f deg%s\n",
      CorMethodName(settings.cor.method), f.T_art_joint.translation().x(),
      f.T_art_joint.translation().y(), f.T_art_joint.translation().z(), M.translation().x(),
      M.translation().y(), M.translation().z(), rpy.x(), rpy.y(), rpy.z(),
      f.mounting.rms_translation * 1e3, f.mounting.rms_rotation / kDeg,
      f.converged ? "" : " (a fit did not converge)");
  if (!o.truth.empty()) {
    const nlohmann::json t = ParseJsonFile(o.truth);
    const JsonIn tj(t, o.truth);
    const JsonIn target = tj.At(o.frame);
    const PoseError e = ComputePoseError(PoseFrom(target.At("T_target_joint_true")), M);
    j["vs_truth"] = {{"e_t_mm", e.e_t * 1e3}, {"e_theta_deg", e.e_theta / kDeg}};
    std::printf("against the truth (%s): |e_t| %.4f mm, e_theta %.4f deg\n", o.truth.c_str(),
                e.e_t * 1e3, e.e_theta / kDeg);
  }
  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  WriteJson((out / "calibration.json").string(), j);
  std::printf("results in %s (calibration.json)\n", out.string().c_str());
  return f.converged ? 0 : 3;
}

int RunTargetLog(const TargetLogOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "target_log");
  std::filesystem::create_directories(out);
  std::printf("twinbench target-log %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  TrackerRun run(scenario, RandomStream::kTrackerCalibration, 1, 1, 10);
  nlohmann::json truth;
  truth["schema"] = "twinbench.target_truth/1";
  struct Target {
    const char* frame;
    const TargetCalibration* cal;
    std::vector<std::string> joints;
    const char* inner_axis;
  };
  for (const Target& t :
       {Target{"hand_target", &run.cal.hand.front(), {"tcp_z", "tcp_x"}, "x"},
        Target{"head_target", &run.cal.head.front(), {"head_pan", "head_tilt"}, "y"}}) {
    CalibrationLog log;
    log.joints = t.joints;
    const SphereJointGrid& g = t.cal->grid;
    for (std::size_t i = 0; i < g.z_angles.size(); ++i) {
      for (std::size_t k = 0; k < g.inner_angles.size(); ++k) {
        log.angles.push_back({g.z_angles[i], g.inner_angles[k]});
        log.T_art_target.push_back(g.T_art_target[i * g.inner_angles.size() + k]);
      }
    }
    const std::string file = (out / (std::string(t.frame) + ".csv")).string();
    WriteCalibrationLog(file, t.frame, log);
    truth[t.frame] = {{"joints", t.joints},
                      {"inner_axis", t.inner_axis},
                      {"T_target_joint_true", PoseJson(t.cal->T_target_joint_true)},
                      {"T_target_joint_twin", PoseJson(t.cal->frame.mounting.T_target_joint)},
                      {"twin_vs_truth", ErrorJson(t.cal->error)}};
    std::printf(
        "  %s: %zu x %zu grid of %s and %s -> %s; the twin's own calibration is %.4f mm, "
        "%.4f deg off the true mounting\n",
        t.frame, g.z_angles.size(), g.inner_angles.size(), t.joints[0].c_str(), t.joints[1].c_str(),
        file.c_str(), t.cal->error.e_t * 1e3, t.cal->error.e_theta / kDeg);
  }
  WriteJson((out / "truth.json").string(), truth);
  std::printf("truth in %s\n", (out / "truth.json").string().c_str());
  return 0;
}

}  // namespace twinbench
