// Identification of any robot from files (issue 15): the measurement log written and read
// back, every malformed log, config and input named by file, line and column; the ladder
// on the Panda and the dual-arm torso against logs with a known truth (synth-log); the
// calibrated URDF read back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <sstream>

#include "core/identification/tree_simulation.hpp"
#include "sim/identify_config.hpp"
#include "sim/measurement_log.hpp"
#include "sim/urdf_tree.hpp"
#include "test_paths.hpp"
#include "tools/engine/identify_engine.hpp"
#include "tools/identify_commands.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string PandaUrdf() { return test::SourcePath("models/robots/panda.urdf"); }
std::string DualArmUrdf() { return test::SourcePath("models/robots/dual_arm_torso.urdf"); }

const std::vector<LogFrame> kPandaFrames = {{"flange_target", true}, {"elbow_marker", false}};

// A Panda problem at its truth: the target on the flange, the marker on link 4.
TreeProblem PandaProblem(const KinematicTree& tree) {
  TreeProblem p;
  p.tree = &tree;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(0.0, 0.04, 0.06);
  Eigen::Isometry3d marker = Eigen::Isometry3d::Identity();
  marker.translation() = Eigen::Vector3d(0.04, 0.04, 0.0);
  p.frames = {{"flange_target", tree.LinkIndex("flange"), true, target},
              {"elbow_marker", tree.LinkIndex("link4"), false, marker}};
  p.base.translation() = Eigen::Vector3d(1.5, 0.2, 0.3);
  return p;
}

std::vector<std::vector<std::string>> ReadCells(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

void WriteCells(const fs::path& path, const std::vector<std::vector<std::string>>& rows) {
  std::ofstream out(path);
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c) out << (c ? "," : "") << r[c];
    out << "\n";
  }
}

int ColumnOf(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c] == name) return static_cast<int>(c);
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

