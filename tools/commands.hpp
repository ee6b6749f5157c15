#pragma once
// The verbs of the twinbench command line; main() in twinbench.cpp only parses arguments.

#include <string>
#include <vector>

#include "tools/engine/campaign_result.hpp"
#include "tools/engine/campaign_settings.hpp"
#include "tools/engine/pose_record.hpp"

namespace twinbench {

struct CapturedView;  // sim/model_views.hpp

struct RenderOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario name>
  int pose = -1;        ///< -1 = every pose of the scenario
  bool labels = true;
};
/// Renders the twin for the scenario's poses, writes images and JSON, prints the true vs
/// nominal TCP error per pose. Returns the process exit code.
int RunRender(const RenderOptions& options);

struct BenchOptions {
  std::string scenario;
  int render_repeats = 20;
  int ik_poses = 200;
  int equilibrium_repeats = 50;
};
/// Per-stage timings of the foundation: stereo render, equilibrium, IK.
int RunBench(const BenchOptions& options);

struct RegistrationBenchOptions {
  std::string scenario;
  int repeats = 5;  ///< timed runs per method and thread count (median)
  std::vector<int> threads{1, 2};
  bool peers = true;  ///< also PCL's stock ICP / GICP (and Open3D if built)
};
/// Every registration method on a rendered stereo cloud of the hand against a model built
/// from exact views, from the same FK pre-guess: time and final error against the truth,
/// beside PCL's stock classes, Open3D (when built with it) and the thesis's times.
int RunRegistrationBench(const RegistrationBenchOptions& options);

struct FeatureEvalOptions {
  std::string scenario;
  std::string out_dir;              ///< empty = out/<scenario name>/feature_eval
  double keypoint_spacing = 0.004;  ///< m, evaluate one original point per cube (speed)
  int threads = 2;
  bool quick = false;  ///< 3 leaf sizes x 3 radii instead of 6 x 5
};
/// The feature evaluation framework (Sec. 3.1, Fig. 3.4-3.8): CSV per curve, gnuplot plots.
int RunFeatureEval(const FeatureEvalOptions& options);

struct PerceptionEvalOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario name>/perception_eval
  int repeats = 10;     ///< timed runs of the perception chain (median)
};
/// Stereo depth error by range vs Eq. 2.7, invalid pixels, Table 2.2, segmentation
/// precision / recall, per-stage times.
int RunPerceptionEval(const PerceptionEvalOptions& options);

struct CalibStudyOptions {
  std::string out_dir;  ///< empty = out/calib_study
  int trials = 50;      ///< seeded trials per study cell
  unsigned seed = 1;
};
/// The calibration simulation study (Sec. 5.2, Fig. 5.9-5.21).
int RunCalibStudy(const CalibStudyOptions& options);

struct TrackerCalibOptions {
  std::string scenario;
  std::string out_dir;      ///< empty = out/<scenario name>/tracker_calib
  int configs = 10;         ///< arm configurations for the hand (Table 5.1)
  int torso_positions = 6;  ///< torso angles for the head (Table 5.2)
  int frames_per_pose = 10;
};
/// Calibrates the twin's tracker targets (Sec. 5.2.4) and compares with the true mounts.
int RunTrackerCalib(const TrackerCalibOptions& options);

struct TrackerErrorsOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario name>/tracker_errors
  int poses = 30;       ///< random poses, the same at each of the 5 robot positions
  int configs = 10;     ///< hand calibrations averaged
  int torso_positions = 6;
  int frames_per_pose = 10;
};
/// Tracker-based TCP error identification (Sec. 5.3, Table 5.3) beside the true errors.
int RunTrackerErrors(const TrackerErrorsOptions& options);

struct BuildModelOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario>/model_<sequence>_<method>
  std::string method = "fk-icp";
  std::string sequence = "upright";  ///< or "sideways"
  /// "auto" (the larger subset, Alg. 2), "inner" (max-depth series) or "outer" (min-depth).
  std::string model = "auto";
  std::string views_dir;               ///< read saved views instead of rendering
  int pose = 0;                        ///< the scenario pose the views turn about
  double max_correspondence_mm = 8.0;  ///< fine stage between a view and the model
  /// The fine stage between a view and the model: GICP by default (on the twin it follows
  /// the true view motions within 0.26 deg where point-to-point ICP drifts to 1.75 deg).
  std::string fine = "gicp";
  /// The origin written with the model: "design" (the model registered to the hand's
  /// design geometry, no FK) or "closing-test" (Eq. 4.12, the thesis's).
  std::string origin = "design";
  /// Correspondence limit of the model-to-design fit (mm): it starts from the closing test's
  /// origin, which is the FK error (~3 mm) off.
  double design_correspondence_mm = 10.0;
  double max_inconsistent_percent = 15.0;  ///< Alg. 7's visibility check
  double consistency_tolerance_mm = 5.0;
};
/// Builds and evaluates the hand model (Ch. 4) from the twin's views.
int RunBuildModel(const BuildModelOptions& options);
/// The views a build-model run saved (views.json and its PCD files in `dir`), for a rerun
/// from them (--views). Throws std::runtime_error naming the file, the view and the problem.
std::vector<CapturedView> LoadViews(const std::filesystem::path& dir);

