// The identification verbs as a user runs them on the twin: tracker-log writes a log of the
// twin's arm, head and torso with the injected truth, identify recovers it (exactly without
// noise; within the figures with the default noise) and writes every output; bad
// input exits with 2 and writes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "test_paths.hpp"
#include "tools/run_twinbench.hpp"

namespace {

namespace fs = std::filesystem;

using twinbench::test::RunTwinbench;

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  return d;
}

// The last rung's parameter by name.
const nlohmann::json& Parameter(const nlohmann::json& rung, const std::string& name) {
  for (const auto& p : rung["parameters"]) {
    if (p["name"] == name) return p;
  }
  ADD_FAILURE() << "no parameter " << name;
  return rung;
}

TEST(IdentifyCli, TrackerLogWithoutNoiseIsRecoveredExactly) {
  const fs::path out = Fresh("identify_cli_exact");
  ASSERT_EQ(RunTwinbench("tracker-log " +
                         twinbench::test::SourcePath("scenarios/tracker_log_exact.yaml") +
                         " --samples 120 --out " + out.string()),
            0);
  for (const char* f : {"log.csv", "truth.json", "identify.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::string printed;
  ASSERT_EQ(RunTwinbench(
                "identify " + (out / "identify.yaml").string() + " --out " + (out / "id").string(),
                &printed),
            0)
      << printed;
  for (const char* f :
       {"identify.json", "residuals.csv", "report.html", "plots/ladder_mm.svg",
        "plots/histogram_deg.png", "plots/per_sample.svg", "twinbench_nominal_calibrated.urdf"}) {
    EXPECT_TRUE(fs::exists(out / "id" / f)) << f;
  }
  const nlohmann::json j = ReadJson(out / "id" / "identify.json");
  ASSERT_EQ(j["rungs"].size(), 4u);
  const nlohmann::json& last = j["rungs"][3];
  // MuJoCo's twin and the calibration model agree: nothing is left.
  EXPECT_LT(last["fit"]["max_mm"].get<double>(), 1e-6);
  EXPECT_LT(last["cv"]["max_mm"].get<double>(), 1e-5);
  EXPECT_GT(j["rungs"][0]["fit"]["rms_mm"].get<double>(), 1.0);
  int judged = 0;
  for (const auto& p : last["parameters"]) {
    if (!p["judged"].get<bool>()) continue;
    ++judged;
    const double v = p["value"], t = p["truth_in_rung_terms"];
    const double scale = p["group"] == "compliance" ? std::abs(t) : 1.0;
    EXPECT_NEAR(v, t, 1e-6 * scale) << p["name"];
  }
  EXPECT_GT(judged, 50);
  // The injected errors themselves (SI): what the twin's arm has that nothing else absorbs.
  const nlohmann::json truth = ReadJson(out / "truth.json")["parameters"];
  for (const std::string name : {"offset.arm2", "offset.arm3", "offset.arm4", "offset.arm5",
                                 "offset.arm6", "dh.a.arm2", "dh.d.arm3", "dh.a.arm5", "dh.d.arm6",
                                 "compliance.arm1", "compliance.arm4", "compliance.arm7"}) {
    const double t = truth[name];
    const double scale = name.rfind("compliance", 0) == 0 ? t : 1.0;
    EXPECT_NEAR(Parameter(last, name)["value"].get<double>(), t, 1e-6 * scale) << name;
  }
  EXPECT_LT(j["calibrated_urdf"]["read_back_max_error_m"].get<double>(), 1e-9);
  EXPECT_NE(printed.find("rung 4 '+ compliance'"), std::string::npos);
  std::ifstream report(out / "id" / "report.html");
  const std::string html((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("The ladder"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
}

TEST(IdentifyCli, TrackerLogWithTheDefaultNoiseMeetsTheFigures) {
  const fs::path out = Fresh("identify_cli_default");
  ASSERT_EQ(RunTwinbench("tracker-log " + twinbench::test::SourcePath("scenarios/default.yaml") +
                         " --samples 300 --out " + out.string()),
            0);
  ASSERT_EQ(RunTwinbench("identify " + (out / "identify.yaml").string() + " --out " +
                         (out / "id").string()),
            0);
  const nlohmann::json j = ReadJson(out / "id" / "identify.json");
  const nlohmann::json truth = ReadJson(out / "truth.json")["parameters"];
  const nlohmann::json& last = j["rungs"][3];
  // Offsets within 0.01 deg (joint 1's carries the docking's rz, joint 7's the target's).
  for (int i = 2; i <= 6; ++i) {
    const std::string name = "offset.arm" + std::to_string(i);
    EXPECT_NEAR(Parameter(last, name)["value"].get<double>(), truth[name].get<double>(),
                0.01 * M_PI / 180)
        << name;
  }
  // Every joint's stiffness within 3 %.
  for (int i = 1; i <= 7; ++i) {
    const std::string name = "compliance.arm" + std::to_string(i);
    const nlohmann::json& p = Parameter(last, name);
    ASSERT_TRUE(p.contains("stiffness")) << name;
    const double k_true = 1.0 / truth[name].get<double>();
    EXPECT_NEAR(p["stiffness"].get<double>(), k_true, 0.03 * k_true) << name;
  }
  // Each rung explains more, and holds on held-out samples; the last leaves the noise of
  // a mean of 10 tracker frames (0.2 mm / sqrt(10) per axis: RMS length 0.11 mm).
  for (int k = 1; k < 4; ++k) {
    EXPECT_LT(j["rungs"][k]["cv"]["rms_mm"].get<double>(),
              j["rungs"][k - 1]["cv"]["rms_mm"].get<double>());
  }
  EXPECT_NEAR(last["fit"]["rms_mm"].get<double>(), 0.2 * std::sqrt(3.0 / 10.0), 0.02);
  EXPECT_LT(last["cv"]["rms_mm"].get<double>(), 1.1 * last["fit"]["rms_mm"].get<double>());
}

TEST(IdentifyCli, BadInputExitsWithTwoAndWritesNothing) {
  const fs::path dir = Fresh("identify_cli_bad");
  fs::create_directories(dir);
  const std::string panda = twinbench::test::SourcePath("models/robots/panda.urdf");
  std::ofstream(dir / "log.csv")
      << "joint1,joint2,joint3,joint4,joint5,joint6,joint7,joint8,m.x,m.y,m.z\n"
         "0,0,0,0,0,0,0,0,1,2,3\n";
  std::ofstream(dir / "identify.yaml") << "urdf: " << panda
                                       << "\nlog: log.csv\nframes:\n  - {name: m, link: flange, "
                                          "type: point}\n";
  std::string err;
  const fs::path out = dir / "out";
  EXPECT_EQ(
      RunTwinbench("identify " + (dir / "identify.yaml").string() + " --out " + out.string(), &err),
      2);
  EXPECT_NE(err.find("bad measurement log: " + (dir / "log.csv").string() +
                     ": line 1, column 8 (joint8): 'joint8' names no actuated joint"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(out));
  // A config key that is not one.
  std::ofstream(dir / "typo.yaml") << "urdf: " << panda
                                   << "\nframes:\n  - {name: m, link: flange, "
                                      "type: point}\nfolds: 3\n";
  EXPECT_EQ(
      RunTwinbench("identify " + (dir / "typo.yaml").string() + " --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("input error: " + (dir / "typo.yaml").string()), std::string::npos) << err;
  EXPECT_NE(err.find("folds"), std::string::npos) << err;
  // A URDF that is not one.
  std::ofstream(dir / "bad.urdf") << "<robot name='x'><link name='a'/>";
  std::ofstream(dir / "urdf.yaml")
      << "urdf: bad.urdf\nlog: log.csv\nframes:\n  - {name: m, link: a, "
         "type: point}\n";
  EXPECT_EQ(
      RunTwinbench("identify " + (dir / "urdf.yaml").string() + " --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("bad URDF: " + (dir / "bad.urdf").string()), std::string::npos) << err;
  EXPECT_EQ(
      RunTwinbench("synth-log " + (dir / "urdf.yaml").string() + " --out " + out.string(), &err),
      2);
  EXPECT_FALSE(fs::exists(out));
  // A bad count of samples.
  EXPECT_EQ(RunTwinbench("tracker-log " + twinbench::test::SourcePath("scenarios/default.yaml") +
                             " --samples 0 --out " + out.string(),
                         &err),
            2);
  EXPECT_NE(err.find("--samples"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
