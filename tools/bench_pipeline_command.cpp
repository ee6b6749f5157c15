// `twinbench bench pipeline`: the campaign's per-pose chain stage by stage (acquisition:
// holding the pose, rendering the stereo pair and the tracker; stereo; filters and
// segmentation; each method's registration), the median of N poses on one thread; the pose
// phase on 1 and 2 threads (the scaling); the serial parts (preparation: the tracker's target
// calibration and the pose design; the evaluation), and the targets beside them.
#include <sched.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>

#include "core/math/statistics.hpp"
#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/timing.hpp"

namespace twinbench {

namespace {

// Every thread of the process (each task in /proc/self/task) on CPU `cpu` while it lives;
// threads made meanwhile inherit it from their makers. Restores each thread's mask after.
class ProcessPinned {
 public:
  explicit ProcessPinned(int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    ok_ = sched_getaffinity(0, sizeof(caller_), &caller_) == 0;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
      const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
      cpu_set_t before;
      if (sched_getaffinity(tid, sizeof(before), &before) != 0) continue;  // ended
      if (sched_setaffinity(tid, sizeof(one), &one) != 0) {
        ok_ = false;
        continue;
      }
      saved_.emplace_back(tid, before);
    }
  }
  ~ProcessPinned() {
    // Threads made while pinned (pools) get the calling thread's old mask.
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
      const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
      const cpu_set_t* mask = &caller_;
      for (const auto& [t, m] : saved_) {
        if (t == tid) mask = &m;
      }
      sched_setaffinity(tid, sizeof(*mask), mask);
    }
  }
  bool ok() const { return ok_; }
  ProcessPinned(const ProcessPinned&) = delete;
  ProcessPinned& operator=(const ProcessPinned&) = delete;

