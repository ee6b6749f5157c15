#pragma once
// The tracker set up as the thesis's campaigns had it: the twin, its tracker and both
// targets calibrated (Sec. 5.2.4), shared by tracker-calib, tracker-errors and campaign.

#include <random>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/target_calibration.hpp"
#include "sim/tracker.hpp"
#include "sim/twin.hpp"

namespace twinbench {

struct Calibrations {
  std::vector<TargetCalibration> hand, head;
  std::vector<RobotConfiguration> hand_references;
  std::vector<double> head_torso_deg;
  int hand_rejected = 0;
  Eigen::Isometry3d T_handtarget_tcp, T_headtarget_J;  ///< means of the estimates
};

/// Hand at `configs` reference configurations (the scenario's first pose, then random ones
/// around it, each kept only when its whole grid is reachable and seen); head at
/// `torso_positions` torso angles. Prints one line per calibration; throws
/// std::runtime_error when no hand or no head calibration succeeds.
Calibrations CalibrateBoth(Twin& twin, TrackerSim& tracker, const Scenario& scenario, int configs,
                           int torso_positions, const TargetCalibrationSettings& settings,
                           std::mt19937& rng, long* frame);

/// The twin, its tracker and the calibrations the tracker verbs and the campaign start from.
struct TrackerRun {
  Twin twin;
  TrackerSim tracker;
  std::mt19937 rng;
  long frame = 0;
  Calibrations cal;
  TrackerRun(const Scenario& scenario, unsigned stream, int configs, int torso_positions,
             int frames_per_pose)
      : twin(MakeTwin(scenario)), tracker(twin.model(), scenario.tracker) {
    std::seed_seq seq{scenario.seed, stream};
    rng.seed(seq);
    TargetCalibrationSettings settings;
    settings.frames_per_pose = frames_per_pose;
    cal = CalibrateBoth(twin, tracker, scenario, configs, torso_positions, settings, rng, &frame);
  }
};

}  // namespace twinbench
