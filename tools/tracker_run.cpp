// The tracker's target calibrations shared by the tracker verbs and the campaign.
#include "tools/tracker_run.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {

namespace {
constexpr double kDeg = M_PI / 180.0;

template <typename... Args>
std::string Format(const char* format, Args... args) {
  char line[256];
  std::snprintf(line, sizeof line, format, args...);
  return line;
}

// The hand grids: reference configurations until `configs` calibrations succeed.
void CalibrateHand(Twin& twin, TrackerSim& tracker, const RobotConfiguration& base, int configs,
                   const TargetCalibrationSettings& settings, std::mt19937& rng, long* frame,
                   Calibrations& out) {
  out.log.push_back(
      Format("hand target (%d x %d grid: z over %.0f deg, x over %.0f deg; %d frames per pose):",
             settings.z_count, settings.inner_count, settings.hand_z_range / kDeg,
             settings.hand_x_range / kDeg, settings.frames_per_pose));
  out.log.push_back(Format("  %-3s %9s %9s %9s %9s   %s", "#", "|e_t| mm", "e_th deg", "axes deg",
                           "CoR rms", "reference TCP in the world (m)"));
  for (int attempt = 0; static_cast<int>(out.hand.size()) < configs && attempt < 40 * configs;
       ++attempt) {
    const std::optional<RobotConfiguration> ref =
        HandCalibrationReference(twin.nominal(), tracker, base, attempt == 0 ? 0.0 : 0.1,
                                 attempt == 0 ? 0.0 : 20 * kDeg, rng);
    if (!ref) {
      ++out.hand_rejected;
      ++out.hand_references_unreachable;
      continue;
    }
    TargetCalibration c = CalibrateHandTarget(twin, tracker, *ref, settings, rng, frame);
    if (!c.ok) {
      ++out.hand_rejected;
      out.log.push_back("      rejected: " + c.failure);
      out.hand_failures.push_back(std::move(c));
      continue;
    }
    const Eigen::Vector3d p = ComputeFrames(twin.nominal(), *ref).T_world_tcp.translation();
    out.log.push_back(Format("  %-3zu %9.3f %9.3f %9.2f %9.3f   (%.3f, %.3f, %.3f)",
                             out.hand.size() + 1, c.error.e_t * 1e3, c.error.e_theta / kDeg,
                             c.frame.axes_angle / kDeg, c.frame.cor.rmse * 1e3, p.x(), p.y(),
                             p.z()));
    out.hand.push_back(std::move(c));
    out.hand_references.push_back(*ref);
  }
}

// The head grids: torso angles tried in turn until `torso_positions` calibrations succeed.
// The working cameras stand in front of and to the right of the robot, so turning it left
// hides the head target when the head pans left too.
void CalibrateHead(Twin& twin, TrackerSim& tracker, const RobotConfiguration& base,
                   int torso_positions, const TargetCalibrationSettings& settings,
                   std::mt19937& rng, long* frame, Calibrations& out) {
  out.log.push_back(Format("head target (%d x %d grid: pan over %.0f deg, tilt %.0f..%.0f deg):",
                           settings.z_count, settings.inner_count, settings.head_pan_range / kDeg,
                           settings.head_tilt_min / kDeg, settings.head_tilt_max / kDeg));
  const double torso_angles[] = {0.0,   -45.0, -30.0, -15.0, 15.0, 30.0,
                                 -60.0, 45.0,  -90.0, 60.0,  90.0, 180.0};
  for (std::size_t k = 0;
       k < std::size(torso_angles) && static_cast<int>(out.head.size()) < torso_positions; ++k) {
    RobotConfiguration ref = base;
    ref.torso_yaw = torso_angles[k] * kDeg;
    ref.arm = ParkedArm();
    TargetCalibration c = CalibrateHeadTarget(twin, tracker, ref, settings, rng, frame);
    if (!c.ok) {
      out.log.push_back(
          Format("  torso %6.1f deg: rejected: %s", torso_angles[k], c.failure.c_str()));
      out.head_failures.push_back(std::move(c));
      out.head_failed_torso_deg.push_back(torso_angles[k]);
      continue;
    }
    out.log.push_back(Format("  torso %6.1f deg: |e_t| %.3f mm, e_theta %.3f deg, axes %.2f deg",
                             torso_angles[k], c.error.e_t * 1e3, c.error.e_theta / kDeg,
                             c.frame.axes_angle / kDeg));
    out.head.push_back(std::move(c));
    out.head_torso_deg.push_back(torso_angles[k]);
  }
}

// "31 not seen by enough cameras, 7 unreachable" for a list of failed calibrations.
std::string FailureCounts(const std::vector<TargetCalibration>& failures, int unreachable_refs) {
  std::map<CalibrationFailure, int> n;
  for (const auto& c : failures) ++n[c.failure_kind];
  std::string out;
  auto add = [&](int count, const char* what) {
    if (count > 0) out += (out.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(unreachable_refs, "with no IK solution for the reference");
  add(n[CalibrationFailure::kNotSeen], "where the target was not seen by enough cameras");
  add(n[CalibrationFailure::kUnreachable], "with a grid pose the arm cannot reach");
  add(n[CalibrationFailure::kFit], "whose frame fit failed");
  return out;
}

}  // namespace

Calibrations CalibrateBoth(Twin& twin, TrackerSim& tracker, const Scenario& scenario, int configs,
                           int torso_positions, const TargetCalibrationSettings& settings,
                           std::mt19937& rng, long* frame) {
  Calibrations out;
  const RobotConfiguration base = CommandedConfiguration(scenario, 0, twin.nominal());
  CalibrateHand(twin, tracker, base, configs, settings, rng, frame, out);
  CalibrateHead(twin, tracker, base, torso_positions, settings, rng, frame, out);
  if (out.hand.empty())
    throw std::runtime_error("tracker calibration: no hand calibration succeeded (" +
                             FailureCounts(out.hand_failures, out.hand_references_unreachable) +
                             ")");
  if (out.head.empty())
    throw std::runtime_error("tracker calibration: no head calibration succeeded (" +
                             FailureCounts(out.head_failures, 0) + ")");
  std::vector<Eigen::Isometry3d> hand, head;
  for (const auto& c : out.hand) hand.push_back(c.frame.mounting.T_target_joint);
  for (const auto& c : out.head) head.push_back(c.frame.mounting.T_target_joint);
  out.T_handtarget_tcp = AveragePoses(hand);
  out.T_headtarget_J = AveragePoses(head);
  return out;
}

void PrintCalibrationLog(const Calibrations& cal) {
  for (const std::string& line : cal.log) {
    const bool heading = line.rfind("hand target", 0) == 0 || line.rfind("head target", 0) == 0;
    std::printf("%s%s\n", heading ? "\n" : "", line.c_str());
  }
}

std::vector<std::string> CalibrationSummary(const Calibrations& cal) {
  const int hand_tried = static_cast<int>(cal.hand.size()) + cal.hand_rejected;
  const int head_tried = static_cast<int>(cal.head.size() + cal.head_failures.size());
  std::string hand = "hand target: " + std::to_string(cal.hand.size()) + " calibration" +
                     (cal.hand.size() == 1 ? "" : "s") + " from " + std::to_string(hand_tried) +
                     (hand_tried == 1 ? " reference pose" : " reference poses");
  if (cal.hand_rejected > 0) {
    hand += "; not usable: " + FailureCounts(cal.hand_failures, cal.hand_references_unreachable);
  }
  std::string head = "head target: " + std::to_string(cal.head.size()) + " calibration" +
                     (cal.head.size() == 1 ? "" : "s") + " from " + std::to_string(head_tried) +
                     (head_tried == 1 ? " torso angle" : " torso angles");
  if (!cal.head_failures.empty()) head += "; not usable: " + FailureCounts(cal.head_failures, 0);
  return {hand, head};
}

}  // namespace twinbench
