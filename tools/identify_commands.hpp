#pragma once
// The identification verbs (tools/identify_command.cpp): identify, and the two that write
// measurement logs with their truth, tracker-log (the twin) and synth-log (any URDF).

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "sim/scenario.hpp"

namespace twinbench {

struct IdentifyOptions {
  std::string config;
  std::string log;      ///< overrides the config's log
  std::string truth;    ///< overrides the config's truth sidecar
  std::string out_dir;  ///< empty = out/<config name>/identify
};
/// Fits the config's ladder to the log; prints every rung; writes identify.json,
/// residuals.csv, report.html, plots/ and <robot>_calibrated.urdf.
int RunIdentifyVerb(const IdentifyOptions& options);

struct TrackerLogOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario name>/tracker_log
  int samples = 300;
  int frames = 10;  ///< tracker frames averaged per sample (the thesis's 10, Sec. 5.2.4)
  double torso_range_deg = 60.0;  ///< torso yaw drawn in [-range, range]
  /// Each configuration's payload drawn in [0, payload_kg] at payload_offset (TCP frame, m);
  /// the torque sensors see it.
  /// The default, 0-20 kg on a bar 0.2 m out in x and y and 0.1 m along the fingers, loads
  /// the wrist enough to tell its stiffness (without it joints 5-7 came out 17-80 % off).
  double payload_kg = 20.0;
  Eigen::Vector3d payload_offset = Eigen::Vector3d(0.2, 0.2, 0.1);
};
/// The twin at random configurations, measured by its tracker: log.csv (the arm's motor
/// angles and torque sensors, head and torso, both targets as 6-D frames, empty where not
/// seen), truth.json (the injected errors in the calibration model's terms) and an
/// identify.yaml for it.
int RunTrackerLog(const TrackerLogOptions& options);

/// What RunTrackerLog writes, into `out`, for a scenario already read (`options.scenario`
/// and `options.out_dir` unused): the study's identify job. `progress` on stderr.
struct TrackerLogCounts {
  int hand_seen = 0, head_seen = 0, none_seen = 0;
};
TrackerLogCounts WriteTrackerLog(const Scenario& scenario, const TrackerLogOptions& options,
                                 const std::filesystem::path& out, bool progress);

struct SynthLogOptions {
  std::string config;   ///< an identify config: its URDF, frames, loads and ladder
  std::string out_dir;  ///< empty = out/<config name>/synth_log
  int samples = 300;
  unsigned seed = 1;
  double noise_mm = 0.2, noise_deg = 0.1;
  double occlusion = 0.1;      ///< probability that a frame is not seen in a sample
  double perturbation = 1.0;   ///< scales the drawn errors
  double effort_sigma = 0.05;  ///< Nm, noise of the logged efforts (torques: measured)
};
/// A log of the config's robot from the calibration model at drawn errors of every group
/// of its ladder (base and frames too): log.csv, truth.json and identify.yaml.
int RunSynthLog(const SynthLogOptions& options);

struct IdentifyBenchOptions {
  std::string config;  ///< an identify config (its robot, frames and ladder)
  int samples = 500;
  int threads = 2;
  int repeats = 3;
  unsigned seed = 1;
};
/// The identify engine's time per stage (read, every rung's fit and cross-validation, the
/// calibrated URDF) on a synth-log of the config.
int RunIdentifyBench(const IdentifyBenchOptions& options);

}  // namespace twinbench
