// A redesign changes no result: the engines, run on the golden records (tests/data/golden,
// made by tools/make_golden.sh; its README says when and why), give their summaries and
// recovery reports again, and poses processed live give their records again, apart from
// timing fields, paths and the keys schema 2 added.
#include "tests/tools/golden.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/recover_engine.hpp"

namespace twinbench {
namespace {

using test::Comparable;
using test::FirstDifference;
using test::GoldenJson;
using test::GoldenLines;
using test::GoldenRecords;

const char* kCampaigns[] = {"default", "ci_regression", "recover_all_offsets", "recover_stiffness",
                            "recover_docking_extrinsics"};
const char* kRecoveries[] = {"recover_all_offsets", "recover_stiffness",
                             "recover_docking_extrinsics"};

std::string ScenarioFile(const std::string& name) {
  return test::SourcePath("scenarios/" + name + ".yaml");
}

TEST(GoldenRecords, EvaluationGivesEverySummaryAgain) {
  for (const char* name : kCampaigns) {
    SCOPED_TRACE(name);
    const CampaignSettings settings = ResolveCampaignSettings(ScenarioFile(name), {});
    const std::vector<PoseRecord> records = GoldenRecords(name);
    CampaignResult result = EvaluateCampaign(records, settings);
    // The pose design is the preparation's, not the evaluation's (checked live below).
    nlohmann::json golden = Comparable(GoldenJson(name, "summary.json"));
    golden.erase("pose_design");
    EXPECT_EQ(FirstDifference(Comparable(ToJson(result)), golden), "");
    // A summary as read back writes the same JSON, but for the mm / deg conversions.
    const nlohmann::json j = ToJson(result);
    EXPECT_EQ(FirstDifference(ToJson(CampaignResultFromJson(j, "summary.json")), j, 1e-12), "");
  }
}

TEST(GoldenRecords, RecoveryGivesEveryReportAgain) {
  for (const char* name : kRecoveries) {
    SCOPED_TRACE(name);
    const Scenario scenario = LoadScenario(ScenarioFile(name));
    const CampaignResult campaign =
        CampaignResultFromJson(GoldenJson(name, "summary.json"), "summary.json");
    const RecoverResult r = Recover(GoldenRecords(name), campaign, scenario, "golden");
    EXPECT_EQ(FirstDifference(Comparable(ToJson(r)), Comparable(GoldenJson(name, "recover.json"))),
              "");
    const nlohmann::json j = ToJson(r);
    EXPECT_EQ(FirstDifference(ToJson(RecoverResultFromJson(j, "recover.json")), j, 1e-12), "");
  }
}

// Poses processed now against the recorded ones: two of ci_regression (fk-icp and FPFH, the
// tracker sees both), two of recover_stiffness (a designed pose with its payload and three
// frames, and a random held-out one) with the pose design.
TEST(GoldenRecords, PosesProcessedNowGiveTheRecordedOnes) {
  const std::filesystem::path tmp = std::filesystem::path(::testing::TempDir()) / "golden_live";
  std::filesystem::remove_all(tmp);
  BuildModelOptions b;
  b.scenario = ScenarioFile("default");
  b.out_dir = (tmp / "model").string();
  ASSERT_EQ(RunBuildModel(b), 0);
  const std::vector<std::pair<std::string, std::vector<int>>> cases = {
      {"ci_regression", {6, 7}}, {"recover_stiffness", {0, 2}}};
  for (const auto& [name, poses] : cases) {
    SCOPED_TRACE(name);
    const CampaignSettings settings = ResolveCampaignSettings(
        ScenarioFile(name), {}, (tmp / name).string(), (tmp / "model").string());
    const PointCloud target = LoadRegistrationTarget(settings);
    const CampaignContext context = PrepareCampaign(settings, target, /*calibrate_tracker=*/true);
    std::map<int, nlohmann::json> live;
    RunCampaignPoses(context, poses, 2,
                     [&](const PoseRecord& r, const PoseProgress&) { live[r.pose] = ToJson(r); });
    ASSERT_EQ(live.size(), poses.size());
    for (const nlohmann::json& golden : GoldenLines(name)) {
      const int pose = golden["pose"].get<int>();
      if (!live.count(pose)) continue;
      EXPECT_EQ(FirstDifference(Comparable(live[pose]), Comparable(golden)), "") << "pose " << pose;
    }
    if (name == "ci_regression") {
      // The campaign renders each view's stereo region only: the same record as from the
      // whole images, which differ outside it.
      const int first = poses.front();
      int misses = 0;
      PoseAcquisition region =
          TwinSources(context, RenderedImages::kStereoRegion)()->Acquire(first, &misses);
      const std::unique_ptr<PoseSource> whole_source = TwinSources(context)();
      PoseAcquisition whole = whole_source->Acquire(first, &misses);
      const HandView& rv = region.frames.front();
      ASSERT_FALSE(rv.rendered.empty());
      EXPECT_LT(rv.rendered.area(), rv.frame.left_rgb.total() * 3 / 4);
      EXPECT_TRUE(whole.frames.front().rendered.empty());
      cv::Mat differ;
      cv::compare(rv.frame.left_rgb.reshape(1), whole.frames.front().frame.left_rgb.reshape(1),
                  differ, cv::CMP_NE);
      EXPECT_GT(cv::countNonZero(differ), 1000);
      EXPECT_EQ(cv::countNonZero(differ.reshape(3)(rv.rendered).reshape(1)), 0);
      CompleteTracker(context, region, whole_source->Nominal());
      CompleteTracker(context, whole, whole_source->Nominal());
      const RegistrationPipelineSettings reg = settings.scenario.registration;
      EXPECT_EQ(
          FirstDifference(Comparable(ToJson(MeasureAcquisition(region, whole_source->Nominal(),
                                                               settings, *context.target, reg))),
                          Comparable(ToJson(MeasureAcquisition(whole, whole_source->Nominal(),
                                                               settings, *context.target, reg)))),
          "");
      // The tracker calibrated alongside the poses (as the verb does): the same records.
      CampaignContext alongside = PrepareCampaign(settings, target, true, /*alongside=*/true);
      std::map<int, nlohmann::json> again;
      RunCampaignPoses(alongside, poses, 2, [&](const PoseRecord& r, const PoseProgress&) {
        again[r.pose] = ToJson(r);
      });
      FinishTrackerCalibration(alongside);
      ASSERT_TRUE(alongside.tracker);
      EXPECT_FALSE(alongside.tracker_pending.valid());
      for (const auto& [pose, j] : live) {
        ASSERT_TRUE(again.count(pose));
        EXPECT_TRUE(again[pose].contains("tracker")) << "pose " << pose;
        EXPECT_EQ(FirstDifference(Comparable(again[pose]), Comparable(j)), "") << "pose " << pose;
      }
    }
    if (name == "recover_stiffness") {
      ASSERT_TRUE(context.design);
      CampaignResult only_design;
      only_design.pose_design = context.design;
      EXPECT_EQ(FirstDifference(
                    Comparable(ToJson(only_design)["pose_design"], "pose_design"),
                    Comparable(GoldenJson(name, "summary.json")["pose_design"], "pose_design")),
                "");
      EXPECT_TRUE(live[0].contains("design_candidate"));
      EXPECT_FALSE(live[2].contains("design_candidate"));
    }
  }
}

}  // namespace
}  // namespace twinbench
