#pragma once
// The tracker set up as the thesis's campaigns had it: the twin, its tracker and both
// targets calibrated (Sec. 5.2.4), shared by tracker-calib, tracker-errors and campaign.

#include <random>
#include <string>
#include <vector>

#include "sim/random_streams.hpp"
#include "sim/scenario.hpp"
#include "sim/target_calibration.hpp"
#include "sim/tracker.hpp"
#include "sim/twin.hpp"

namespace twinbench {

struct Calibrations {
  std::vector<TargetCalibration> hand, head;
  std::vector<RobotConfiguration> hand_references;
  std::vector<double> head_torso_deg;
  /// Hand reference poses tried and not used: the IK found none for the reference, or its
  /// grid failed (failure_kind of each in hand_failures).
  int hand_rejected = 0;
  int hand_references_unreachable = 0;
  std::vector<TargetCalibration> hand_failures, head_failures;
  std::vector<double> head_failed_torso_deg;
  /// The calibrations' lines in the order they ran (a table row per calibration, a line per
  /// rejected one), for printing in full.
  std::vector<std::string> log;
  Eigen::Isometry3d T_handtarget_tcp, T_headtarget_J;  ///< means of the estimates
};

/// Hand at `configs` reference configurations (the scenario's first pose, then random ones
/// around it, each kept only when its whole grid is reachable and seen); head at
/// `torso_positions` torso angles. Prints nothing (Calibrations::log has the lines); throws
/// std::runtime_error when no hand or no head calibration succeeds.
Calibrations CalibrateBoth(Twin& twin, TrackerSim& tracker, const Scenario& scenario, int configs,
                           int torso_positions, const TargetCalibrationSettings& settings,
                           std::mt19937& rng, long* frame);

/// Prints Calibrations::log, a blank line before each target's table.
void PrintCalibrationLog(const Calibrations& cal);

/// One line per target: how many calibrations succeeded of how many reference poses, and
/// why the others were not usable.
std::vector<std::string> CalibrationSummary(const Calibrations& cal);

/// The twin, its tracker and the calibrations the tracker verbs and the campaign start from.
struct TrackerRun {
  Twin twin;
  TrackerSim tracker;
  std::mt19937 rng;
  long frame = 0;
  Calibrations cal;
  TrackerRun(const Scenario& scenario, RandomStream stream, int configs, int torso_positions,
             int frames_per_pose)
      : twin(MakeTwin(scenario)),
        tracker(twin.model(), scenario.tracker),
        rng(StreamRng(scenario.seed, stream)) {
    TargetCalibrationSettings settings;
    settings.frames_per_pose = frames_per_pose;
    settings.frame = scenario.calibration;
    cal = CalibrateBoth(twin, tracker, scenario, configs, torso_positions, settings, rng, &frame);
  }
};

}  // namespace twinbench
