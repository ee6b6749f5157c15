#pragma once
// The verification campaign of Ch. 6-7 as library calls: prepare once (the registration
// target, the tracker's target calibration, a pose design), run any subset of poses on
// threads (each pose rendered, filtered, registered by every method from the FK pre-guess,
// measured by the tracker), evaluate the records (rejection, success rate, bounds against
// the truth, verdict). The command line, and later a distributed runner or the Python
// module, are front ends over these calls.

#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/fine_registration.hpp"
#include "sim/hand_views.hpp"
#include "sim/mujoco_handles.hpp"
#include "tools/engine/campaign_result.hpp"
#include "tools/engine/campaign_settings.hpp"
#include "tools/engine/pose_record.hpp"
#include "tools/tracker_run.hpp"

namespace twinbench {

/// A pose the design chose: where the hand goes, the payload it holds and the IK's stream.
struct DesignedPose {
  PoseConfig pose;
  double payload = 0.0;
  unsigned stream = 0;
  int candidate = 0;
};

/// A tracker target calibration's outcome (PrepareCampaign's, made at once or alongside).
struct TrackerCalibrationOutcome {
  std::optional<Calibrations> calibrations;
  std::optional<std::string> failure;
  double seconds = 0.0;
};

/// What every pose of a campaign shares, made once by PrepareCampaign.
struct CampaignContext {
  /// The workers' and the tracker's twins copy one compiled model (first member: it outlives
  /// a calibration still running alongside).
  std::unique_ptr<MjcfCacheScope> mjcf_cache = std::make_unique<MjcfCacheScope>();
  CampaignSettings settings;
  std::unique_ptr<FineRegistrationTarget> target;
  std::size_t target_points = 0;
  /// The tracker's target calibrations, when the campaign uses the tracker and they
  /// succeeded; else why they failed (the campaign goes on without the tracker).
  std::optional<Calibrations> tracker;
  std::optional<std::string> tracker_failure;
  double tracker_seconds = 0.0;
  /// The calibration running on a thread of its own beside the poses (PrepareCampaign's
  /// `alongside`): RunCampaignPoses completes each pose's tracker measurement with it once it
  /// is there (CompleteTracker), and FinishTrackerCalibration moves it into the three fields
  /// above.
  std::shared_future<TrackerCalibrationOutcome> tracker_pending;
  /// Designed poses by campaign index (verification.pose_design), and what the design
  /// predicted.
  std::map<int, DesignedPose> designed;
  std::optional<PoseDesignReport> design;
};

/// The registration target: the built model or the hand's design geometry (design_tcp.pcd
/// beside it). A missing default model is built first (`on_build` is told); a given
/// model folder without one is an error.
PointCloud LoadRegistrationTarget(const CampaignSettings& settings,
                                  const std::function<void()>& on_build = {});

/// The target cloud set up for registration, the tracker calibrated (when the campaign uses
/// it and `calibrate_tracker`: not needed when every pose is done) and the pose design made.
/// `alongside`: the calibration runs on a thread of its own while the poses are processed
/// (the records are the same; the serial part of the campaign shrinks by the calibration's
/// ~0.5 s on the default scenario); call FinishTrackerCalibration after RunCampaignPoses.
CampaignContext PrepareCampaign(CampaignSettings settings, const PointCloud& target,
                                bool calibrate_tracker, bool alongside = false);

/// Waits for a calibration running alongside (if any) and moves its outcome into the
/// context's tracker, tracker_failure and tracker_seconds.
void FinishTrackerCalibration(CampaignContext& context);

/// One pose as acquired, before any processing: its stereo frames (each with the camera,
/// and the robot's joint data and, on the twin, the truth, in `held`), what was commanded,
/// the payload, the tracker's measurement. The live campaign renders it on the twin; a
/// replay reads it from a recorded dataset (tools/engine/dataset.hpp); both are measured
/// by MeasureAcquisition.
struct PoseAcquisition {
  int pose = 0;
  std::optional<int> design_candidate;
  Eigen::Isometry3d T_sensor_tcp_commanded = Eigen::Isometry3d::Identity();
  double payload = 0.0;
  std::vector<HandView> frames;
  std::optional<TrackerErrorSample> tracker;  ///< when the campaign uses the tracker
  /// `tracker` holds the targets as measured (MeasureTrackerAtPose), not yet compared with
  /// FK through the calibration: CompleteTracker does that (RunCampaignPoses and
  /// AcquireCampaignPoses call it). MeasureAcquisition records no tracker while it is set.
  bool tracker_pending = false;
  /// The frames' `held` has the truth (the twin, or a recording with truth.json).
  bool truth = true;
};

/// Completes a pose's tracker measurement with the campaign's calibration, made first or
/// running alongside (then waits for it); drops it when the calibration failed.
void CompleteTracker(const CampaignContext& context, PoseAcquisition& acquisition,
                     const RobotKinematics& nominal);

/// Where a worker's acquisitions come from: the twin (rendered, with its own renderer and
/// tracker) or a dataset. Nominal(): the robot's nominal kinematics.
class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual PoseAcquisition Acquire(int pose, int* unreachable_draws) = 0;
  virtual const RobotKinematics& Nominal() const = 0;
};
/// Makes one source per worker (called by the workers at once).
using PoseSourceFactory = std::function<std::unique_ptr<PoseSource>()>;

