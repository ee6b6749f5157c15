// The reports as a reader sees them: each kind (campaign, recover, identify, study) written
// from typed results and opened in headless Chromium by tools/check_report.py, which fails
// on a console error, a resource that did not load, a request off the page, an image that
// did not decode or a plot with nothing drawn; a screenshot of each is kept. A page broken
// in each of those ways is caught.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/rendered_hand.hpp"
#include "tests/test_paths.hpp"
#include "tests/tools/golden.hpp"
#include "tools/campaign_pictures.hpp"
#include "tools/campaign_report.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/identify_engine.hpp"
#include "tools/engine/recover_engine.hpp"
#include "tools/engine/schema.hpp"
#include "tools/engine/study_engine.hpp"
#include "tools/identify_commands.hpp"
#include "tools/identify_output.hpp"
#include "tools/recover_output.hpp"
#include "tools/recover_report.hpp"
#include "tools/study_run.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

struct Check {
  int exit_code = -1;
  std::string output;  ///< what the checker printed (stdout and stderr)
};

// tools/check_report.py on `report`, its screenshot beside it.
Check CheckInBrowser(const fs::path& report) {
  const fs::path log = report.parent_path() / "browser_check.txt";
  const std::string cmd = std::string(TWINBENCH_PYTHON) + " " +
                          test::SourcePath("tools/check_report.py") + " " + report.string() +
                          " --screenshot " + (report.parent_path() / "screenshot.png").string() +
                          " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  Check c;
  c.output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

fs::path Fresh(const std::string& name) {
  const fs::path out = fs::path(::testing::TempDir()) / name;
  fs::remove_all(out);
  fs::create_directories(out);
  return out;
}

// The check's output, for more expectations.
std::string ExpectClean(const fs::path& report, int plots) {
  const Check c = CheckInBrowser(report);
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find(std::to_string(plots) + " plots"), std::string::npos) << c.output;
  const fs::path shot = report.parent_path() / "screenshot.png";
  EXPECT_TRUE(fs::exists(shot));
  if (fs::exists(shot)) {
    EXPECT_GT(fs::file_size(shot), 20000u);  // a page of tables and plots, not a blank one
  }
  return c.output;
}

TEST(BrowserReports, CampaignReport) {
  const fs::path out = Fresh("browser_campaign");
  const CampaignSettings settings =
      ResolveCampaignSettings(test::SourcePath("scenarios/ci_regression.yaml"), {});
  const std::vector<PoseRecord> records = test::GoldenRecords("ci_regression");
  // The pictures of two poses, the twin rendering them again, with a view of the hand for
  // the model (the built model takes a minute to build).
  const PointCloud hand = test::HandViewInTcpFrame(0.0);
  const CampaignContext context = PrepareCampaign(settings, hand, /*calibrate_tracker=*/false);
  const std::vector<PosePicture> pictures =
      WritePosePictures(out, TwinSources(context), /*kept=*/nullptr,
                        ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 2), records, hand,
                        RegistrationMethod::kFkIcp);
  ASSERT_EQ(pictures.size(), 2u);
  WriteCampaignReport(out, EvaluateCampaign(records, settings), records, settings.scenario,
                      pictures);
  const std::string check = ExpectClean(out / "report.html", 4);
  EXPECT_NE(check.find("2 images"), std::string::npos) << check;
}

TEST(BrowserReports, RecoverReport) {
  const fs::path out = Fresh("browser_recover");
  const Scenario scenario = LoadScenario(test::SourcePath("scenarios/recover_all_offsets.yaml"));
  const CampaignResult campaign = CampaignResultFromJson(
      test::GoldenJson("recover_all_offsets", "summary.json"), "summary.json");
  const RecoverResult r =
      Recover(test::GoldenRecords("recover_all_offsets"), campaign, scenario, "golden");
  WriteAttribution(out, r);  // the attribution plot
  WriteRecoverReport(out, r, scenario);
  ExpectClean(out / "report.html", 2);
}

