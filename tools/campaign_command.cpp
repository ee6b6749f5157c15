// twinbench campaign: the verification campaign of Ch. 6-7 on the twin, a front end over
// tools/engine/campaign_engine.hpp. Each pose's record is appended to poses.jsonl as soon as
// it is done; a resume keeps the poses already there.
#include <cstdio>
#include <filesystem>
#include <map>

#include "tools/campaign_output.hpp"
#include "tools/campaign_report.hpp"
#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/pose_log.hpp"
#include "tools/engine/schema.hpp"

namespace twinbench {
namespace {

// A resume against a campaign made otherwise would mix poses of two campaigns: refused.
// Writes this campaign's fingerprint (campaign.json).
void CheckResume(const CampaignSettings& s, const CampaignOptions& o) {
  const std::filesystem::path fingerprint_file = s.out_dir / "campaign.json";
  const std::filesystem::path jsonl = s.out_dir / "poses.jsonl";
  const nlohmann::json fingerprint = CampaignFingerprint(s);
  if (o.resume && std::filesystem::exists(fingerprint_file)) {
    nlohmann::json before;
    try {
      before = ParseJsonFile(fingerprint_file.string());
    } catch (const RecordError& e) {
      throw std::runtime_error(std::string(e.what()) + "; " + o.rerun_hint);
    }
    if (const auto key = FingerprintMismatch(before, fingerprint)) {
      throw std::runtime_error(s.out_dir.string() + ": its poses were made with another " + *key +
                               " than this run's; " + o.rerun_hint + " (or use another --out)");
    }
  } else if (o.resume && std::filesystem::exists(jsonl)) {
    throw std::runtime_error(
        s.out_dir.string() +
        ": poses without a campaign.json (an older campaign): " + o.rerun_hint);
  }
  WriteJsonFile(fingerprint_file, fingerprint);
}

// The pose indices of the campaign not done yet.
std::vector<int> PosesToDo(int poses, const std::map<int, PoseRecord>& done) {
  std::vector<int> todo;
  for (int i = 0; i < poses; ++i) {
    if (!done.count(i)) todo.push_back(i);
  }
  return todo;
}

}  // namespace

CampaignRun RunCampaignJob(const CampaignOptions& o) {
  CampaignSettings settings =
      ResolveCampaignSettings(o.scenario, o.overrides, o.out_dir, o.model_dir);
  const VerificationConfig& vc = settings.verification();
  const std::filesystem::path out = settings.out_dir;
  std::filesystem::create_directories(out);
  std::printf("twinbench campaign %s -> %s (%d poses, methods", settings.scenario.path.c_str(),
              out.string().c_str(), vc.poses);
  for (RegistrationMethod m : vc.methods) std::printf(" %s", MethodName(m));
  std::printf(")\n");
  const PointCloud target = LoadRegistrationTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  CheckResume(settings, o);

  // Resume: the poses already in poses.jsonl are kept and not redone; a torn last line (a
  // crash while it was written) is cut off and its pose redone.
  PoseLog log(out / "poses.jsonl", o.resume);
  if (log.torn_bytes() > 0) {
    std::printf("resume: cut off a torn last line of %s (%zu bytes); its pose is redone\n",
                log.file().string().c_str(), log.torn_bytes());
  }
  std::map<int, PoseRecord> done = o.resume ? ReadPoseLog(log.file()) : std::map<int, PoseRecord>{};
  if (o.resume) std::printf("resume: %zu poses already done\n", done.size());
  const std::vector<int> todo = PosesToDo(vc.poses, done);

  const CampaignContext context = PrepareCampaign(settings, target, !todo.empty());
  PrintPreparation(context, o.verbose);
  const int threads = CampaignThreads(o.threads, todo.size());
  std::printf("%zu pose%s to process on %d thread%s\n", todo.size(), todo.size() == 1 ? "" : "s",
              threads, threads == 1 ? "" : "s");
  const PoseRunStats stats =
      RunCampaignPoses(context, todo, o.threads, [&](const PoseRecord& r, const PoseProgress& p) {
        log.Append(r);
        done.emplace(r.pose, r);
        PrintPoseProgress(r, p, vc.methods.front());
      });

  CampaignRun run{settings, {}, {}};
  for (auto& [i, r] : done) run.records.push_back(std::move(r));
  run.result = EvaluateCampaign(run.records, settings);
  run.result.run = {stats.wall_s, stats.processed, stats.threads};
  run.result.pose_design = context.design;
  if (run.result.tracker) {
    run.result.tracker->calibration_failure = context.tracker_failure;
    run.result.tracker->calibration = CalibrationReport(context);
  }
  WriteJsonFile(out / "summary.json", ToJson(run.result));
  WriteErrorsCsv(out / "errors.csv", run.result, run.records);
  WriteCampaignReport(out, run.result, run.records, settings.scenario);
  PrintCampaignResult(run.result, vc.methods, stats, out);
  return run;
}

int RunCampaign(const CampaignOptions& o) {
  const CampaignRun run = RunCampaignJob(o);
  return (o.verify && !run.result.pass) ? 3 : 0;
}

}  // namespace twinbench
