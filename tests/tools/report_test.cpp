// The reports are written from the typed results: the campaign's report.html and errors.csv,
// the recovery's report.html and attribution.csv, on the golden records.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "tests/tools/golden.hpp"
#include "tools/campaign_output.hpp"
#include "tools/campaign_report.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/recover_engine.hpp"
#include "tools/plot.hpp"
#include "tools/recover_output.hpp"
#include "tools/recover_report.hpp"

namespace twinbench {
namespace {

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<std::string> Lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(Reports, CampaignReportAndErrorsCsvFromTheTypedResult) {
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "report_campaign";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const CampaignSettings settings =
      ResolveCampaignSettings(test::SourcePath("scenarios/ci_regression.yaml"), {});
  const std::vector<PoseRecord> records = test::GoldenRecords("ci_regression");
  const CampaignResult result = EvaluateCampaign(records, settings);
  WriteCampaignReport(out, result, records, settings.scenario);
  const std::string html = Read(out / "report.html");
  EXPECT_NE(html.find("Verdict: <span class=\"pass\">pass"), std::string::npos);
  EXPECT_NE(html.find("Tables 6.3-6.8"), std::string::npos);
  EXPECT_EQ(Count(html, "<svg"), 4);
  EXPECT_EQ(Count(html, "<b>fk-icp</b>") + Count(html, "<b>fpfh</b>"), 2);
  // One row per pose in the per-pose table, and the injected errors.
  EXPECT_EQ(Count(html, "<tr><td>7</td>"), 1);
  EXPECT_NE(html.find("Injected errors"), std::string::npos);
  for (const char* plot : {"e_t", "e_theta", "fitness", "registration_error"}) {
    EXPECT_TRUE(std::filesystem::exists(out / "plots" / (std::string(plot) + ".dat"))) << plot;
  }
  WriteErrorsCsv(out / "errors.csv", result, records);
  const std::vector<std::string> rows = Lines(out / "errors.csv");
  ASSERT_EQ(rows.size(), 1u + 2 * records.size());
  EXPECT_EQ(rows[0],
            "method,pose,e_t_mm,e_theta_deg,true_e_t_mm,true_e_theta_deg,registration_error_mm,"
            "registration_error_deg,fitness,kept");
  // fk-icp, pose 0: its logged |e_t| to the CSV's 10 digits.
  std::istringstream row(rows[1]);
  std::string method, pose, e_t;
  std::getline(row, method, ',');
  std::getline(row, pose, ',');
  std::getline(row, e_t, ',');
  EXPECT_EQ(method, "0");
  EXPECT_EQ(pose, "0");
  EXPECT_NEAR(std::stod(e_t),
              records[0].Method(RegistrationMethod::kFkIcp)->registered->error.e_t_mm, 1e-8);
}

TEST(Reports, RecoverReportAndAttributionFromTheTypedResult) {
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "report_recover";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const Scenario scenario = LoadScenario(test::SourcePath("scenarios/recover_all_offsets.yaml"));
  const CampaignResult campaign = CampaignResultFromJson(
      test::GoldenJson("recover_all_offsets", "summary.json"), "summary.json");
  const RecoverResult r =
      Recover(test::GoldenRecords("recover_all_offsets"), campaign, scenario, "golden");
  WriteAttribution(out, r);
  WriteRecoverReport(out, r, scenario);
  const std::string html = Read(out / "report.html");
  EXPECT_NE(html.find("Joint deflection recovery"), std::string::npos);
  EXPECT_NE(html.find("Verdict (registration): <span class=\"pass\">pass"), std::string::npos);
  EXPECT_NE(html.find("Model adequacy"), std::string::npos);
  // Every parameter of the three sources' tables, the held-out and attribution plots.
  EXPECT_EQ(Count(html, "<td>joint_offset_4</td>"), 3);
  EXPECT_EQ(Count(html, "<svg"), 2);
  // Since the window sub-pixel refinement recover_all_offsets has no gross outlier (pose 13
  // was one), nor, since the fine stage's robust loss, has recover_stiffness (pose 3 was
  // one): its pose 3 made one here, its registered TCP moved 3 mm.
  EXPECT_EQ(html.find("dropped as gross outliers"), std::string::npos);
  {
    const Scenario stiff = LoadScenario(test::SourcePath("scenarios/recover_stiffness.yaml"));
    std::vector<PoseRecord> records = test::GoldenRecords("recover_stiffness");
    ASSERT_GT(records.size(), 3u);
    ASSERT_EQ(records[3].pose, 3);
    ASSERT_FALSE(records[3].methods.empty());
    ASSERT_TRUE(records[3].methods[0].registered);
    records[3].methods[0].registered->T_sensor_tcp.translation().x() += 0.003;
    const RecoverResult rs =
        Recover(records,
                CampaignResultFromJson(test::GoldenJson("recover_stiffness", "summary.json"),
                                       "summary.json"),
                stiff, "golden");
    WriteRecoverReport(out, rs, stiff);
    EXPECT_NE(Read(out / "report.html").find("dropped as gross outliers: pose 3"),
              std::string::npos);
  }
  // Two sources (registration, truth) of seven joints, and the header.
  EXPECT_EQ(Lines(out / "attribution.csv").size(), 1u + 2 * 7);
}

// Plots runs its gnuplot children side by side: every figure is made, and a figure whose
// script fails is named after all have finished (the others are still made).
TEST(Reports, PlotsMakesEveryFigureAndNamesTheOneThatFails) {
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "report_plots";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  PlotSpec line;
  line.title = "a line";
  line.xlabel = "x";
  line.ylabel = "y";
  line.series.push_back({"y = 2x", {0, 1, 2}, {0, 2, 4}});
  Plots({{(out / "first").string(), line}, {(out / "second").string(), line}});
  for (const char* stem : {"first", "second"}) {
    for (const char* ext : {".png", ".svg", ".gp", ".dat"}) {
      const auto file = out / (std::string(stem) + ext);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 0u) << file;
    }
  }
  PlotSpec bad = line;
  bad.extra.push_back("this is not a gnuplot command");
  try {
    Plots({{(out / "bad").string(), bad}, {(out / "third").string(), line}});
    ADD_FAILURE() << "a failing gnuplot script was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.gp: gnuplot failed"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(out / "third.png"));
  EXPECT_THROW(Plot((out / "missing_folder" / "x").string(), line), std::runtime_error);
}

}  // namespace
}  // namespace twinbench