/// What a twin source renders of each view: the whole images, or the stereo region only
/// (HandViewRenderer::RenderOnlyStereoRegion: the same hand clouds and records, the rest of
/// the images framed).
enum class RenderedImages { kWhole, kStereoRegion };

/// The live campaign's sources: each worker its own twin, renderer and tracker.
/// RunCampaignPoses on the twin renders the stereo region only; recording a dataset and the
/// report's pictures take the whole images.
PoseSourceFactory TwinSources(const CampaignContext& context,
                              RenderedImages images = RenderedImages::kWhole);

/// An acquisition through the pipeline (MeasurePose) into its record, with the joints, the
/// commanded pose and the tracker's record; the perception on `perception_threads`
/// (HandCloudSettings::num_threads: the record does not depend on it).
PoseRecord MeasureAcquisition(const PoseAcquisition& acquisition, const RobotKinematics& nominal,
                              const CampaignSettings& settings,
                              const FineRegistrationTarget& target,
                              const RegistrationPipelineSettings& registration,
                              int perception_threads = 2);

/// Progress of a pose run, given with each finished pose.
struct PoseProgress {
  int done = 0, total = 0;
  double elapsed_s = 0.0;
  int unreachable_draws = 0;  ///< random draws of this pose the IK could not reach
  /// RunCampaignPoses: the pose as acquired, valid during the callback only (the campaign
  /// keeps the images of the poses its report may picture).
  const PoseAcquisition* acquisition = nullptr;
};

struct PoseRunStats {
  int processed = 0;
  int unreachable_draws = 0;
  double wall_s = 0.0;
  int threads = 0;
};

/// The workers RunCampaignPoses uses: `requested` (0: the machine's cores), at most one
/// per pose.
int CampaignThreads(int requested, std::size_t poses);

/// Processes the given pose indices on `threads` workers (0: the machine's cores), each
/// with its own twin, renderer and tracker. Every pose's draws, noise and registration
/// depend on its index only, so the records do not depend on the threads or the subset.
/// `on_pose_done` is called for each finished pose, one call at a time (in no fixed pose
/// order). The first failure stops the run and is rethrown.
PoseRunStats RunCampaignPoses(
    const CampaignContext& context, const std::vector<int>& poses, int threads,
    const std::function<void(const PoseRecord&, const PoseProgress&)>& on_pose_done);

/// The same on acquisitions from any source (a replayed dataset).
PoseRunStats RunCampaignPoses(
    const CampaignContext& context, const PoseSourceFactory& sources, const std::vector<int>& poses,
    int threads, const std::function<void(const PoseRecord&, const PoseProgress&)>& on_pose_done);

/// The live campaign's acquisitions of the given poses without their processing (what
/// `twinbench record` writes): the same draws, noise and tracker measurements.
PoseRunStats AcquireCampaignPoses(
    const CampaignContext& context, const std::vector<int>& poses, int threads,
    const std::function<void(const PoseAcquisition&, const PoseProgress&)>& on_acquired);

/// One pose's frames (the same held pose, camera noise drawn anew per frame) through the
/// pipeline: each frame's hand cloud, every method from H_fk to the target, the frames'
/// registered TCPs averaged; the error tuples against FK beside the true one. The record's
/// pose index, commanded pose, joints and tracker are the caller's to fill.
PoseRecord MeasurePose(const std::vector<HandView>& frames, const HandCloudSettings& perception,
                       const std::vector<RegistrationMethod>& methods,
                       const FineRegistrationTarget& target,
                       const RegistrationPipelineSettings& registration);

/// Rejection, bounds and the verdict per method, the tracker's bounds, over the records
/// (by pose index). The run info, the design report and a tracker calibration failure are
/// the caller's to attach.
CampaignResult EvaluateCampaign(const std::vector<PoseRecord>& records,
                                const CampaignSettings& settings);

}  // namespace twinbench
