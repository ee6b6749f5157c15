// Record and replay as a user runs them: the twin's campaign recorded as a dataset and
// replayed gives the live campaign's pose records, bit for bit but for times; a bad dataset
// exits with 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "sim/urdf_tree.hpp"
#include "test_paths.hpp"
#include "tools/engine/schema.hpp"
#include "tools/golden.hpp"
#include "tools/run_twinbench.hpp"

namespace {

namespace fs = std::filesystem;

using twinbench::test::RunTwinbench;

using twinbench::WithoutTimes;

std::map<int, nlohmann::json> Poses(const fs::path& jsonl) {
  std::map<int, nlohmann::json> out;
  std::ifstream in(jsonl);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    out[j["pose"].get<int>()] = WithoutTimes(j);
  }
  return out;
}

TEST(DatasetCli, ARecordedCampaignReplaysToTheLiveCampaignsRecords) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "dataset_cli";
  fs::remove_all(tmp);
  const std::string scenario = twinbench::test::SourcePath("scenarios/default.yaml");
  const std::string model = (tmp / "model").string();
  ASSERT_EQ(RunTwinbench("build-model " + scenario + " --out " + model), 0);
  // 8 poses: the tracker sees two of them (poses 6 and 7).
  const std::string common = scenario + " --poses 8 --model " + model;
  ASSERT_EQ(RunTwinbench("campaign " + common + " --out " + (tmp / "live").string()), 0);
  ASSERT_EQ(RunTwinbench("record " + common + " --out " + (tmp / "dataset").string()), 0);
  for (const char* f : {"dataset.yaml", "samples/pose_00000/left.png",
                        "samples/pose_00000/right.png", "samples/pose_00000/joints.json",
                        "samples/pose_00000/truth.json", "samples/pose_00007/tracker.json"}) {
    EXPECT_TRUE(fs::exists(tmp / "dataset" / f)) << f;
  }
  std::string printed;
  ASSERT_EQ(RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " +
                             (tmp / "dataset").string() + " --out " + (tmp / "replay").string(),
                         &printed),
            0)
      << printed;
  const auto live = Poses(tmp / "live" / "poses.jsonl");
  const auto replay = Poses(tmp / "replay" / "poses.jsonl");
  ASSERT_EQ(live.size(), 8u);
  ASSERT_EQ(replay.size(), 8u);
  int seen = 0;
  for (const auto& [pose, record] : live) {
    ASSERT_TRUE(replay.count(pose)) << pose;
    EXPECT_EQ(record, replay.at(pose)) << "pose " << pose;
    seen += record["tracker"]["seen"].get<bool>();
  }
  EXPECT_GE(seen, 1);  // the tracker's replay is compared too
  // The evaluation is the same (the run's times and the calibration's log aside).
  std::ifstream ls(tmp / "live" / "summary.json"), rs(tmp / "replay" / "summary.json");
  nlohmann::json l = nlohmann::json::parse(ls), r = nlohmann::json::parse(rs);
  EXPECT_FALSE(r["tracker"].contains("calibration"));  // the replay calibrated nothing
  for (auto* j : {&l, &r}) {
    j->erase("run");
    j->erase("wall_s");
    (*j)["tracker"].erase("calibration");
  }
  EXPECT_EQ(WithoutTimes(l), WithoutTimes(r));
  // A live campaign does not resume a replay's poses (nor a replay a live one's).
  EXPECT_EQ(
      RunTwinbench("campaign " + common + " --resume --out " + (tmp / "replay").string(), &printed),
      1);
  EXPECT_NE(printed.find("its poses were made with another dataset than this run's"),
            std::string::npos)
      << printed;
  // A broken copy stops before anything is written: an image missing in the 6th sample, or
  // the joints of the 4th.
  for (const char* file : {"samples/pose_00005/right.png", "samples/pose_00003/joints.json"}) {
    const fs::path broken = tmp / "broken";
    fs::remove_all(broken);
    fs::copy(tmp / "dataset", broken, fs::copy_options::recursive);
    fs::remove(broken / file);
    EXPECT_EQ(RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " +
                               broken.string() + " --out " + (tmp / "broken_out").string(),
                           &printed),
              2)
        << file;
    EXPECT_NE(printed.find("bad dataset: " + broken.string()), std::string::npos) << printed;
    EXPECT_FALSE(fs::exists(tmp / "broken_out")) << file;
  }
  // A PNG that does not decode stops the replay with exit 2 when it gets there, naming the
  // file; with --skip-bad-samples it and a sample without its right image are skipped with
  // a warning, counted in the summary and the report, and the rest replay as before.
  {
    const fs::path bad = tmp / "bad_samples";
    fs::remove_all(bad);
    fs::copy(tmp / "dataset", bad, fs::copy_options::recursive);
    std::ofstream(bad / "samples/pose_00002/left.png") << "not a PNG";
    EXPECT_EQ(RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " +
                               bad.string() + " --out " + (tmp / "bad_out").string(),
                           &printed),
              2);
    EXPECT_NE(printed.find("sample pose_00002: left.png"), std::string::npos) << printed;
    fs::remove(bad / "samples/pose_00005/right.png");
    fs::remove_all(tmp / "bad_out");
    ASSERT_EQ(
        RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " + bad.string() +
                         " --skip-bad-samples --out " + (tmp / "bad_out").string(),
                     &printed),
        0)
        << printed;
    EXPECT_NE(printed.find("warning: skipped a bad sample: " + bad.string() +
                           ": sample pose_00005: right.png: missing"),
              std::string::npos)
        << printed;
    EXPECT_NE(printed.find("2 bad samples skipped"), std::string::npos) << printed;
    const auto kept = Poses(tmp / "bad_out" / "poses.jsonl");
    ASSERT_EQ(kept.size(), 6u);
    for (const auto& [pose, rec] : kept) EXPECT_EQ(rec, replay.at(pose)) << pose;
    std::ifstream ks(tmp / "bad_out" / "summary.json");
    const nlohmann::json k = nlohmann::json::parse(ks);
    EXPECT_EQ(k["poses"], 6);
    ASSERT_EQ(k["skipped_samples"].size(), 2u);
    EXPECT_EQ(k["skipped_samples"][0]["pose"], 2);
    EXPECT_NE(k["skipped_samples"][0]["reason"].get<std::string>().find("left.png"),
              std::string::npos);
    EXPECT_EQ(k["skipped_samples"][1]["pose"], 5);
    EXPECT_EQ(twinbench::ToJson(twinbench::ReadCampaignResult(tmp / "bad_out" /
                                                              "summary.json"))["skipped_samples"],
              k["skipped_samples"]);
    std::ifstream report(tmp / "bad_out" / "report.html");
    const std::string html((std::istreambuf_iterator<char>(report)),
                           std::istreambuf_iterator<char>());
    EXPECT_NE(html.find("Samples skipped: 2"), std::string::npos);
    // Every sample bad: nothing to replay, exit 2.
    for (const auto& e : fs::directory_iterator(bad / "samples")) fs::remove(e.path() / "left.png");
    EXPECT_EQ(
        RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " + bad.string() +
                         " --skip-bad-samples --out " + (tmp / "bad_out2").string(),
                     &printed),
        2);
    EXPECT_NE(printed.find("every one of its 8 samples is bad"), std::string::npos) << printed;
  }
  // Without the truth (a real robot's recording): the same measurements, nothing of the
  // truth in the records, the verdict on what can be judged, and the report says so.
  {
    const fs::path blind = tmp / "blind";
    fs::remove_all(blind);
    fs::copy(tmp / "dataset", blind, fs::copy_options::recursive);
    for (const auto& e : fs::directory_iterator(blind / "samples"))
      fs::remove(e.path() / "truth.json");
    ASSERT_EQ(RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " +
                               blind.string() + " --out " + (tmp / "blind_out").string(),
                           &printed),
              0)
        << printed;
    EXPECT_NE(printed.find("no truth (the recording has no truth.json)"), std::string::npos);
    const auto blind_poses = Poses(tmp / "blind_out" / "poses.jsonl");
    ASSERT_EQ(blind_poses.size(), 8u);
    for (const auto& [pose, rec] : blind_poses) {
      EXPECT_FALSE(rec.contains("T_sensor_tcp_true")) << pose;
      EXPECT_FALSE(rec["joints"].contains("true_link_deg")) << pose;
      // The measurement does not depend on the truth.
      EXPECT_EQ(rec["methods"]["fk-icp"]["error"], replay.at(pose)["methods"]["fk-icp"]["error"]);
      EXPECT_EQ(rec["T_sensor_tcp_fk"], replay.at(pose)["T_sensor_tcp_fk"]);
    }
    std::ifstream bs(tmp / "blind_out" / "summary.json");
    const nlohmann::json b = nlohmann::json::parse(bs);
    EXPECT_EQ(b["truth"], false);
    EXPECT_FALSE(b.contains("true_bounds"));
    EXPECT_EQ(b["methods"]["fk-icp"]["bounds"], r["methods"]["fk-icp"]["bounds"]);
    EXPECT_FALSE(b["methods"]["fk-icp"].contains("kept_but_wrong"));
    EXPECT_FALSE(b["methods"]["fk-icp"]["not_judged"].empty());
    std::ifstream report(tmp / "blind_out" / "report.html");
    const std::string html((std::istreambuf_iterator<char>(report)),
                           std::istreambuf_iterator<char>());
    EXPECT_NE(html.find("Checks against the truth: absent"), std::string::npos);
  }
  // Real cameras: the same poses recorded through distorted lenses with the right camera
  // turned, declared in dataset.yaml; the replay rectifies them and registers as well as
  // the undistorted twin (mean registration error within 10 %).
  ASSERT_EQ(
      RunTwinbench("record " + common + " --out " + (tmp / "distorted").string() +
                   " --distortion -0.12 0.08 4e-4 -3e-4 -0.01 --right-rotation-deg 0.3 -0.4 0.25"),
      0);
  ASSERT_EQ(
      RunTwinbench("campaign " + scenario + " --model " + model + " --dataset " +
                       (tmp / "distorted").string() + " --out " + (tmp / "rectified").string(),
                   &printed),
      0)
      << printed;
  EXPECT_NE(printed.find("cameras rectified (distortion plumb_bob / plumb_bob)"),
            std::string::npos);
  auto mean_error = [](const std::map<int, nlohmann::json>& poses, const char* key) {
    double sum = 0.0;
    for (const auto& [pose, rec] : poses)
      sum += rec["methods"]["fk-icp"]["registration_error"][key].get<double>();
    return sum / poses.size();
  };
  const auto rectified = Poses(tmp / "rectified" / "poses.jsonl");
  ASSERT_EQ(rectified.size(), 8u);
  for (const char* key : {"e_t_mm", "e_theta_deg"}) {
    RecordProperty(std::string("undistorted_") + key, std::to_string(mean_error(replay, key)));
    RecordProperty(std::string("rectified_") + key, std::to_string(mean_error(rectified, key)));
    // Within 10 % until the window sub-pixel refinement; resampled twice (the simulated
    // lens, the rectification), the pair keeps less of its sub-pixel precision (the
    // rectification test: median depth error 0.255 mm ideal, 0.294 rectified), measured here
    // 0.133 -> 0.212 mm and 0.065 -> 0.111 deg with cubic resampling.
    const double slack = std::string(key) == "e_t_mm" ? 0.1 : 0.05;
    EXPECT_LT(mean_error(rectified, key), mean_error(replay, key) + slack) << key;
  }
  // recover replays the dataset too (its campaign in out/<scenario>/campaign_replay of the
  // working folder).
  const std::string cmd = "cd " + tmp.string() + " && " + std::string(TWINBENCH_EXE) + " recover " +
                          scenario + " --dataset " + (tmp / "dataset").string() + " --out " +
                          (tmp / "recover").string() + " > recover.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(tmp / "recover" / "recover.json"));
  EXPECT_EQ(Poses(tmp / "out" / "default" / "campaign_replay" / "poses.jsonl").size(), 8u);
}

