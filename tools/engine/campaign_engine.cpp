// The campaign's preparation and its pose runs (tools/engine/campaign_engine.hpp).
#include "tools/engine/campaign_engine.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <thread>

#include "core/perception/hand_cloud.hpp"
#include "sim/random_streams.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/engine/campaign_poses.hpp"

namespace twinbench {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// One method on every frame's hand cloud: not converged within the iteration limit is not
// failed (Sec. 6.5), the fitness decides; a frame counts when its result is finite.
MethodRecord RegisterFrames(RegistrationMethod method, const std::vector<HandCloudResult>& hands,
                            const FineRegistrationTarget& target, const Eigen::Isometry3d& H_fk,
                            const HeldPose& held, const RegistrationPipelineSettings& reg) {
  const auto t0 = std::chrono::steady_clock::now();
  MethodRecord r;
  r.method = method;
  std::vector<Eigen::Isometry3d> tcps;
  double fitness = 0.0;
  bool converged = true;
  for (const HandCloudResult& hand : hands) {
    RegistrationResult res;
    if (hand.cloud.size() >= 100) {
      res = RegisterWithMethod(method, hand.cloud, target, H_fk, reg, &hand.neighbors);
    } else {
      res.converged = false;
    }
    converged = converged && res.converged;
    r.iterations += res.iterations;
    if (std::isfinite(res.fitness) && res.T_target_source.matrix().allFinite()) {
      tcps.push_back(res.T_target_source.inverse());
      fitness += res.fitness;
    }
  }
  r.ms = MsSince(t0);
  r.converged = converged;
  r.fitness = tcps.empty() ? -1.0 : fitness / tcps.size();
  r.frames_registered = static_cast<int>(tcps.size());
  if (!tcps.empty()) {
    RegisteredTcp t;
    t.T_sensor_tcp = tcps.size() == 1 ? tcps.front() : AveragePoses(tcps);
    t.error = ErrorRecord::Of(ComputePoseError(t.T_sensor_tcp, held.T_sensor_tcp_fk));
    t.registration_error =
        ErrorRecord::Of(ComputePoseError(t.T_sensor_tcp, held.T_sensor_tcp_true));
    r.registered = t;
  }
  return r;
}

// What the robot reports at the pose, in the log's degrees.
JointRecord JointsOf(const HeldPose& h, double payload) {
  constexpr double kDeg = M_PI / 180.0;
  JointRecord q;
  q.torso_deg = h.commanded.torso_yaw / kDeg;
  for (int k = 0; k < 2; ++k) q.head_deg[k] = h.commanded.head[k] / kDeg;
  for (int k = 0; k < kArmDof; ++k) {
    q.commanded_deg[k] = h.commanded.arm[k] / kDeg;
    q.motor_deg[k] = h.measured_motor_angles[k] / kDeg;
    q.true_link_deg[k] = h.truth.arm[k] / kDeg;
  }
  q.torque_nm = h.measured_torques;
  q.payload_kg = payload;
  return q;
}

// A worker's own twin, renderer (OSMesa context) and tracker: the live campaign's source.
class TwinSource : public PoseSource {
 public:
  TwinSource(const CampaignContext& c, RenderedImages images)
      : c_(c),
        // The campaign reads the images only: no label pass.
        renderer_(c.settings.scenario, /*camera_noise=*/true, /*labels=*/false),
        nominal_(renderer_.twin().nominal()) {
    if (images == RenderedImages::kStereoRegion) {
      renderer_.RenderOnlyStereoRegion(c.settings.scenario.perception);
    }
    if (c.tracker || c.tracker_pending.valid()) {
      tracker_.emplace(renderer_.twin().model(), c.settings.scenario.tracker);
    }
  }
  const RobotKinematics& Nominal() const override { return nominal_; }
  PoseAcquisition Acquire(int pose, int* misses) override;

