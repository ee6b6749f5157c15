// Study files (sim/study_config.hpp): reading, the twins' draws (pure, in their
// distributions, scaled by `times:`), the drawn scenario as the scenario reader reads it,
// and malformed files named by file and key.
#include "sim/study_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "sim/scenario.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
using test::SourcePath;

// A study file in the scenarios' folder (its base named relative to it), removed after.
class StudyFile {
 public:
  explicit StudyFile(const std::string& body, const std::string& name = "study_test.yaml")
      : path_(fs::path(::testing::TempDir()) / name) {
    std::ofstream(path_) << "base: " << SourcePath("scenarios/default.yaml") << "\n" << body;
  }
  ~StudyFile() { fs::remove(path_); }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

std::string ErrorOf(const std::string& body) {
  const StudyFile f(body);
  try {
    LoadStudyConfig(f.path());
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

std::vector<double> Numbers(const std::vector<std::string>& v) {
  std::vector<double> x;
  for (const std::string& s : v) x.push_back(std::stod(s));
  return x;
}

TEST(StudyConfig, ReadsTheRepositoryStudies) {
  for (const char* name :
       {"default_campaign", "recover_stiffness", "recover_all_offsets", "ci_small"}) {
    const StudyConfig c =
        LoadStudyConfig(SourcePath(std::string("scenarios/studies/") + name + ".yaml"));
    EXPECT_GE(c.twins, 4) << name;
    EXPECT_TRUE(c.Has(StudyJob::kCampaign)) << name;
    EXPECT_TRUE(fs::path(c.base).is_absolute()) << name;
  }
  const StudyConfig c = LoadStudyConfig(SourcePath("scenarios/studies/ci_small.yaml"));
  EXPECT_EQ(c.twins, 4);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.poses, 4);
  EXPECT_TRUE(c.Has(StudyJob::kRecover));
  EXPECT_TRUE(c.Has(StudyJob::kIdentify));
  EXPECT_EQ(c.identify_samples, 40);
  ASSERT_EQ(c.vary.size(), 6u);
  EXPECT_EQ(c.vary[0].key, "errors.joint_offsets_deg");
  EXPECT_EQ(c.vary[0].distribution.size, 7);  // from the base's list
  EXPECT_EQ(c.vary[1].distribution.size, 3);  // docking xyz
  EXPECT_EQ(c.vary[3].distribution.size, 0);  // a number
  EXPECT_EQ(c.vary[2].distribution.times, "errors.stiffness_nominal");
  EXPECT_EQ(c.vary[5].distribution.kind, StudyDistribution::Kind::kChoice);
}

TEST(StudyConfig, TwinDrawsArePureAndTheScenarioReadsThem) {
  const StudyConfig c = LoadStudyConfig(SourcePath("scenarios/studies/ci_small.yaml"));
  const TwinDraw a = DrawTwin(c, 2), again = DrawTwin(c, 2), other = DrawTwin(c, 3);
  EXPECT_EQ(a.yaml, again.yaml);
  EXPECT_NE(a.yaml, other.yaml);
  EXPECT_NE(a.scenario_seed, other.scenario_seed);
  // Another study seed, other twins.
  StudyConfig c2 = c;
  c2.seed = 8;
  EXPECT_NE(DrawTwin(c2, 2).yaml, a.yaml);

  // The scenario reader reads the draw: the values are the scenario's, its files absolute.
  const fs::path file = fs::path(::testing::TempDir()) / "study_twin.yaml";
  std::ofstream(file) << a.yaml;
  const Scenario s = LoadScenario(file.string());
  fs::remove(file);
  EXPECT_EQ(s.seed, a.scenario_seed);
  ASSERT_EQ(a.values[0].first, "errors.joint_offsets_deg");
  const std::vector<double> offsets = Numbers(a.values[0].second);
  ASSERT_EQ(offsets.size(), 7u);
  for (int i = 0; i < 7; ++i)
    EXPECT_NEAR(s.errors.joint_offsets[i], offsets[i] * M_PI / 180, 1e-12);
  const std::vector<double> xyz = Numbers(a.values[1].second);
  EXPECT_NEAR(s.errors.docking.translation().x(), xyz[0] * 1e-3, 1e-12);
  // Not varied: the base's.
  const Scenario base = LoadScenario(SourcePath("scenarios/default.yaml"));
  EXPECT_EQ(s.errors.d_errors, base.errors.d_errors);
  EXPECT_EQ(s.stiffness.k_nominal, base.stiffness.k_nominal);
  // times: the true stiffness is the drawn ratio of the nominal.
  for (int i = 0; i < 7; ++i) {
    const double ratio = s.stiffness.k_true[i] / base.stiffness.k_nominal[i];
    EXPECT_GE(ratio, 0.85);
    EXPECT_LE(ratio, 1.2);
  }
  EXPECT_NEAR(s.camera_noise.read_sigma, std::stod(a.values[3].second[0]), 1e-9);
  EXPECT_TRUE(s.mjcf_path == base.mjcf_path);
}

TEST(StudyConfig, TwinsAreDrawnFromTheBaseAsReadAtLoad) {
  const fs::path dir = fs::path(::testing::TempDir()) / "study_base_at_load";
  fs::create_directories(dir);
  std::ofstream(dir / "base.yaml") << "seed: 5\ncamera_noise: {read_sigma: 1.0}\n";
  std::ofstream(dir / "study.yaml")
      << "base: base.yaml\ntwins: 3\nvary:\n  camera_noise.read_sigma: {uniform: [0.5, 2]}\n";
  const StudyConfig c = LoadStudyConfig((dir / "study.yaml").string());
  const std::string before = DrawTwin(c, 1).yaml;
  // The base edited, then gone: the twins stay what the study read.
  std::ofstream(dir / "base.yaml") << "seed: 6\ncamera_noise: {read_sigma: 3.0, shot_gain: 1}\n";
  EXPECT_EQ(DrawTwin(c, 1).yaml, before);
  fs::remove(dir / "base.yaml");
  EXPECT_EQ(DrawTwin(c, 1).yaml, before);
  fs::remove_all(dir);
}

TEST(StudyConfig, DrawsFollowTheirDistributions) {
  const StudyFile f(
      "twins: 2000\nseed: 3\nvary_seed: false\nvary:\n"
      "  camera_noise.read_sigma: {normal: [1.5, 0.25]}\n"
      "  camera_noise.shot_gain: {uniform: [0.02, 0.1]}\n"
      "  environment.light_scale: {log_uniform: [0.5, 2.0]}\n"
      "  environment.background: {choice: [none, cluttered]}\n");
  const StudyConfig c = LoadStudyConfig(f.path());
  const int n = 2000;
  double sum = 0, sum2 = 0, log_sum = 0;
  int none = 0;
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < n; ++k) {
    const TwinDraw d = DrawTwin(c, k);
    EXPECT_EQ(d.scenario_seed, 42u);  // vary_seed: false keeps the base's
    const double x = std::stod(d.values[0].second[0]);
    sum += x;
    sum2 += x * x;
    const double u = std::stod(d.values[1].second[0]);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    const double l = std::stod(d.values[2].second[0]);
    EXPECT_GE(l, 0.5);
    EXPECT_LE(l, 2.0);
    log_sum += std::log(l);
    none += d.values[3].second[0] == "none";
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.5, 4 * 0.25 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.25, 0.02);
  EXPECT_GE(lo, 0.02);
  EXPECT_LE(hi, 0.1);
  EXPECT_LT(lo, 0.0205);
  EXPECT_GT(hi, 0.0995);
  // log-uniform: the mean of the log is the middle of the logs (0), sd of log(4)/sqrt(12).
  EXPECT_NEAR(log_sum / n, 0.0, 4 * std::log(4.0) / std::sqrt(12.0 * n));
  EXPECT_NEAR(none, n / 2, 4 * std::sqrt(n / 4.0));
}

TEST(StudyConfig, MalformedFilesNameTheFileAndKey) {
  struct Case {
    std::string body, expected;
  };
  const std::vector<Case> cases = {
      {"seed: 1\n", "twins: missing required key"},
      {"twins: 0\n", "twins: expected an integer in [1"},
      {"twins: 2\nfrobnicate: 1\n", "frobnicate"},
      {"twins: 2\njobs: [campaign, dance]\n", "jobs[1]"},
      {"twins: 2\njobs: [recover]\n", "recover needs the campaign"},
      {"twins: 2\nvary:\n  errors.joint_offsets_deg: {normal: [0, 1], uniform: [0, 1]}\n",
       "vary.errors.joint_offsets_deg: expected exactly one of"},
      {"twins: 2\nvary:\n  errors.joint_offsets_deg: {uniform: [1, 0]}\n", "lo < hi"},
      {"twins: 2\nvary:\n  errors.joint_offsets_deg: {normal: [0, -1]}\n", "sigma >= 0"},
      {"twins: 2\nvary:\n  errors.joint_offsets_deg: {log_uniform: [0, 1]}\n", "0 < lo"},
      {"twins: 2\nvary:\n  errors.docking: {normal: [0, 1]}\n", "is a map"},
      {"twins: 2\nvary:\n  errors.nothing_here: {normal: [0, 1]}\n", "give size:"},
      {"twins: 2\nvary:\n  errors.stiffness_true: {uniform: [0.9, 1.1], times: "
       "camera_noise.read_sigma}\n",
       "has 0 elements"},
      {"twins: 2\nvary:\n  seed: {uniform: [1, 9]}\n", "vary.seed"},
      {"twins: 2\nvary:\n  model.urdf: {choice: [a]}\n", "cannot vary"},
      {"twins: 2\nvary:\n  errors.joint_offsets_deg: {normal: [0, 1], bogus: 2}\n", "bogus"},
      // A key that is a list (yaml-cpp's BadConversion escaped before).
      {"twins: 2\nvary:\n  ? [errors.joint_offsets_deg]\n  : {normal: [0, 1]}\n",
       "vary: expected scenario keys, got a key that is a list"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf(c.body);
    EXPECT_NE(e.find("study_test.yaml"), std::string::npos) << c.body << " -> " << e;
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.body << " -> " << e;
  }
  // A base that is not there.
  const fs::path bad = fs::path(::testing::TempDir()) / "study_bad_base.yaml";
  std::ofstream(bad) << "base: /nonexistent/scenario.yaml\ntwins: 2\n";
  try {
    LoadStudyConfig(bad.string());
    ADD_FAILURE() << "no error";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("base: file not found"), std::string::npos) << e.what();
  }
  fs::remove(bad);
}

}  // namespace
}  // namespace twinbench
