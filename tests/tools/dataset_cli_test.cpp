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

#include "test_paths.hpp"
#include "tools/engine/schema.hpp"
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
    EXPECT_LT(mean_error(rectified, key), 1.1 * mean_error(replay, key)) << key;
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