 private:
  const CampaignContext& c_;
  HandViewRenderer renderer_;
  const RobotKinematics nominal_;
  std::optional<TrackerSim> tracker_;
};

// Campaign pose `i`: drawn (or designed), held with its payload, rendered frame by frame,
// measured by the tracker (Sec. 5.3, on its own stream).
PoseAcquisition TwinSource::Acquire(int i, int* misses) {
  const Scenario& scenario = c_.settings.scenario;
  const VerificationConfig& vc = scenario.verification;
  const auto designed = c_.designed.find(i);
  const bool is_designed = designed != c_.designed.end();
  // Every pose draws from its own stream, so resumed and fresh runs agree.
  std::mt19937 pose_rng =
      StreamRng(scenario.seed, RandomStream::kCampaignPose, static_cast<unsigned>(i));
  PoseAcquisition a;
  a.pose = i;
  a.payload = is_designed ? designed->second.payload : RandomPayload(scenario, i);
  if (vc.payload.any()) renderer_.twin().SetPayload(a.payload, vc.payload_offset);
  // A designed pose is the candidate's, reached by the same IK stream as in the design.
  const unsigned ik_stream = is_designed ? designed->second.stream : static_cast<unsigned>(i);
  const RobotKinematics& nominal = renderer_.twin().nominal();
  PoseConfig pose;
  std::optional<HandView> first;
  for (int attempt = 0; attempt < (is_designed ? 1 : 20) && !first; ++attempt) {
    pose = is_designed ? designed->second.pose
                       : RandomPose(scenario, nominal, FieldOfViewOf(renderer_.camera()), pose_rng);
    try {
      first = renderer_.RenderPose(pose, ik_stream, CampaignNoiseSeed(i, 0));
    } catch (const std::runtime_error&) {
      ++*misses;
    }
  }
  if (!first) {
    throw std::runtime_error(
        "campaign: pose " + std::to_string(i) +
        (is_designed ? " (designed) unreachable" : " unreachable in 20 draws"));
  }
  // Further frames of the same hold: the camera noise differs, nothing else.
  a.frames = {*first};
  for (int f = 1; f < vc.frames_per_pose; ++f) {
    a.frames.push_back(renderer_.RenderPose(pose, ik_stream, CampaignNoiseSeed(i, f)));
  }
  a.T_sensor_tcp_commanded = *pose.T_sensor_tcp;
  if (is_designed) a.design_candidate = designed->second.candidate;
  if (tracker_) {
    std::mt19937 rng =
        StreamRng(scenario.seed, RandomStream::kTrackerPose, static_cast<unsigned>(i));
    long frame = 1000L * i;
    a.tracker =
        MeasureTrackerAtPose(renderer_.twin(), *tracker_, first->held.commanded, 10, rng, &frame);
    a.tracker_pending = true;  // CompleteTracker applies the calibration
  }
  return a;
}

// The tracker's record of a pose from its measurement.
TrackerRecord TrackerRecordOf(const TrackerErrorSample& t, const RobotKinematics& nominal) {
  TrackerRecord r;
  r.seen = t.ok;
  r.head_cameras = t.head_cameras;
  r.hand_cameras = t.hand_cameras;
  if (t.ok) {
    TrackerTcpRecord m;
    m.error = ErrorRecord::Of(t.tracker_error);
    if (t.has_truth) {
      m.vs_truth = ErrorRecord::Of(t.tracker_vs_truth);
      m.true_error_head_frame = ErrorRecord::Of(t.true_error);
    }
    // The tracker's TCP in the sensor frame of the nominal model: it cannot see the
    // camera's extrinsic error.
    m.T_sensor_tcp = nominal.T_head_sensor.inverse() * HeadFrameToJointFrame() * t.T_J_tcp_tracker;
    r.measurement = m;
  }
  return r;
}

// The worker pool: `poses` shared out to `threads` workers, each making its own source
// (model copy and GL set-up, ~0.3 s on the twin) at once; `done` is called one call at a time.
PoseRunStats RunPool(const std::vector<int>& poses, int threads, const PoseSourceFactory& make,
                     const std::function<void(PoseSource&, int pose, int* misses)>& job,
                     std::mutex& mu) {
  PoseRunStats stats;
  stats.threads = CampaignThreads(threads, poses.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    try {
      const std::unique_ptr<PoseSource> source = make();
      for (std::size_t k = next++; k < poses.size() && !stop; k = next++) {
        int misses = 0;
        job(*source, poses[k], &misses);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < stats.threads; ++k) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  stats.wall_s = MsSince(t0) * 1e-3;
  return stats;
}

// Every registration runs on one thread and OpenCV's 3-way SGBM cuts the image into
// getNumThreads() stripes, fixed here, so the results do not depend on the thread count.
RegistrationPipelineSettings SingleThreaded(const RegistrationPipelineSettings& r) {
  cv::setNumThreads(2);
  RegistrationPipelineSettings reg = r;
  reg.fine.num_threads = reg.sift.num_threads = 1;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 1;
  return reg;
}

}  // namespace

PointCloud LoadRegistrationTarget(const CampaignSettings& s,
                                  const std::function<void()>& on_build) {
  const std::filesystem::path& dir = s.model_dir;
  if (!std::filesystem::exists(dir / "model_tcp.pcd")) {
    if (s.model_dir_given) {
      throw std::runtime_error((dir / "model_tcp.pcd").string() + ": no model there");
    }
    if (on_build) on_build();
    BuildModelOptions b;
    b.scenario = s.model_scenario;
    b.out_dir = dir.string();
    RunBuildModel(b);
  }
  const char* file =
      s.verification().target == RegistrationTarget::kDesign ? "design_tcp.pcd" : "model_tcp.pcd";
  if (!std::filesystem::exists(dir / file)) {
    throw std::runtime_error((dir / file).string() + ": not there (rerun build-model to write it)");
  }
  return ReadPcd((dir / file).string());
}

CampaignContext PrepareCampaign(CampaignSettings settings, const PointCloud& target,
                                bool calibrate_tracker, bool alongside) {
  CampaignContext c;
  c.settings = std::move(settings);
  const Scenario& scenario = c.settings.scenario;
  const VerificationConfig& vc = scenario.verification;
  // The target's normals (64k PCA fits on the default model, ~0.1 s on one thread) on every
  // core: nothing else runs yet, and they do not depend on the thread count.
  FineRegistrationSettings fine = scenario.registration.fine;
  fine.num_threads = std::max(fine.num_threads, CampaignThreads(0, target.size()));
  c.target = std::make_unique<FineRegistrationTarget>(target, fine);
  c.target_points = target.size();
  // The tracker (Sec. 5.3): both targets calibrated once, on a twin of its own. When the
  // targets cannot be calibrated (no reference pose shows a target to enough cameras) the
  // campaign goes on without the tracker and says so in its summary.
  if (vc.tracker && calibrate_tracker) {
    // On a twin of its own, from the scenario alone: the same outcome on any thread.
    auto calibrate = [scenario_copy = scenario] {
      TrackerCalibrationOutcome o;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        TrackerRun run(scenario_copy, RandomStream::kTrackerCalibration,
                       scenario_copy.verification.tracker_hand_configurations, 1, 10);
        o.calibrations = std::move(run.cal);
      } catch (const std::runtime_error& e) {
        o.failure = e.what();
      }
      o.seconds = MsSince(t0) * 1e-3;
      return o;
    };
    if (alongside) {
      c.tracker_pending = std::async(std::launch::async, calibrate).share();
    } else {
      TrackerCalibrationOutcome o = calibrate();
      c.tracker = std::move(o.calibrations);
      c.tracker_failure = std::move(o.failure);
      c.tracker_seconds = o.seconds;
    }
  }
  if (vc.design_candidates > 0) {
    PoseDesignReport report;
    c.designed = DesignCampaignPoses(scenario, &report);
    c.design = report;
  }
  return c;
}

PoseRecord MeasurePose(const std::vector<HandView>& frames, const HandCloudSettings& perception,
                       const std::vector<RegistrationMethod>& methods,
                       const FineRegistrationTarget& target,
                       const RegistrationPipelineSettings& registration) {
  const auto t0 = std::chrono::steady_clock::now();
  const HandView& v = frames.front();
  std::vector<HandCloudResult> hands;
  PoseRecord r;
  for (const HandView& f : frames) {
    if (f.R_rect_sensor.isIdentity(0.0)) {
      hands.push_back(ExtractHandCloud(f.frame.left_rgb, f.frame.right_rgb, f.camera, f.baseline,
                                       f.held.T_sensor_tcp_fk, perception));
    } else {
      // A rectified real pair: the chain runs in the rectified frame, its hand cloud goes
      // back into the sensor frame, where FK and the registration live.
      Eigen::Isometry3d T_rect_sensor = Eigen::Isometry3d::Identity();
      T_rect_sensor.linear() = f.R_rect_sensor;
      hands.push_back(ExtractHandCloud(f.frame.left_rgb, f.frame.right_rgb, f.camera, f.baseline,
                                       T_rect_sensor * f.held.T_sensor_tcp_fk, perception));
      hands.back().cloud = Transformed(hands.back().cloud, T_rect_sensor.inverse());
      // Found in the rectified frame: rotated, the distances differ in their last bits.
      hands.back().neighbors = CloudNeighbors();
    }
    r.perception_ms += hands.back().stereo_ms + hands.back().filters_ms;
  }
  r.true_error = ErrorRecord::Of(v.held.tcp_error_sensor);
  r.T_sensor_tcp_true = v.held.T_sensor_tcp_true;
  r.T_sensor_tcp_fk = v.held.T_sensor_tcp_fk;
  r.hand_points = static_cast<int>(hands.front().cloud.size());
  r.frames = static_cast<int>(frames.size());
  const Eigen::Isometry3d H_fk = v.held.T_sensor_tcp_fk.inverse();
  for (RegistrationMethod m : methods) {
    r.methods.push_back(RegisterFrames(m, hands, target, H_fk, v.held, registration));
  }
  r.pose_ms = MsSince(t0);
  return r;
}

int CampaignThreads(int requested, std::size_t poses) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::min(requested > 0 ? requested : hw, static_cast<int>(poses));
}