TEST(BrowserReports, IdentifyReport) {
  const fs::path out = Fresh("browser_identify");
  SynthLogOptions synth;
  synth.config = test::SourcePath("scenarios/identify/panda.yaml");
  synth.out_dir = (out / "log").string();
  synth.samples = 120;
  ASSERT_EQ(RunSynthLog(synth), 0);
  const IdentifyInputs inputs = LoadIdentifyInputs((out / "log" / "identify.yaml").string());
  WriteIdentifyOutputs(out, inputs, RunIdentify(inputs));
  const Check c = CheckInBrowser(out / "report.html");
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_GT(fs::file_size(out / "screenshot.png"), 20000u);
}

TEST(BrowserReports, StudyReport) {
  const fs::path out = Fresh("browser_study");
  StudyConfig config;
  config.path = "browser.yaml";
  config.twins = 8;
  std::vector<TwinResult> twins;
  for (int k = 0; k < 8; ++k) {
    TwinResult r;
    r.twin = k;
    r.scenario_seed = 100 + k;
    r.poses = 10;
    r.true_bounds.max_e_t = (1.5 + 0.2 * k) * 1e-3;
    r.true_bounds.max_e_theta = (0.1 + 0.01 * k) * M_PI / 180;
    TwinMethodOutcome m;
    m.method = "fk-icp";
    m.kept = 9;
    m.rejected = 1;
    m.success_percent = 90;
    m.bounds.max_e_t = r.true_bounds.max_e_t + (k % 3 - 1) * 0.3e-3;
    m.bounds.max_e_theta = r.true_bounds.max_e_theta + 0.01 * M_PI / 180;
    m.model_bounds = m.bounds;
    m.pass = m.pass_without_truth = k != 5;
    if (!m.pass) m.reasons = {"bound off"};
    r.methods.push_back(m);
    TwinRecoverOutcome o;
    o.pass = o.pass_without_truth = true;
    TwinParameterOutcome p;
    p.name = "stiffness_5";
    p.unit = "Nm/rad";
    p.truth = 6000;
    p.standard_error = 100;
    p.estimate = p.truth + (k - 3.5) * 40;
    p.tolerance = 300;
    p.checked = p.judged = true;
    p.within_tolerance = std::abs(p.estimate - p.truth) <= p.tolerance;
    o.parameters.push_back(p);
    r.recover = o;
    r.timing.total_s = 10 + k;
    twins.push_back(r);
  }
  StudyRunInfo run;
  run.wall_s = 80;
  run.run_now = 8;
  WriteStudyReport(out, AggregateStudy(config, twins), twins, run);
  const Check c = CheckInBrowser(out / "report.html");
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_GT(fs::file_size(out / "screenshot.png"), 20000u);
}

// A page broken in each way the check looks for: every problem is named, exit 1.
TEST(BrowserReports, BrokenPageIsCaught) {
  const fs::path out = Fresh("browser_broken");
  std::ofstream(out / "report.html")
      << "<!DOCTYPE html><html><head><title>broken</title></head><body>"
      << "<h1>A report with every fault</h1><p>" << std::string(200, 'x') << "</p>"
      << "<img src=\"missing.png\">"
      << "<svg width=\"400\" height=\"300\"><g id=\"gnuplot_plot_1\"></g></svg>"
      << "<script>console.error('plot data missing');</script>"
      << "<script>undefined_function();</script>"
      << "<img src=\"http://example.com/logo.png\">"
      << "</body></html>";
  const Check c = CheckInBrowser(out / "report.html");
  EXPECT_EQ(c.exit_code, 1) << c.output;
  for (const char* problem :
       {"image 0 (missing.png) did not load", "plot 0 has no drawn data",
        "console error: plot data missing", "uncaught exception: ReferenceError",
        "a request leaves the report: http://example.com/logo.png"}) {
    EXPECT_NE(c.output.find(problem), std::string::npos) << problem << "\n" << c.output;
  }
  // No report at all: exit 2.
  EXPECT_EQ(CheckInBrowser(out / "none.html").exit_code, 2);
}

}  // namespace
}  // namespace twinbench
