// The tracker's target calibrations shared by the tracker verbs and the campaign.
#include "tools/tracker_run.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Calibrations CalibrateBoth(Twin& twin, TrackerSim& tracker, const Scenario& scenario, int configs,
                           int torso_positions, const TargetCalibrationSettings& settings,
                           std::mt19937& rng, long* frame) {
  Calibrations out;
  const RobotConfiguration base = CommandedConfiguration(scenario, 0, twin.nominal());
  std::printf(
      "\nhand target (%d x %d grid: z over %.0f deg, x over %.0f deg; %d frames per pose):\n",
      settings.z_count, settings.inner_count, settings.hand_z_range / kDeg,
      settings.hand_x_range / kDeg, settings.frames_per_pose);
  std::printf("  %-3s %9s %9s %9s %9s   %s\n", "#", "|e_t| mm", "e_th deg", "axes deg", "CoR rms",
              "reference TCP in the world (m)");
  for (int attempt = 0; static_cast<int>(out.hand.size()) < configs && attempt < 40 * configs;
       ++attempt) {
    const std::optional<RobotConfiguration> ref =
        HandCalibrationReference(twin.nominal(), tracker, base, attempt == 0 ? 0.0 : 0.1,
                                 attempt == 0 ? 0.0 : 20 * kDeg, rng);
    if (!ref) {
      ++out.hand_rejected;
      continue;
    }
    TargetCalibration c = CalibrateHandTarget(twin, tracker, *ref, settings, rng, frame);
    if (!c.ok) {
      ++out.hand_rejected;
      std::printf("      rejected: %s\n", c.failure.c_str());
      continue;
    }
    const Eigen::Vector3d p = ComputeFrames(twin.nominal(), *ref).T_world_tcp.translation();
    std::printf("  %-3zu %9.3f %9.3f %9.2f %9.3f   (%.3f, %.3f, %.3f)\n", out.hand.size() + 1,
                c.error.e_t * 1e3, c.error.e_theta / kDeg, c.frame.axes_angle / kDeg,
                c.frame.cor.rmse * 1e3, p.x(), p.y(), p.z());
    out.hand.push_back(std::move(c));
    out.hand_references.push_back(*ref);
  }
  std::printf("\nhead target (%d x %d grid: pan over %.0f deg, tilt %.0f..%.0f deg):\n",
              settings.z_count, settings.inner_count, settings.head_pan_range / kDeg,
              settings.head_tilt_min / kDeg, settings.head_tilt_max / kDeg);
  // Torso angles tried in turn until `torso_positions` calibrations succeed: the working
  // cameras stand in front of and to the right of the robot, so turning it left hides the
  // head target when the head pans left too.
  const double torso_angles[] = {0.0,   -45.0, -30.0, -15.0, 15.0, 30.0,
                                 -60.0, 45.0,  -90.0, 60.0,  90.0, 180.0};
  for (std::size_t k = 0;
       k < std::size(torso_angles) && static_cast<int>(out.head.size()) < torso_positions; ++k) {
    RobotConfiguration ref = base;
    ref.torso_yaw = torso_angles[k] * kDeg;
    ref.arm = ParkedArm();
    TargetCalibration c = CalibrateHeadTarget(twin, tracker, ref, settings, rng, frame);
    if (!c.ok) {
      std::printf("  torso %6.1f deg: rejected: %s\n", torso_angles[k], c.failure.c_str());
      continue;
    }
    std::printf("  torso %6.1f deg: |e_t| %.3f mm, e_theta %.3f deg, axes %.2f deg\n",
                torso_angles[k], c.error.e_t * 1e3, c.error.e_theta / kDeg,
                c.frame.axes_angle / kDeg);
    out.head.push_back(std::move(c));
    out.head_torso_deg.push_back(torso_angles[k]);
  }
  if (out.hand.empty())
    throw std::runtime_error("tracker calibration: no hand calibration succeeded");
  if (out.head.empty())
    throw std::runtime_error("tracker calibration: no head calibration succeeded");
  std::vector<Eigen::Isometry3d> hand, head;
  for (const auto& c : out.hand) hand.push_back(c.frame.mounting.T_target_joint);
  for (const auto& c : out.head) head.push_back(c.frame.mounting.T_target_joint);
  out.T_handtarget_tcp = AveragePoses(hand);
  out.T_headtarget_J = AveragePoses(head);
  return out;
}

}  // namespace twinbench