// A fresh folder `tmp` with the scenario's model built (model/) and `poses` poses of its
// campaign recorded (dataset/).
void Record(const fs::path& tmp, const std::string& scenario, int poses) {
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string model = (tmp / "model").string();
  ASSERT_EQ(RunTwinbench("build-model " + scenario + " --out " + model), 0);
  ASSERT_EQ(RunTwinbench("record " + scenario + " --poses " + std::to_string(poses) + " --model " +
                         model + " --out " + (tmp / "dataset").string()),
            0);
}

// The dataset `dir` replayed (dir_campaign) and recover on that campaign (dir_recover), with
// `recover_flags`; recover's exit code.
int ReplayAndRecover(const std::string& scenario, const std::string& dir,
                     const std::string& recover_flags) {
  std::string printed;
  EXPECT_EQ(
      RunTwinbench("campaign " + scenario + " --dataset " + dir + " --out " + dir + "_campaign",
                   &printed),
      0)
      << printed;
  const int code = RunTwinbench("recover " + scenario + recover_flags + " --campaign " + dir +
                                    "_campaign --out " + dir + "_recover",
                                &printed);
  if (code != 0 && code != 3) ADD_FAILURE() << printed;
  return code;
}

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// recover on a recording without the truth: the same identification as with it, nothing of
// the truth in recover.json, and a verdict on the determination, the held-out measurements
// and the tracker.
TEST(DatasetCli, RecoverWithoutTheTruthIdentifiesAndJudgesWhatItCan) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "dataset_cli_recover";
  const std::string scenario = twinbench::test::SourcePath("scenarios/recover_all_offsets.yaml");
  // 16 poses: 11 fitted, 5 held out; the tracker sees 5.
  ASSERT_NO_FATAL_FAILURE(Record(tmp, scenario, 16));
  fs::copy(tmp / "dataset", tmp / "blind", fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(tmp / "blind" / "samples"))
    fs::remove(e.path() / "truth.json");
  EXPECT_EQ(ReplayAndRecover(scenario, (tmp / "dataset").string(), " --verify"), 0);
  EXPECT_EQ(ReplayAndRecover(scenario, (tmp / "blind").string(), " --verify"), 0);
  const nlohmann::json with = ReadJson(tmp / "dataset_recover" / "recover.json");
  const nlohmann::json blind = ReadJson(tmp / "blind_recover" / "recover.json");
  EXPECT_FALSE(with.contains("truth"));
  EXPECT_EQ(blind["truth"], false);
  EXPECT_FALSE(blind.contains("adequacy"));
  EXPECT_FALSE(blind["sources"].contains("truth"));
  EXPECT_FALSE(blind["attribution"].contains("truth"));
  const char* kReg = "registration (fk-icp)";
  const nlohmann::json& reg = blind["sources"][kReg];
  const nlohmann::json& reg_with = with["sources"][kReg];
  for (const char* key : {"held_out_vs_truth_mm", "measurement_spread_mm"}) {
    EXPECT_FALSE(reg.contains(key)) << key;
    EXPECT_TRUE(reg_with.contains(key)) << key;
  }
  // The identification does not depend on the truth: the same estimates and errors.
  ASSERT_EQ(reg["parameters"].size(), reg_with["parameters"].size());
  for (std::size_t k = 0; k < reg["parameters"].size(); ++k) {
    const nlohmann::json &a = reg["parameters"][k], &b = reg_with["parameters"][k];
    EXPECT_EQ(a["name"], b["name"]);
    EXPECT_EQ(a["estimate"], b["estimate"]) << a["name"];
    EXPECT_EQ(a["standard_error"], b["standard_error"]) << a["name"];
    EXPECT_TRUE(a["true"].is_null());
    EXPECT_FALSE(a["judged"].get<bool>());
  }
  EXPECT_EQ(reg["held_out_vs_measurement_mm"], reg_with["held_out_vs_measurement_mm"]);
  EXPECT_EQ(reg["vs_tracker_mm"], reg_with["vs_tracker_mm"]);
  // The registration's corrected arm against the tracker: from millimetres to the tracker's
  // own error, as the truth sees it on the held-out poses.
  EXPECT_EQ(reg["vs_tracker_per_pose"].size(), 5u);
  EXPECT_GT(reg["vs_tracker_mm"][0].get<double>(), 3.0);
  EXPECT_LT(reg["vs_tracker_mm"][1].get<double>(), 0.5);
  EXPECT_LT(reg_with["held_out_vs_truth_mm"][1].get<double>(), 0.2);
  // With the truth every judged offset is within its 0.02 deg (the worst 0.008 deg off; before
  // the window sub-pixel refinement joint_offset_6 was 0.021 deg off on so few poses, a fail
  // the recording without truth could not see); without it, it passes on what it can judge.
  EXPECT_EQ(with["verdict"], "pass");
  EXPECT_EQ(blind["verdict"], "pass");
  EXPECT_TRUE(blind["reasons"].empty());
  std::ifstream report(tmp / "blind_recover" / "report.html");
  const std::string html((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Checks against the truth: absent"), std::string::npos);
  // The verdict read back as it was written (to the last digits of the mm / m conversions).
  EXPECT_EQ(
      twinbench::test::FirstDifference(
          twinbench::ToJson(twinbench::ReadRecoverResult(tmp / "blind_recover" / "recover.json")),
          blind, 1e-12),
      "");
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void Replace(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

double MeanOf(const std::map<int, nlohmann::json>& poses, const std::string& a,
              const std::string& b) {
  double sum = 0.0;
  for (const auto& [pose, rec] : poses) sum += rec[a][b].get<double>();
  return sum / poses.size();
}

// A robot that is not the twin's nominal one: the twin with joint 3's link 5 mm longer,
// recorded, and replayed with that robot's own URDF (the longer link, the camera and TCP
// links under other names) as the dataset's robot. FK, the model-based bounds and recover
// all use it: the FK error against the truth is gone, and the offsets and TCP correction
// now express what is left.
TEST(DatasetCli, ADatasetOfAnotherRobotIsReplayedWithItsOwnUrdf) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "dataset_cli_robot";
  const std::string scenario = twinbench::test::SourcePath("scenarios/recover_link_length.yaml");
  ASSERT_NO_FATAL_FAILURE(Record(tmp, scenario, 9));
  // The robot's URDF: the nominal one with d_3 + 5 mm, and the camera and TCP as new links.
  const std::string urdf = twinbench::test::SourcePath("models/twin_nominal.urdf");
  const twinbench::KinematicTree nominal = twinbench::LoadUrdfTree(urdf);
  std::vector<twinbench::TreeLink> links = nominal.links();
  std::vector<twinbench::TreeJoint> joints = nominal.joints();
  for (twinbench::TreeJoint& j : joints) {
    if (j.name == "arm3") j.origin = j.origin * Eigen::Translation3d(0.0, 0.0, 0.005);
  }
  links.push_back({"left_optical", {}});
  links.push_back({"tool0", {}});
  joints.push_back({"optical_fixed",
                    twinbench::JointType::kFixed,
                    "sensor",
                    "left_optical",
                    Eigen::Isometry3d::Identity(),
                    Eigen::Vector3d::UnitZ(),
                    0,
                    0,
                    {}});
  joints.push_back({"tool_fixed",
                    twinbench::JointType::kFixed,
                    "tcp",
                    "tool0",
                    Eigen::Isometry3d::Identity(),
                    Eigen::Vector3d::UnitZ(),
                    0,
                    0,
                    {}});
  const std::string robot_urdf = (tmp / "robot.urdf").string();
  std::ofstream(robot_urdf) << twinbench::RewriteUrdf(
      ReadText(urdf), urdf, twinbench::KinematicTree(links, joints), "the twin with d_3 + 5 mm");
  fs::copy(tmp / "dataset", tmp / "robot", fs::copy_options::recursive);
  std::string yaml = ReadText(tmp / "robot" / "dataset.yaml");
  const std::size_t u = yaml.find("  urdf: \"");
  ASSERT_NE(u, std::string::npos);
  yaml.replace(u, yaml.find('\n', u) - u, "  urdf: \"" + robot_urdf + "\"");
  Replace(yaml, "camera_link: sensor", "camera_link: left_optical");
  Replace(yaml, "tcp_link: tcp", "tcp_link: tool0");
  std::ofstream(tmp / "robot" / "dataset.yaml") << yaml;

  std::map<std::string, std::map<int, nlohmann::json>> poses;
  std::map<std::string, nlohmann::json> recovered;
  for (const char* d : {"dataset", "robot"}) {
    ASSERT_EQ(ReplayAndRecover(scenario, (tmp / d).string(), ""), 0);
    poses[d] = Poses(tmp / (std::string(d) + "_campaign") / "poses.jsonl");
    recovered[d] = ReadJson(tmp / (std::string(d) + "_recover") / "recover.json");
  }
  ASSERT_EQ(poses["robot"].size(), 9u);
  // FK against the truth: millimetres with the nominal URDF, the sensors' noise with the
  // robot's own.
  const double nominal_fk = MeanOf(poses["dataset"], "true_error", "e_t_mm");
  const double robot_fk = MeanOf(poses["robot"], "true_error", "e_t_mm");
  RecordProperty("fk_error_nominal_urdf_mm", std::to_string(nominal_fk));
  RecordProperty("fk_error_robot_urdf_mm", std::to_string(robot_fk));
  EXPECT_GT(nominal_fk, 2.0);
  EXPECT_LT(robot_fk, 0.05);
  // The registration measures the same hand either way.
  for (const auto& [pose, rec] : poses["robot"]) {
    EXPECT_LT(rec["methods"]["fk-icp"]["registration_error"]["e_t_mm"].get<double>(), 1.5) << pose;
  }
  // recover identifies on the robot's model: with the nominal URDF the 5 mm are what the
  // offsets cannot express; with the robot's, nothing is left unexplained.
  EXPECT_GT(recovered["dataset"]["adequacy"]["unexplained_rms_mm"].get<double>(), 0.05);
  EXPECT_LT(recovered["robot"]["adequacy"]["unexplained_rms_mm"].get<double>(), 0.05);
  // A URDF that is not of the bench's structure is refused naming the joint.
  std::string bad = ReadText(robot_urdf);
  Replace(bad, "<joint name=\"arm4\" type=\"revolute\">",
          "<joint name=\"arm4\" type=\"prismatic\">");
  std::ofstream(tmp / "robot.urdf") << bad;
  std::string printed;
  EXPECT_EQ(RunTwinbench("campaign " + scenario + " --dataset " + (tmp / "robot").string() +
                             " --out " + (tmp / "bad_campaign").string(),
                         &printed),
            2);
  EXPECT_NE(printed.find("arm joint 'arm4': prismatic, not revolute"), std::string::npos)
      << printed;
}

TEST(DatasetCli, ABadDatasetExitsWithTwo) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "dataset_cli_bad";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "samples");
  std::ofstream(tmp / "dataset.yaml") << "format: twinbench.dataset/1\nimage_size: [780, 580]\n";
  std::string err;
  EXPECT_EQ(RunTwinbench("campaign " + twinbench::test::SourcePath("scenarios/default.yaml") +
                             " --dataset " + tmp.string() + " --out " + (tmp / "out").string(),
                         &err),
            2);
  EXPECT_NE(err.find("bad dataset: " + (tmp / "dataset.yaml").string() +
                     ": cameras: missing required key"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

}  // namespace
