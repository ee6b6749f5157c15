// twinbench recover: joint deflection recovery from a campaign (the thesis's Ch. 8), a front
// end over tools/engine/recover_engine.hpp.
#include <cstdio>
#include <filesystem>

#include "tools/commands.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/pose_log.hpp"
#include "tools/engine/recover_engine.hpp"
#include "tools/engine/schema.hpp"
#include "tools/outputs.hpp"
#include "tools/recover_output.hpp"
#include "tools/recover_report.hpp"

namespace twinbench {
namespace {

// A finished campaign read back: its records and its summary.
void ReadCampaign(const std::filesystem::path& dir, std::vector<PoseRecord>* records,
                  CampaignResult* result) {
  const std::filesystem::path jsonl = dir / "poses.jsonl", summary = dir / "summary.json";
  for (const auto& f : {jsonl, summary}) {
    if (!std::filesystem::exists(f)) {
      throw std::runtime_error(f.string() + ": not there (run the campaign first)");
    }
  }
  for (auto& [i, r] : ReadPoseLog(jsonl)) records->push_back(std::move(r));
  *result = ReadCampaignResult(summary);
  // A summary of more poses than the log holds: the log lost lines after the campaign
  // finished (or is another's); the recovery would run on part of the campaign unawares.
  if (static_cast<int>(records->size()) != result->poses) {
    throw RecordError(jsonl.string() + ": " + std::to_string(records->size()) +
                      " poses, but its summary.json says " + std::to_string(result->poses) +
                      ": resume the campaign (twinbench campaign --resume) first");
  }
}

}  // namespace

int RunRecover(const RecoverOptions& o) {
  Scenario scenario = LoadScenario(o.scenario);
  std::optional<RobotKinematics> robot;
  // A replayed dataset's campaign goes beside the live one's, never into it.
  const std::filesystem::path campaign_dir =
      OutputDir(o.campaign_dir, o.scenario, o.dataset_dir.empty() ? "campaign" : "campaign_replay");
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "recover");
  std::filesystem::create_directories(out);
  // recover.json says the recovery is finished: removed first, written last.
  std::filesystem::remove(out / "recover.json");
  std::printf("twinbench recover %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  std::vector<PoseRecord> records;
  CampaignResult campaign;
  if (o.campaign_dir.empty()) {
    // The scenario's campaign, resumed: poses already done are not redone.
    CampaignOptions c;
    c.scenario = o.scenario;
    c.out_dir = campaign_dir.string();
    c.threads = o.threads;
    c.resume = !o.fresh;
    c.verbose = o.verbose;
    c.rerun_hint = "rerun recover with --fresh";
    c.dataset_dir = o.dataset_dir;
    c.skip_bad_samples = o.skip_bad_samples;
    CampaignRun run = RunCampaignJob(c);
    records = std::move(run.records);
    campaign = std::move(run.result);
    scenario = run.settings.scenario;  // a replay's: the dataset's robot
    robot = run.settings.robot;
    std::printf("\n");
  } else {
    ReadCampaign(campaign_dir, &records, &campaign);
    // A replayed campaign is of its dataset's robot.
    const std::filesystem::path fingerprint = campaign_dir / "campaign.json";
    if (std::filesystem::exists(fingerprint)) {
      const nlohmann::json f = ParseJsonFile(fingerprint.string());
      if (f.contains("dataset") && f["dataset"].is_string()) {
        UseDatasetRobot(ReadDatasetInfo(f["dataset"].get<std::string>()), scenario, robot);
      }
    }
  }
  const RecoverResult r =
      Recover(records, campaign, scenario, campaign_dir.string(), robot ? &*robot : nullptr);
  PrintRecoverResult(r, campaign, scenario);
  WriteAttribution(out, r);
  WriteRecoverReport(out, r, scenario);
  WriteJsonFile(out / "recover.json", ToJson(r));
  std::printf("\nverdict (%s): %s\n", MeasurementSourceName(r.judged_source),
              r.pass ? "pass" : "FAIL");
  for (const std::string& why : r.reasons) std::printf("  %s\n", why.c_str());
  std::printf("results in %s (report.html)\n", out.string().c_str());
  return (o.verify && !r.pass) ? 3 : 0;
}

}  // namespace twinbench