std::string LogError(const fs::path& path, const KinematicTree& tree,
                     const std::vector<LogFrame>& frames) {
  try {
    ReadMeasurementLog(path.string(), tree, frames);
  } catch (const MeasurementLogError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MeasurementLog, WrittenAndReadBackExactly) {
  const KinematicTree tree = LoadUrdfTree(PandaUrdf());
  const TreeProblem truth = PandaProblem(tree);
  TreeSimulationSettings sim;
  sim.samples = 40;
  sim.sigma_t = 0.2e-3;
  sim.sigma_rot = 0.1 * kDeg;
  sim.occlusion = 0.4;
  sim.effort_sigma = 0.05;
  const std::vector<TreeSample> samples = SimulateTreeSamples(truth, {}, Eigen::VectorXd(), sim);
  const fs::path dir = TempDir("log_roundtrip");
  std::vector<std::string> names;
  std::vector<double> times;
  for (int s = 0; s < sim.samples; ++s) {
    names.push_back("pose" + std::to_string(s));
    times.push_back(0.01 * s + 1.0 / 3.0);
  }
  std::vector<bool> efforts(7, false);
  efforts[1] = efforts[3] = true;
  WriteMeasurementLog((dir / "log.csv").string(), tree, kPandaFrames, samples, efforts, names,
                      times);
  const MeasurementLog log = ReadMeasurementLog((dir / "log.csv").string(), tree, kPandaFrames);
  ASSERT_EQ(log.samples.size(), samples.size());
  EXPECT_EQ(log.unseen, 0);
  EXPECT_EQ(log.effort_logged, efforts);
  int occluded = 0;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    EXPECT_EQ(log.names[s], names[s]);
    EXPECT_EQ(log.times[s], times[s]);
    EXPECT_EQ(log.lines[s], static_cast<int>(s) + 2);
    EXPECT_EQ(log.samples[s].q, samples[s].q);  // 17 significant digits: exact
    EXPECT_EQ(log.samples[s].effort[1], samples[s].effort[1]);
    EXPECT_TRUE(std::isnan(log.samples[s].effort[0]));
    for (std::size_t f = 0; f < kPandaFrames.size(); ++f) {
      ASSERT_EQ(log.samples[s].measured[f].has_value(), samples[s].measured[f].has_value());
      if (!samples[s].measured[f]) {
        ++occluded;
        continue;
      }
      EXPECT_LT((log.samples[s].measured[f]->matrix() - samples[s].measured[f]->matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-15);
    }
  }
  EXPECT_GT(occluded, 5);  // empty cells were written and read as not seen
}

// The writer writes the text whole or says why not: a full device is an error naming the
// file and the reason (its last buffer is written when the file is closed, and checked).
TEST(MeasurementLog, WritesItsTextOrNamesTheFileAndTheReason) {
  const KinematicTree tree = LoadUrdfTree(PandaUrdf());
  TreeSimulationSettings sim;
  sim.samples = 3;
  const std::vector<TreeSample> samples =
      SimulateTreeSamples(PandaProblem(tree), {}, Eigen::VectorXd(), sim);
  const fs::path file = TempDir("log_write") / "log.csv";
  const std::vector<bool> efforts(7, true);
  WriteMeasurementLog(file.string(), tree, kPandaFrames, samples, efforts);
  std::ifstream in(file);
  const std::string written((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(written, MeasurementLogText(tree, kPandaFrames, samples, efforts));
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  try {
    WriteMeasurementLog("/dev/full", tree, kPandaFrames, samples, efforts);
    ADD_FAILURE() << "writing to /dev/full did not fail";
  } catch (const MeasurementLogError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: cannot write: No space left on device"),
              std::string::npos)
        << e.what();
  }
}

TEST(MeasurementLog, EveryMalformedLogNamesFileLineColumnAndProblem) {
  const KinematicTree tree = LoadUrdfTree(PandaUrdf());
  const TreeProblem truth = PandaProblem(tree);
  TreeSimulationSettings sim;
  sim.samples = 3;
  const std::vector<TreeSample> samples = SimulateTreeSamples(truth, {}, Eigen::VectorXd(), sim);
  const fs::path dir = TempDir("log_malformed");
  const fs::path good = dir / "good.csv";
  WriteMeasurementLog(good.string(), tree, kPandaFrames, samples, std::vector<bool>(7, true));
  const auto rows = ReadCells(good);
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string>& header = rows[0];
  struct Case {
    std::string name;
    std::function<void(std::vector<std::vector<std::string>>&)> edit;
    std::string expected;
  };
  auto set = [&](int row, const std::string& column, const std::string& value) {
    return
        [=](std::vector<std::vector<std::string>>& r) { r[row][ColumnOf(r[0], column)] = value; };
  };
  auto drop = [&](const std::string& column) {
    return [=](std::vector<std::vector<std::string>>& r) {
      const int c = ColumnOf(r[0], column);
      for (auto& row : r) row.erase(row.begin() + c);
    };
  };
  const int j2 = ColumnOf(header, "joint2") + 1;
  const std::vector<Case> cases = {
      {"unknown column", set(0, "joint3", "joint9"),
       "line 1, column " + std::to_string(j2 + 1) +
           " (joint9): 'joint9' names no actuated joint of the URDF and no measured frame "
           "(frames: flange_target, elbow_marker)"},
      {"fixed joint column", set(0, "joint3", "flange_fixed"),
       "(flange_fixed): joint 'flange_fixed' is fixed; only actuated joints have a column"},
      {"effort of no joint", set(0, "joint3.effort", "wrist.effort"),
       "'wrist' is no actuated joint of the URDF"},
      {"missing joint", drop("joint3"), "line 1: no column for the actuated joint 'joint3'"},
      {"missing frame axis", drop("elbow_marker.z"),
       "no column 'elbow_marker.z' for the measured frame 'elbow_marker'"},
      {"target without orientation", drop("flange_target.qw"),
       "no column 'flange_target.qw': the frame 'flange_target' is a 6-D target"},
      {"duplicate column", set(0, "joint4", "joint2"), "column 'joint2' twice"},
      {"bad frame field", set(0, "elbow_marker.z", "elbow_marker.w"),
       "'w' is no field of a measured frame"},
      {"not a number", set(2, "joint2", "abc"),
       "line 3, column " + std::to_string(j2) + " (joint2): 'abc' is not a number"},
      {"NaN", set(1, "joint2", "nan"),
       "line 2, column " + std::to_string(j2) + " (joint2): 'nan' is not a finite number"},
      {"trailing garbage", set(1, "elbow_marker.x", "0.5m"),
       "(elbow_marker.x): '0.5m' is not a number"},
      {"empty joint cell", set(3, "joint2", ""),
       "line 4, column " + std::to_string(j2) +
           " (joint2): empty: every actuated joint needs a value"},
      {"partly seen frame", set(1, "flange_target.qx", ""),
       "line 2: frame 'flange_target' has 6 of its 7 cells"},
      {"bad quaternion", set(1, "flange_target.qw", "3"),
       "line 2: frame 'flange_target': quaternion of norm"},
      {"row too long", [](std::vector<std::vector<std::string>>& r) { r[2].push_back("1"); },
       "line 3: " + std::to_string(header.size() + 1) + " cells for " +
           std::to_string(header.size()) + " columns"},
      {"empty file", [](std::vector<std::vector<std::string>>& r) { r.clear(); },
       "no header line (the file is empty)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto r = rows;
    c.edit(r);
    const fs::path bad = dir / "bad.csv";
    WriteCells(bad, r);
    const std::string error = LogError(bad, tree, kPandaFrames);
    EXPECT_EQ(error.rfind(bad.string() + ": ", 0), 0u) << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
  }
  // A point frame with orientation columns, a mimic joint's column, a missing file.
  {
    const std::vector<LogFrame> points = {{"flange_target", false}, {"elbow_marker", false}};
    EXPECT_NE(LogError(good, tree, points).find("the frame 'flange_target' is a point"),
              std::string::npos);
    const KinematicTree dual = LoadUrdfTree(DualArmUrdf());
    std::ofstream(dir / "mimic.csv") << "torso_pitch3a\n0\n";
    EXPECT_NE(LogError(dir / "mimic.csv", dual, {})
                  .find("(torso_pitch3a): joint 'torso_pitch3a' is a mimic of 'torso_pitch1': its "
                        "position follows"),
              std::string::npos);
    EXPECT_NE(LogError(dir / "none.csv", tree, kPandaFrames).find("none.csv: cannot open"),
              std::string::npos);
  }
  // Comments, blank lines and a row in which nothing is seen are fine; that row is counted.
  {
    auto r = rows;
    for (const char* f :
         {"flange_target.x", "flange_target.y", "flange_target.z", "flange_target.qx",
          "flange_target.qy", "flange_target.qz", "flange_target.qw", "elbow_marker.x",
          "elbow_marker.y", "elbow_marker.z"}) {
      r[2][ColumnOf(r[0], f)] = "";
    }
    WriteCells(dir / "unseen.csv", r);
    std::ofstream(dir / "unseen.csv", std::ios::app) << "# a comment\n\n";
    const MeasurementLog log =
        ReadMeasurementLog((dir / "unseen.csv").string(), tree, kPandaFrames);
    EXPECT_EQ(log.samples.size(), 2u);
    EXPECT_EQ(log.unseen, 1);
    EXPECT_EQ(log.lines, (std::vector<int>{2, 4}));
  }
}

// A config beside the Panda's URDF, with `extra` appended.
fs::path WriteConfig(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "identify.yaml";
  std::ofstream(p) << "urdf: " << PandaUrdf() << "\n" << body;
  return p;
}

const char* kPandaFramesYaml =
    "frames:\n"
    "  - {name: flange_target, link: flange, type: pose, offset: {xyz_mm: [0, 40, 60]}}\n"
    "  - {name: elbow_marker, link: link4, type: point, offset: {xyz_mm: [40, 40, 0]}}\n";

std::string ConfigError(const fs::path& path) {
  try {
    LoadIdentifyConfig(path.string());
  } catch (const YamlError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(IdentifyConfig, ReadsEveryKeyAndNamesBadOnes) {
  const fs::path dir = TempDir("identify_config");
  {
    const fs::path p = WriteConfig(
        dir,
        std::string(kPandaFramesYaml) +
            "base_guess: {xyz_mm: [1500, 200, 300], rpy_deg: [0, 0, 90]}\n"
            "noise: {sigma_mm: 0.3, sigma_deg: 0.2, estimate: estimated}\n"
            "loads: {torques: gravity, gravity_mps2: [0, 0, -9.8], payload: {link: flange, "
            "mass_kg: 2, com_mm: [0, 0, 50]}}\n"
            "ladder:\n  - {name: a, add: [base, frames]}\n"
            "  - {name: b, add: [joint_offsets, {group: compliance, joints: [joint2, joint4]}]}\n"
            "priors: {dh: {length_mm: 1, angle_deg: 0.5}}\n"
            "cross_validation: {folds: 4, seed: 7}\n"
            "fit: {huber_sigmas: 2, outlier_sigmas: 6, max_iterations: 50, threads: 1}\n");
    const IdentifyConfig c = LoadIdentifyConfig(p.string());
    EXPECT_EQ(c.urdf_path, PandaUrdf());
    ASSERT_EQ(c.frames.size(), 2u);
    EXPECT_TRUE(c.frames[0].pose);
    EXPECT_NEAR(c.frames[1].offset.translation().x(), 0.04, 1e-15);
    ASSERT_TRUE(c.base_guess.has_value());
    EXPECT_NEAR(c.base_guess->translation().x(), 1.5, 1e-12);
    EXPECT_NEAR(c.settings.sigma_t, 0.3e-3, 1e-15);
    EXPECT_TRUE(c.settings.estimate_noise);
    EXPECT_EQ(c.payload_link, "flange");
    EXPECT_NEAR(c.payload_com.z(), 0.05, 1e-15);
    ASSERT_EQ(c.ladder.size(), 2u);
    EXPECT_EQ(c.ladder[1].add[1].joints, (std::vector<std::string>{"joint2", "joint4"}));
    ASSERT_EQ(c.priors.size(), 1u);
    EXPECT_NEAR(c.priors[0].second.angle, 0.5 * kDeg, 1e-15);
    EXPECT_EQ(c.settings.folds, 4);
    EXPECT_EQ(c.settings.seed, 7u);
    EXPECT_EQ(c.settings.outlier_sigmas, 6.0);
  }
  struct Case {
    std::string body, expected;
  };
  const std::vector<Case> cases = {
      {std::string(kPandaFramesYaml) + "bogus: 1\n", "bogus"},
      {"frames:\n  - {name: t, link: flange, type: cube}\n",
       "frames[0].type: expected pose or point"},
      {"frames:\n  - {name: 't.x', link: flange, type: point}\n",
       "frames[0].name: expected a name"},
      {"frames:\n  - {name: m, link: flange, type: point, offset: {xyz_mm: [0, 0, 0], rpy_deg: "
       "[0, 10, 0]}}\n",
       "a point has no orientation"},
      {"frames: []\n", "frames: expected at least one measured frame"},
      {std::string(kPandaFramesYaml) + "ladder:\n  - {name: a, add: [base, bogus]}\n",
       "ladder[0].add[1]: expected a parameter group (base, frames, joint_offsets, dh, origins, "
       "compliance)"},
      {std::string(kPandaFramesYaml) +
           "ladder:\n  - {name: a, add: [base]}\n  - {name: b, add: [base]}\n",
       "group base is in an earlier rung already"},
      {std::string(kPandaFramesYaml) +
           "ladder:\n  - {name: a, add: [{group: base, joints: [j]}]}\n",
       "base takes no joints"},
      {std::string(kPandaFramesYaml) + "cross_validation: {folds: 1}\n",
       "expected 0 (none) or at least 2 folds"},
      {std::string(kPandaFramesYaml) + "noise: {sigma_mm: -1}\n", "noise.sigma_mm"},
      {std::string(kPandaFramesYaml) + "loads: {torques: guessed}\n", "loads.torques"},
      {std::string(kPandaFramesYaml) + "log: missing.csv\n", "log: file not found"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    const fs::path p = WriteConfig(dir, c.body);
    const std::string error = ConfigError(p);
    EXPECT_EQ(error.rfind(p.string(), 0), 0u) << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
  }
}

// A synth-log of a config (its log, truth and identify.yaml in `out`).
fs::path SynthLog(const fs::path& config, const fs::path& out, int samples, double noise_mm,
                  double noise_deg, unsigned seed) {
  SynthLogOptions o;
  o.config = config.string();
  o.out_dir = out.string();
  o.samples = samples;
  o.seed = seed;
  o.noise_mm = noise_mm;
  o.noise_deg = noise_deg;
  EXPECT_EQ(RunSynthLog(o), 0);
  return out / "identify.yaml";
}

std::string InputError(const fs::path& config, const std::string& log = "") {
  try {
    const IdentifyInputs in = LoadIdentifyInputs(config.string(), log);
    RunIdentify(in);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(IdentifyInputs, WhatDoesNotFitTogetherIsNamed) {
  const fs::path dir = TempDir("identify_inputs");
  const fs::path good =
      SynthLog(WriteConfig(dir, kPandaFramesYaml), dir / "synth", 40, 0.2, 0.1, 3);
  const std::string log = (dir / "synth" / "log.csv").string();
  EXPECT_NE(InputError(WriteConfig(dir, kPandaFramesYaml)).find("no measurement log: name one"),
            std::string::npos);
  const std::string bad_link =
      "log: " + log + "\nframes:\n  - {name: flange_target, link: hand, type: pose}\n";
  EXPECT_NE(InputError(WriteConfig(dir, bad_link)).find("frames[0].link: no link 'hand' in "),
            std::string::npos);
  EXPECT_NE(InputError(WriteConfig(dir, std::string(kPandaFramesYaml) + "log: " + log +
                                            "\nladder:\n  - {name: a, add: [base, {group: "
                                            "joint_offsets, joints: [joint8]}]}\n"))
                .find("ladder[0].add[1].joints: no joint 'joint8'"),
            std::string::npos);
  EXPECT_NE(InputError(WriteConfig(dir, std::string(kPandaFramesYaml) + "log: " + log +
                                            "\nloads: {torques: measured}\n"))
                .find("no effort column, but the compliance is to be fitted on measured torques"),
            std::string::npos);
  // A frame the config names that the log has no column for.
  EXPECT_NE(InputError(WriteConfig(dir, std::string(kPandaFramesYaml) +
                                            "  - {name: wrist_marker, link: link6, type: point}\n" +
                                            "log: " + log + "\n"))
                .find("no column 'wrist_marker.x' for the measured frame 'wrist_marker'"),
            std::string::npos);
  // Fewer measurements than parameters.
  {
    auto rows = ReadCells(log);
    rows.resize(3);
    WriteCells(dir / "short.csv", rows);
    const std::string e = InputError(good, (dir / "short.csv").string());
    EXPECT_NE(e.find("short.csv: "), std::string::npos) << e;
    EXPECT_NE(e.find("residuals for 15 parameters"), std::string::npos) << e;
  }
  // A URDF that does not parse; a mimic cycle.
  {
    std::ofstream(dir / "broken.urdf") << "<robot name='x'><link name='a'/><joint name='j' "
                                          "type='revolute'><parent link='a'/></joint></robot>";
    std::ofstream(dir / "broken.yaml") << "urdf: broken.urdf\n"
                                       << kPandaFramesYaml << "log: " << log << "\n";
    const std::string e = InputError(dir / "broken.yaml");
    EXPECT_NE(e.find("broken.urdf"), std::string::npos) << e;
    std::ifstream in(DualArmUrdf());
    std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "<mimic joint=\"torso_pitch1\"";
    ASSERT_NE(xml.find(from), std::string::npos);
    xml.replace(xml.find(from), from.size(), "<mimic joint=\"torso_pitch3b\"");
    const std::string from2 = "<mimic joint=\"torso_pitch2\"";
    ASSERT_NE(xml.find(from2), std::string::npos);
    xml.replace(xml.find(from2), from2.size(), "<mimic joint=\"torso_pitch3a\"");
    std::ofstream(dir / "cycle.urdf") << xml;
    std::ofstream(dir / "cycle.yaml") << "urdf: cycle.urdf\nframes:\n  - {name: t, link: "
                                         "left_flange, type: pose}\nlog: "
                                      << log << "\n";
    const std::string c = InputError(dir / "cycle.yaml");
    EXPECT_NE(c.find("cycle.urdf"), std::string::npos) << c;
    EXPECT_NE(c.find("mimic"), std::string::npos) << c;
  }
}

// Every judged estimate of a rung is within `sigmas` standard errors (plus `floor`, SI;
// relative for the compliance) of the truth in the rung's terms; returns how many were
// judged.
int ExpectTruthRecovered(const IdentifyResult& r, int rung, double sigmas, double floor) {
  int judged = 0;
  const RungResult& fit = r.identification.rungs[rung];
  for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
    const TreeEstimate& e = fit.parameters[i];
    const EstimateTruth& t = r.truth[rung][i];
    if (!t.judged) continue;
    ++judged;
    const double scale = e.parameter.group == TreeGroup::kCompliance ? std::abs(t.projected) : 1.0;
    EXPECT_LE(std::abs(e.value - t.projected), sigmas * e.standard_error + floor * scale)
        << e.parameter.name << " estimate " << e.value << " +- " << e.standard_error
        << " truth in the rung's terms " << t.projected << " (injected " << t.value << ")";
  }
  return judged;
}

// The estimates whose truth in the rung's terms is the injected value itself within
// `tolerance` (they absorb nothing) equal it within `tolerance` too (SI; relative for the
// compliance); returns how many.
int ExpectInjectedRecovered(const IdentifyResult& r, int rung, double tolerance) {
  int direct = 0;
  const RungResult& fit = r.identification.rungs[rung];
  for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
    const TreeEstimate& e = fit.parameters[i];
    const EstimateTruth& t = r.truth[rung][i];
    const double scale = e.parameter.group == TreeGroup::kCompliance ? std::abs(t.value) : 1.0;
    if (!t.judged || !t.known || std::abs(t.projected - t.value) > tolerance * scale) {
      continue;
    }
    ++direct;
    EXPECT_LE(std::abs(e.value - t.value), tolerance * scale) << e.parameter.name;
  }
  return direct;
}

TEST(IdentifyLadder, PandaRecoversTheTruthExactlyWithoutNoiseAndWithinItsErrorsWithNoise) {
  const fs::path dir = TempDir("identify_panda");
  const fs::path config = test::SourcePath("scenarios/identify/panda.yaml");
  {
    const IdentifyInputs in =
        LoadIdentifyInputs(SynthLog(config, dir / "exact", 150, 0, 0, 5).string());
    const IdentifyResult r = RunIdentify(in);
    EXPECT_GT(ExpectTruthRecovered(r, 3, 0.0, 1e-9), 30);
    EXPECT_GT(ExpectInjectedRecovered(r, 3, 1e-9), 20);
    EXPECT_LT(r.identification.rungs[3].fit.max_t, 1e-9);
    EXPECT_LT(r.identification.rungs[3].cv.max_t, 1e-8);
    EXPECT_LT(r.urdf_check_t, 1e-9);
    EXPECT_LT(r.urdf_check_r, 1e-9);
  }
  const IdentifyInputs in =
      LoadIdentifyInputs(SynthLog(config, dir / "noisy", 300, 0.2, 0.1, 6).string());
  const IdentifyResult r = RunIdentify(in);
  const auto& rungs = r.identification.rungs;
  ASSERT_EQ(rungs.size(), 4u);
  // Each rung explains more, on the fit and on held-out samples; the last one leaves the
  // tracker's noise (a 3-D residual of 0.2 mm per axis has an RMS length of 0.35 mm).
  for (int k = 1; k < 4; ++k) {
    EXPECT_LT(rungs[k].fit.rms_t, rungs[k - 1].fit.rms_t) << k;
    EXPECT_LT(rungs[k].cv.rms_t, rungs[k - 1].cv.rms_t) << k;
  }
  EXPECT_NEAR(rungs[3].fit.rms_t, 0.2e-3 * std::sqrt(3.0), 0.04e-3);
  EXPECT_NEAR(rungs[3].fit.rms_r, 0.1 * kDeg * std::sqrt(3.0), 0.02 * kDeg);
  EXPECT_LT(rungs[3].cv.rms_t, 1.1 * rungs[3].fit.rms_t);
  EXPECT_GT(rungs[0].fit.rms_t, 5 * rungs[3].fit.rms_t);
  EXPECT_GT(ExpectTruthRecovered(r, 3, 4.0, 0.0), 30);
  // The Panda's confounds: joint 1's offset with the base's rz, joint 7's with the flange
  // target's, and the DH rows of joint 1 with the base.
  for (const TreeEstimate& e : rungs[3].parameters) {
    if (e.parameter.name == "offset.joint1" || e.parameter.name == "offset.joint7" ||
        e.parameter.name == "dh.d.joint1") {
      EXPECT_FALSE(e.identifiable) << e.parameter.name;
      EXPECT_FALSE(e.coupled_with.empty()) << e.parameter.name;
    }
  }
  EXPECT_LT(r.urdf_check_t, 1e-9);
}

TEST(IdentifyLadder, DualArmTorsoWithItsCoupledPassiveJoint) {
  const fs::path dir = TempDir("identify_dual");
  const fs::path config = test::SourcePath("scenarios/identify/dual_arm_torso.yaml");
  const IdentifyInputs exact =
      LoadIdentifyInputs(SynthLog(config, dir / "exact", 150, 0, 0, 8).string());
  // The passive joint is no variable of the log: 19 actuated joints.
  EXPECT_EQ(exact.tree->NumVariables(), 19);
  const IdentifyResult r = RunIdentify(exact);
  // Parameters within the identifiability tolerance (1e-3) of the span of others are
  // dropped: their truth leaves a few micrometres the rung cannot fit (on the Panda every
  // dropped parameter is an exact confound and nothing is left).
  EXPECT_GT(ExpectTruthRecovered(r, 3, 0.0, 1e-9), 80);
  EXPECT_GT(ExpectInjectedRecovered(r, 3, 1e-6), 40);
  EXPECT_LT(r.identification.rungs[3].fit.max_t, 1e-5);
  EXPECT_LT(r.urdf_check_t, 1e-9);
  // The torso pitch joints' offsets move both arms and the head: identifiable.
  bool pitch2 = false;
  for (const TreeEstimate& e : r.identification.rungs[3].parameters) {
    if (e.parameter.name == "offset.torso_pitch2") pitch2 = e.identifiable;
  }
  EXPECT_TRUE(pitch2);
  const IdentifyResult noisy =
      RunIdentify(LoadIdentifyInputs(SynthLog(config, dir / "noisy", 300, 0.2, 0.1, 9).string()));
  EXPECT_GT(ExpectTruthRecovered(noisy, 3, 4.0, 0.0), 80);
  EXPECT_LT(noisy.identification.rungs[3].cv.rms_t, 0.45e-3);
}

TEST(CalibratedUrdf, ReadBackReproducesTheFitAndKeepsEverythingElse) {
  const fs::path dir = TempDir("identify_urdf");
  const IdentifyInputs in = LoadIdentifyInputs(
      SynthLog(test::SourcePath("scenarios/identify/panda.yaml"), dir, 120, 0.2, 0.1, 11).string());
  const IdentifyResult r = RunIdentify(in);
  const KinematicTree back = ParseUrdfTree(r.calibrated_urdf, "calibrated");
  const KinematicTree& fit = *r.calibrated;
  // The same tree: joints, links (the frames added), origins to 1e-15, inertials, limits.
  ASSERT_EQ(back.joints().size(), fit.joints().size());
  ASSERT_EQ(back.links().size(), in.tree->links().size() + 2);
  for (const TreeJoint& j : fit.joints()) {
    const TreeJoint& b = back.joints()[back.JointIndex(j.name)];
    EXPECT_LT((b.origin.matrix() - j.origin.matrix()).cwiseAbs().maxCoeff(), 1e-15) << j.name;
    EXPECT_EQ(b.lower, j.lower);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int s = 0; s < 20; ++s) {
    Eigen::VectorXd q(7);
    for (int v = 0; v < 7; ++v) q[v] = u(rng);
    for (const std::string& link : r.frame_links) {
      EXPECT_LT((back.LinkPose(back.LinkIndex(link), q).matrix() -
                 fit.LinkPose(fit.LinkIndex(link), q).matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12);
    }
    EXPECT_LT((back.GravityLoad(q, Eigen::Vector3d(0, 0, -9.81)) -
               in.tree->GravityLoad(q, Eigen::Vector3d(0, 0, -9.81)))
                  .norm(),
              0.5);  // the inertials kept (the corrected origins move the masses a little)
  }
  EXPECT_NE(r.calibrated_urdf.find("Calibrated by twinbench identify"), std::string::npos);
  EXPECT_NE(r.calibrated_urdf.find("<inertial>"), std::string::npos);
  EXPECT_NE(r.calibrated_urdf.find("Joint stiffness (URDF cannot hold it): joint2 "),
            std::string::npos);
}

}  // namespace
}  // namespace twinbench