PoseRecord MeasureAcquisition(const PoseAcquisition& a, const RobotKinematics& nominal,
                              const CampaignSettings& settings,
                              const FineRegistrationTarget& target,
                              const RegistrationPipelineSettings& registration,
                              int perception_threads) {
  const Scenario& scenario = settings.scenario;
  HandCloudSettings perception = scenario.perception;
  perception.num_threads = perception_threads;
  PoseRecord r =
      MeasurePose(a.frames, perception, scenario.verification.methods, target, registration);
  r.pose = a.pose;
  r.truth = a.truth;
  r.T_sensor_tcp_commanded = a.T_sensor_tcp_commanded;
  r.joints = JointsOf(a.frames.front().held, a.payload);
  r.design_candidate = a.design_candidate;
  if (a.tracker && !a.tracker_pending) r.tracker = TrackerRecordOf(*a.tracker, nominal);
  return r;
}

void CompleteTracker(const CampaignContext& c, PoseAcquisition& a, const RobotKinematics& nominal) {
  if (!a.tracker || !a.tracker_pending) return;
  // The calibration made first, or the one running alongside (waited for); none when it
  // failed: the campaign goes on without the tracker.
  const Calibrations* cal = c.tracker ? &*c.tracker : nullptr;
  if (!cal && c.tracker_pending.valid()) {
    const TrackerCalibrationOutcome& o = c.tracker_pending.get();
    if (o.calibrations) cal = &*o.calibrations;
  }
  if (cal) {
    a.tracker = TcpErrorOfMeasured(*a.tracker, cal->T_headtarget_J, cal->T_handtarget_tcp, nominal);
  } else {
    a.tracker.reset();
  }
  a.tracker_pending = false;
}

