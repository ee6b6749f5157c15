// `twinbench bench replay`: the campaign's throughput live (rendering the twin) beside
// recording it and replaying the recording (reading the images, no rendering), on the same
// poses; the records of live and replay compared.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/schema.hpp"

namespace twinbench {
namespace {

struct Run {
  std::map<int, PoseRecord> records;
  PoseRunStats stats;
  double perception_ms = 0.0, registration_ms = 0.0;
};

void Print(const char* what, const Run& r, int poses) {
  std::printf("  %-34s %8.2f s %8.2f poses/s %10.1f ms %10.1f ms\n", what, r.stats.wall_s,
              poses / r.stats.wall_s, r.perception_ms / poses, r.registration_ms / poses);
}

}  // namespace

int RunReplayBench(const ReplayBenchOptions& o) {
  CampaignOverrides overrides;
  overrides.poses = o.poses;
  const CampaignSettings settings = ResolveCampaignSettings(o.scenario, overrides, "", o.model_dir);
  const PointCloud target = LoadRegistrationTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  const auto t0 = std::chrono::steady_clock::now();
  const CampaignContext context = PrepareCampaign(settings, target, true);
  const double prepare_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<int> poses;
  for (int i = 0; i < o.poses; ++i) poses.push_back(i);
  auto collect = [](Run& run) {
    return [&run](const PoseRecord& r, const PoseProgress&) {
      run.records.emplace(r.pose, r);
      run.perception_ms += r.perception_ms;
      for (const MethodRecord& m : r.methods) run.registration_ms += m.ms;
    };
  };
  Run live, replay;
  live.stats = RunCampaignPoses(context, poses, o.threads, collect(live));
  // The recording: the same acquisitions written as a dataset.
  const DatasetInfo info =
      TwinDatasetInfo(context, std::filesystem::temp_directory_path() / "twinbench_bench_replay",
                      "twinbench bench replay");
  std::filesystem::remove_all(info.dir);
  WriteDatasetInfo(info);
  const PoseRunStats record = AcquireCampaignPoses(
      context, poses, o.threads,
      [&](const PoseAcquisition& a, const PoseProgress&) { WriteDatasetSample(info, a, true); });
  const DatasetInfo read = ReadDatasetInfo(info.dir);
  replay.stats =
      RunCampaignPoses(context, DatasetSources(read), read.poses, o.threads, collect(replay));
  int identical = 0;
  for (const auto& [i, r] : live.records) {
    const auto it = replay.records.find(i);
    identical +=
        it != replay.records.end() && WithoutTimes(ToJson(r)) == WithoutTimes(ToJson(it->second));
  }
  std::printf(
      "\n%d poses of %s, %d frame(s) each, %d thread(s); preparation (tracker calibration, "
      "design) %.2f s\n",
      o.poses, settings.scenario.path.c_str(), info.frames_per_sample, live.stats.threads,
      prepare_s);
  std::printf("  %-34s %10s %16s %13s %13s\n", "", "wall", "throughput", "perception",
              "registration");
  Print("live (render, measure)", live, o.poses);
  std::printf("  %-34s %8.2f s %8.2f poses/s\n", "record (render, write PNG + JSON)", record.wall_s,
              o.poses / record.wall_s);
  Print("replay (read, measure)", replay, o.poses);
  std::printf("replay / live time per pose: %.2f; records identical but for times: %d of %d\n",
              replay.stats.wall_s / live.stats.wall_s, identical, o.poses);
  std::filesystem::remove_all(info.dir);
  return identical == o.poses ? 0 : 1;
}

}  // namespace twinbench
