#include "tools/engine/campaign_poses.hpp"

#include <chrono>
#include <cmath>

#include "core/identification/pose_design.hpp"
#include "core/kinematics/ik.hpp"
#include "sim/random_streams.hpp"
#include "sim/stereo_renderer.hpp"

namespace twinbench {
namespace {

// The campaign poses recover fits (all but the held-out ones), by index.
std::vector<int> FittedPoses(const Scenario& scenario) {
  std::vector<int> fitted;
  for (int i = 0; i < scenario.verification.poses; ++i) {
    if (!scenario.identification.HeldOut(i)) fitted.push_back(i);
  }
  return fitted;
}

// The design's weights: each chosen parameter's tolerance in its report unit (percent for
// a stiffness), 0 for the TCP frame (never judged).
std::vector<double> DesignTolerances(const IdentificationConfig& ic) {
  std::vector<double> out;
  for (const ParameterId& id : ChosenParameters(ic.settings.choice)) {
    out.push_back(id.group == ParameterGroup::kTcp
                      ? 0.0
                      : ParameterTolerance(id, ic.rules.tolerances, 100.0));
  }
  return out;
}

struct Candidates {
  std::vector<IdentificationSample> samples;
  std::vector<DesignedPose> poses;
  int unreachable = 0;
};

// Each candidate on its own streams: its pose (up to 20 draws until the IK reaches one), its
// payload, its hold on the design's twin.
Candidates DrawCandidates(const Scenario& scenario, Twin& twin) {
  const VerificationConfig& vc = scenario.verification;
  const RobotKinematics& nominal = twin.nominal();
  const FieldOfView fov = FieldOfViewOf(StereoIntrinsicsOf(twin.model()));
  Candidates out;
  for (int c = 0; c < vc.design_candidates; ++c) {
    std::mt19937 rng =
        StreamRng(scenario.seed, RandomStream::kDesignCandidate, static_cast<unsigned>(c));
    DesignedPose d;
    d.candidate = c;
    d.stream = kDesignIkStreamOffset + static_cast<unsigned>(c);
    if (vc.payload.any()) {
      std::mt19937 load_rng =
          StreamRng(scenario.seed, RandomStream::kDesignPayload, static_cast<unsigned>(c));
      d.payload = std::uniform_real_distribution<double>(vc.payload[0], vc.payload[1])(load_rng);
    }
    std::optional<RobotConfiguration> q;
    for (int attempt = 0; attempt < 20 && !q; ++attempt) {
      d.pose = RandomPose(scenario, nominal, fov, rng);
      try {
        q = CommandedForPose(scenario, d.pose, d.stream, nominal);
      } catch (const std::runtime_error&) {
        ++out.unreachable;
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
    out.samples.push_back(s);
    out.poses.push_back(d);
  }
  return out;
}

}  // namespace

FieldOfView FieldOfViewOf(const CameraIntrinsics& k) {
  constexpr double kDeg = M_PI / 180.0;
  auto tenths = [](double rad) { return std::round(rad / kDeg * 10.0) / 10.0; };
  return {tenths(std::atan(0.5 * k.width / k.fx)) * kDeg,
          tenths(std::atan(0.5 * k.height / k.fy)) * kDeg};
}

PoseConfig RandomPose(const Scenario& s, const RobotKinematics& nominal, const FieldOfView& fov,
                      std::mt19937& rng) {
  const VerificationConfig& o = s.verification;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Isometry3d base = *s.poses[0].T_sensor_tcp;
  PoseConfig p;
  p.head = s.poses[0].head;
  if (o.head_range.any()) {  // drawn only then, so that fixed-head campaigns keep their poses
    for (int k = 0; k < 2; ++k) p.head[k] += o.head_range[k] * (2 * u(rng) - 1);
    p.head = p.head.cwiseMax(nominal.head_lower).cwiseMin(nominal.head_upper);
  }
  const double z = o.z_min + (o.z_max - o.z_min) * u(rng);
  const double xmax = std::max(0.0, z * std::tan(fov.half_x) - o.hand_margin);
  const double ymax = std::max(0.0, z * std::tan(fov.half_y) - o.hand_margin);
  Eigen::Isometry3d T = base;
  // y drawn before x: the order gcc evaluated the constructor's arguments in when this was
  // one call, in which every campaign so far was drawn (core/math/draws.hpp).
  const double uy = u(rng);
  const double ux = u(rng);
  T.translation() = Eigen::Vector3d(xmax * (2 * ux - 1), ymax * (2 * uy - 1), z);
  const double a = o.angle_min + (o.angle_max - o.angle_min) * u(rng);
  T.linear() = base.linear() * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T_sensor_tcp = T;
  p.ik_preferred = RandomArmConfiguration(nominal, rng);
  return p;
}

double RandomPayload(const Scenario& s, int pose) {
  const VerificationConfig& vc = s.verification;
  if (!vc.payload.any()) return 0.0;
  std::mt19937 rng = StreamRng(s.seed, RandomStream::kPayload, static_cast<unsigned>(pose));
  return std::uniform_real_distribution<double>(vc.payload[0], vc.payload[1])(rng);
}

std::map<int, DesignedPose> DesignCampaignPoses(const Scenario& scenario,
                                                PoseDesignReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const VerificationConfig& vc = scenario.verification;
  const IdentificationConfig& ic = scenario.identification;
  const std::vector<int> fitted = FittedPoses(scenario);
  if (vc.design_candidates < static_cast<int>(fitted.size())) {
    throw ScenarioError(scenario.path + ": verification.pose_design.candidates: " +
                        std::to_string(vc.design_candidates) + " candidates for " +
                        std::to_string(fitted.size()) + " fitted poses (expected at least " +
                        std::to_string(fitted.size()) + ")");
  }
  Twin twin = MakeTwin(scenario);
  const Candidates c = DrawCandidates(scenario, twin);
  if (c.samples.size() < fitted.size()) {
    throw std::runtime_error("pose design: only " + std::to_string(c.samples.size()) + " of " +
                             std::to_string(vc.design_candidates) +
                             " candidates reachable, fewer than the " +
                             std::to_string(fitted.size()) + " poses to design");
  }
  PoseDesignSettings ds;
  ds.choice = ic.settings.choice;
  ds.sigma << vc.design_sigma_t, vc.design_sigma_rot;
  ds.tolerance = DesignTolerances(ic);
  const PoseDesign design = DesignPoses(twin.nominal(), scenario.stiffness.k_nominal, c.samples,
                                        static_cast<int>(fitted.size()), ds);
  std::map<int, DesignedPose> out;
  for (std::size_t k = 0; k < fitted.size(); ++k) out[fitted[k]] = c.poses[design.chosen[k]];

  PoseDesignReport& r = *report;
  r = PoseDesignReport{};
  r.candidates = vc.design_candidates;
  r.reachable = static_cast<int>(c.samples.size());
  r.unreachable_draws = c.unreachable;
  r.fitted_poses = fitted;
  for (const auto& [i, d] : out) r.chosen_candidates.push_back(d.candidate);
  r.sigma_t = vc.design_sigma_t;
  r.sigma_rot = vc.design_sigma_rot;
  r.criterion_random = design.criterion_first;
  r.criterion_designed = design.criterion_design;
  for (std::size_t k = 0; k < design.parameters.size(); ++k) {
    r.parameters.push_back({design.parameters[k], ds.tolerance[k],
                            static_cast<bool>(design.in_criterion[k]), design.se_first[k],
                            design.se_design[k], design.se_all[k]});
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace twinbench