 private:
  bool ok_ = false;
  cpu_set_t caller_;
  std::vector<std::pair<pid_t, cpu_set_t>> saved_;
};

}  // namespace
int RunPipelineBench(const PipelineBenchOptions& o) {
  CampaignOverrides overrides;
  overrides.poses = o.poses;
  const CampaignSettings settings = ResolveCampaignSettings(o.scenario, overrides, "", o.model_dir);
  const PointCloud target = LoadRegistrationTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  const auto t0 = Clock::now();
  const CampaignContext context = PrepareCampaign(settings, target, true);
  const double prepare_s = SecondsSince(t0);
  const VerificationConfig& vc = settings.verification();
  std::vector<int> poses;
  for (int i = 0; i < o.poses; ++i) poses.push_back(i);

  // Stage by stage, one pose at a time on this thread: the acquisition timed around the
  // source, the perception of each frame on its own (ExtractHandCloud's stereo and filter
  // times), the registrations from the record.
  // As the campaign renders: the stereo region only. The other stereo region's figures need
  // whole images: with stereo_region hand-box the same poses from a second source that
  // renders them whole (with stereo_region image the campaign's images are whole already).
  const bool region_only = settings.scenario.perception.stereo_region == StereoRegion::kHandBox;
  const std::unique_ptr<PoseSource> source = TwinSources(context, RenderedImages::kStereoRegion)();
  const std::unique_ptr<PoseSource> whole =
      region_only ? TwinSources(context, RenderedImages::kWhole)() : nullptr;
  // As the campaign's workers run: every registration on one thread, SGBM on two stripes.
  cv::setNumThreads(2);
  RegistrationPipelineSettings reg = settings.scenario.registration;
  reg.fine.num_threads = reg.sift.num_threads = 1;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 1;
  std::vector<double> acquire, stereo, filters, pose_total, other_stereo, other_filters;
  // The same stages' CPU time, every thread of the process counted (SGBM's two stripes, the
  // window refinement's and llvmpipe's threads): the 100 ms is of CPU.
  std::vector<double> acquire_cpu, perception_cpu, registration_cpu, pose_cpu;
  // The other stereo region beside the scenario's (perception.stereo_region).
  HandCloudSettings other = settings.scenario.perception;
  other.stereo_region =
      other.stereo_region == StereoRegion::kImage ? StereoRegion::kHandBox : StereoRegion::kImage;
  std::map<RegistrationMethod, std::vector<double>> registration;
  for (int pose : poses) {
    int misses = 0;
    const auto ta = Clock::now();
    const double ca = ProcessCpuMs();
    PoseAcquisition a = source->Acquire(pose, &misses);
    CompleteTracker(context, a, source->Nominal());
    acquire.push_back(Ms(ta, Clock::now()));
    acquire_cpu.push_back(ProcessCpuMs() - ca);
    double s = 0.0, f = 0.0;
    const double cp = ProcessCpuMs();
    for (const HandView& v : a.frames) {
      const HandCloudResult h =
          ExtractHandCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline,
                           v.held.T_sensor_tcp_fk, settings.scenario.perception);
      s += h.stereo_ms;
      f += h.filters_ms;
    }
    perception_cpu.push_back(ProcessCpuMs() - cp);
    stereo.push_back(s);
    filters.push_back(f);
    double so = 0.0, fo = 0.0;
    int whole_misses = 0;
    const PoseAcquisition w = whole ? whole->Acquire(pose, &whole_misses) : PoseAcquisition();
    for (const HandView& v : (whole ? w : a).frames) {
      const HandCloudResult h = ExtractHandCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera,
                                                 v.baseline, v.held.T_sensor_tcp_fk, other);
      so += h.stereo_ms;
      fo += h.filters_ms;
    }
    other_stereo.push_back(so);
    other_filters.push_back(fo);
    // The record's perception again (the same work as timed above), then its registrations.
    const double cr = ProcessCpuMs();
    const PoseRecord r = MeasureAcquisition(a, source->Nominal(), settings, *context.target, reg);
    registration_cpu.push_back(std::max(0.0, ProcessCpuMs() - cr - perception_cpu.back()));
    pose_cpu.push_back(acquire_cpu.back() + perception_cpu.back() + registration_cpu.back());
    double total = acquire.back() + r.perception_ms;
    for (const MethodRecord& m : r.methods) {
      registration[m.method].push_back(m.ms);
      total += m.ms;
    }
    pose_total.push_back(total);
  }

  // The pose phase on 1 and 2 threads (the records do not depend on it), and (below) on one
  // core: one worker, every thread of the process pinned to one CPU (a worker alone uses the
  // second core for its perception, OpenCV's and llvmpipe's threads).
  std::map<int, PoseRunStats> runs;
  std::map<int, double> runs_cpu_s;
  for (int threads : {1, 2}) {
    const double c0 = ProcessCpuMs();
    runs[threads] = RunCampaignPoses(context, poses, threads, {});
    runs_cpu_s[threads] = (ProcessCpuMs() - c0) * 1e-3;
  }

  // The campaign as the verb runs it: the tracker calibrated alongside the poses on 2 threads.
  std::vector<PoseRecord> records;
  std::mutex mu;
  const auto tc = Clock::now();
  CampaignContext alongside = PrepareCampaign(settings, target, true, /*alongside=*/true);
  RunCampaignPoses(alongside, poses, 2, [&](const PoseRecord& r, const PoseProgress&) {
    std::lock_guard<std::mutex> lock(mu);
    records.push_back(r);
  });
  FinishTrackerCalibration(alongside);
  const double alongside_s = SecondsSince(tc);
  // The evaluation (rejection, bounds, the error model's fit, the verdict) on the records.
  std::sort(records.begin(), records.end(),
            [](const PoseRecord& a, const PoseRecord& b) { return a.pose < b.pose; });
  const auto te = Clock::now();
  EvaluateCampaign(records, settings);
  const double evaluate_s = SecondsSince(te);
  // Last, so that no other figure runs after the pinning.
  double one_core = 0.0;
  {
    const ProcessPinned pinned(0);
    if (pinned.ok()) one_core = RunCampaignPoses(context, poses, 1, {}).wall_s;
  }

  std::printf(
      "\n%d poses of %s, %d frame(s) each; stages on one worker (median ms per pose: wall, and "
      "the CPU of every thread)\n",
      o.poses, settings.scenario.path.c_str(), vc.frames_per_pose);
  std::printf("  %-44s %9s %9s\n", "", "wall", "CPU");
  std::printf("  %-44s %9.1f %9.1f\n", "acquisition (hold, render the pair, tracker)",
              Median(acquire), Median(acquire_cpu));
  std::printf("  %-44s %9.1f %9s   (stereo_region %s)\n", "stereo (matching, depth, cloud)",
              Median(stereo), "", StereoRegionName(settings.scenario.perception.stereo_region));
  std::printf("  %-44s %9.1f %9s\n", "filters and segmentation", Median(filters), "");
  std::printf("  %-44s %9.1f %9.1f\n", "  stereo, filters and segmentation together",
              Median(stereo) + Median(filters), Median(perception_cpu));
  std::printf(
      "  %-44s %9.1f / %.1f\n",
      (std::string("  stereo / filters on stereo_region ") + StereoRegionName(other.stereo_region))
          .c_str(),
      Median(other_stereo), Median(other_filters));
  for (const auto& [m, v] : registration) {
    std::printf("  %-44s %9.1f\n", (std::string("registration ") + MethodName(m)).c_str(),
                Median(v));
  }
  std::printf("  %-44s %9s %9.1f\n", "  registration, every method together", "",
              Median(registration_cpu));
  std::printf("  %-44s %9.1f %9.1f   (target: CPU <= 100)\n", "per pose in all", Median(pose_total),
              Median(pose_cpu));
  const double one = runs[1].wall_s, two = runs[2].wall_s;
  std::printf("pose phase CPU per pose: %.1f ms on 1 thread, %.1f ms on 2\n",
              runs_cpu_s[1] * 1e3 / o.poses, runs_cpu_s[2] * 1e3 / o.poses);
  std::printf("pose phase: %.2f s on 1 thread, %.2f s on 2 (%.2fx; target >= 1.8x)\n", one, two,
              one / two);
  if (one_core > 0.0) {
    std::printf(
        "            %.2f s on one core (1 thread, the process pinned to CPU 0): 2 threads "
        "%.2fx that\n",
        one_core, one_core / two);
  } else {
    std::printf("            (one core: the process could not be pinned to CPU 0)\n");
  }
  std::printf(
      "serial parts: preparation %.2f s (tracker target calibration %.2f s, pose design %.2f "
      "s), evaluation %.3f s\n",
      prepare_s, context.tracker_seconds, context.design ? context.design->ms * 1e-3 : 0.0,
      evaluate_s);
  std::printf(
      "this %d-pose campaign without its report on 2 threads: %.2f s calibrating first, %.2f s "
      "calibrating alongside the poses (the 30-pose campaign's target: <= 3 s)\n",
      o.poses, prepare_s + two + evaluate_s, alongside_s + evaluate_s);
  return 0;
}

}  // namespace twinbench