void FinishTrackerCalibration(CampaignContext& c) {
  if (!c.tracker_pending.valid()) return;
  const TrackerCalibrationOutcome& o = c.tracker_pending.get();
  c.tracker = o.calibrations;
  c.tracker_failure = o.failure;
  c.tracker_seconds = o.seconds;
  c.tracker_pending = {};
}

PoseSourceFactory TwinSources(const CampaignContext& context, RenderedImages images) {
  return [&context, images] { return std::make_unique<TwinSource>(context, images); };
}

PoseRunStats RunCampaignPoses(
    const CampaignContext& c, const std::vector<int>& poses, int threads,
    const std::function<void(const PoseRecord&, const PoseProgress&)>& on_pose_done) {
  return RunCampaignPoses(c, TwinSources(c, RenderedImages::kStereoRegion), poses, threads,
                          on_pose_done);
}

PoseRunStats RunCampaignPoses(
    const CampaignContext& c, const PoseSourceFactory& sources, const std::vector<int>& poses,
    int threads, const std::function<void(const PoseRecord&, const PoseProgress&)>& on_pose_done) {
  const RegistrationPipelineSettings reg = SingleThreaded(c.settings.scenario.registration);
  // One worker: its perception on both cores; more: each on one (no oversubscription).
  const int perception_threads = std::min(threads, static_cast<int>(poses.size())) >= 2 ? 1 : 2;
  std::mutex mu;  // guards the counts and the callback
  int processed = 0, unreachable = 0;
  const auto t0 = std::chrono::steady_clock::now();
  PoseRunStats stats = RunPool(
      poses, threads, sources,
      [&](PoseSource& source, int pose, int* misses) {
        PoseAcquisition a = source.Acquire(pose, misses);
        CompleteTracker(c, a, source.Nominal());
        const PoseRecord r =
            MeasureAcquisition(a, source.Nominal(), c.settings, *c.target, reg, perception_threads);
        std::lock_guard<std::mutex> lock(mu);
        unreachable += *misses;
        ++processed;
        const PoseProgress p{processed, static_cast<int>(poses.size()), MsSince(t0) * 1e-3, *misses,
                             &a};
        if (on_pose_done) on_pose_done(r, p);
      },
      mu);
  stats.processed = processed;
  stats.unreachable_draws = unreachable;
  return stats;
}

PoseRunStats AcquireCampaignPoses(
    const CampaignContext& c, const std::vector<int>& poses, int threads,
    const std::function<void(const PoseAcquisition&, const PoseProgress&)>& on_acquired) {
  std::mutex mu;
  int processed = 0, unreachable = 0;
  const auto t0 = std::chrono::steady_clock::now();
  PoseRunStats stats = RunPool(
      poses, threads, TwinSources(c),
      [&](PoseSource& source, int pose, int* misses) {
        PoseAcquisition a = source.Acquire(pose, misses);
        CompleteTracker(c, a, source.Nominal());
        std::lock_guard<std::mutex> lock(mu);
        unreachable += *misses;
        ++processed;
        const PoseProgress p{processed, static_cast<int>(poses.size()), MsSince(t0) * 1e-3,
                             *misses};
        if (on_acquired) on_acquired(a, p);
      },
      mu);
  stats.processed = processed;
  stats.unreachable_draws = unreachable;
  return stats;
}

}  // namespace twinbench