struct CampaignOptions {
  std::string scenario;
  std::string out_dir;    ///< empty = out/<scenario>/campaign
  std::string model_dir;  ///< empty = out/<scenario>/model_upright_fk-icp (built if missing)
  int threads = 0;        ///< poses in parallel; 0 = the machine's cores
  bool resume = false;
  /// What an error about finished poses that cannot be resumed tells the user to do.
  std::string rerun_hint = "rerun without --resume";
  bool verify = false;   ///< exit code 3 when the verdict fails
  bool verbose = false;  ///< print every tracker calibration, not one line per target
  /// Replay a recorded dataset (tools/engine/dataset.hpp) instead of rendering the twin.
  std::string dataset_dir;
  /// A bad sample of the dataset is skipped with a warning and listed in the summary and
  /// the report, instead of stopping the replay with exit 2.
  bool skip_bad_samples = false;
  /// The report's pictures (tools/campaign_pictures.hpp): this many poses, 0 for none.
  int pictures = 4;
  CampaignOverrides overrides;
};

/// A finished campaign: its settings, every pose record by index and their evaluation.
struct CampaignRun {
  CampaignSettings settings;
  std::vector<PoseRecord> records;
  CampaignResult result;
};

/// The campaign verb without its exit code: runs (or resumes) the campaign, writes
/// poses.jsonl as it goes, then summary.json, errors.csv and report.html, and prints.
CampaignRun RunCampaignJob(const CampaignOptions& options);
/// The verification campaign (Ch. 6-7) with the truth beside every figure.
int RunCampaign(const CampaignOptions& options);

struct RecordOptions {
  std::string scenario;
  std::string out_dir;    ///< empty = out/<scenario>/dataset
  std::string model_dir;  ///< as CampaignOptions::model_dir
  int poses = 0;          ///< 0 = the scenario's verification.poses
  int threads = 0;
  /// Real cameras, simulated: both cameras' distortion (5 plumb-bob or 8 rational
  /// coefficients) and the right camera turned by rx, ry, rz (deg, applied x then y then
  /// z); the dataset declares them and is not rectified.
  std::vector<double> distortion;
  std::vector<double> right_rotation_deg;  ///< empty or 3
};
/// The campaign's acquisition on the twin written as a dataset: the same poses, seeds,
/// noise and tracker measurements as `campaign` draws, with the truth.
int RunRecord(const RecordOptions& options);

struct ReplayBenchOptions {
  std::string scenario;
  std::string model_dir;
  int poses = 12;
  int threads = 0;
};
struct PipelineBenchOptions {
  std::string scenario;
  std::string model_dir;
  int poses = 12;
};
/// The per-pose chain stage by stage (median of the poses on one thread), the pose phase on 1
/// and 2 threads, the serial parts, beside issue 19's targets.
int RunPipelineBench(const PipelineBenchOptions& options);

/// Live campaign, recording and replay of the same poses: wall time, poses per second,
/// perception and registration time per pose; exit 1 when a replayed record differs.
int RunReplayBench(const ReplayBenchOptions& options);

struct DepthSweepOptions {
  std::string scenario;
  std::string out_dir;    ///< empty = out/<scenario>/depth_sweep
  std::string model_dir;  ///< as CampaignOptions::model_dir
};
/// Sec. 6.3: the TCP along the line of sight 0.20-0.60 m in 2 cm steps, each method's
/// registration error against the truth, the stable range.
int RunDepthSweep(const DepthSweepOptions& options);

struct RecoverOptions {
  std::string scenario;
  std::string out_dir;       ///< empty = out/<scenario>/recover
  std::string campaign_dir;  ///< a finished campaign to read; empty = run (resume) the scenario's
  int threads = 0;           ///< for the campaign it runs
  bool fresh = false;        ///< run the campaign anew instead of resuming it
  std::string dataset_dir;   ///< replay this dataset as the campaign it runs
  bool skip_bad_samples = false;  ///< as CampaignOptions::skip_bad_samples
  bool verify = false;            ///< exit code 3 when a parameter is outside its tolerance
  bool verbose = false;           ///< for the campaign it runs
};
/// Joint attribution (Ch. 8) and parameter identification from a campaign, against the
/// injected truth.
int RunRecover(const RecoverOptions& options);

}  // namespace twinbench
