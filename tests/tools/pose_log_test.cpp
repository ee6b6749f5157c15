// poses.jsonl: a record read back is the one written, a crash at any byte leaves a log that
// resumes to the same records, and a bad line is an error naming the file, line and key.
#include "tools/engine/pose_log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/tools/golden.hpp"

namespace twinbench {
namespace {

std::filesystem::path Temp(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / name;
}

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
}

std::string ErrorOf(const std::filesystem::path& file) {
  try {
    ReadPoseLog(file);
  } catch (const RecordError& e) {
    return e.what();
  }
  return "";
}

TEST(PoseLog, ARecordReadBackIsTheOneWritten) {
  for (const char* name : {"default", "recover_stiffness"}) {
    for (const nlohmann::json& line : test::GoldenLines(name)) {
      const PoseRecord r = PoseRecordFromJson(line, name);
      EXPECT_EQ(ToJson(r).dump(), line.dump()) << name << " pose " << r.pose;
      EXPECT_EQ(ToJson(PoseRecordFromJson(ToJson(r), name)).dump(), ToJson(r).dump());
    }
  }
}

// A record without the truth (a real robot's replay) writes none of the truth's keys and
// reads back as one without; a truth key in it is an error.
TEST(PoseLog, ARecordWithoutTheTruthHasNoneOfItsKeys) {
  PoseRecord r;
  for (const PoseRecord& g : test::GoldenRecords("default")) {
    if (g.tracker && g.tracker->measurement) r = g;
  }
  ASSERT_TRUE(r.tracker && r.tracker->measurement);
  r.truth = false;
  const nlohmann::json j = ToJson(r);
  const std::string text = j.dump();
  for (const char* key : {"T_sensor_tcp_true", "true_error", "true_link_deg", "registration_error",
                          "vs_truth", "true_error_head_frame"}) {
    EXPECT_EQ(text.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
  const PoseRecord back = PoseRecordFromJson(j, "no truth");
  EXPECT_FALSE(back.truth);
  EXPECT_EQ(ToJson(back).dump(), text);
  EXPECT_EQ(back.methods.front().registered->error.e_t_mm,
            r.methods.front().registered->error.e_t_mm);
  nlohmann::json bad = j;
  bad["joints"]["true_link_deg"] = {0, 0, 0, 0, 0, 0, 0};
  try {
    PoseRecordFromJson(bad, "bad");
    ADD_FAILURE() << "no error";
  } catch (const RecordError& e) {
    EXPECT_NE(
        std::string(e.what()).find("joints.true_link_deg: a truth in a record without the truth"),
        std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(PoseRecordFromJson(ToJson(test::GoldenRecords("default").front()), "truth").truth);
}

// Four records written, the file cut at bytes across its lines (a crash during a write),
// reopened for a resume: the complete lines read back, the torn one is cut off, the missing
// poses appended again give the file as it was.
TEST(PoseLog, ACrashAtAnyByteResumesToTheSameRecords) {
  const std::vector<PoseRecord> records = [] {
    std::vector<PoseRecord> all = test::GoldenRecords("ci_regression");
    all.resize(4);
    return all;
  }();
  const std::filesystem::path file = Temp("pose_log_crash.jsonl");
  {
    PoseLog log(file, /*resume=*/false);
    for (const PoseRecord& r : records) log.Append(r);
  }
  const std::string full = ReadText(file);
  std::vector<std::size_t> ends;  // the byte after each newline
  for (std::size_t k = 0; k < full.size(); ++k) {
    if (full[k] == '\n') ends.push_back(k + 1);
  }
  ASSERT_EQ(ends.size(), 4u);
  const std::vector<std::size_t> cuts = {
      0, 1, ends[0] - 1, ends[0], ends[0] + 1, (ends[1] + ends[2]) / 2, ends[3] - 1, ends[3]};
  for (const std::size_t cut : cuts) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    WriteText(file, full.substr(0, cut));
    std::size_t whole = 0;
    for (std::size_t e : ends) whole += e <= cut ? 1 : 0;
    const std::size_t kept_bytes = whole ? ends[whole - 1] : 0;
    if (cut != kept_bytes) {
      EXPECT_NE(ErrorOf(file).find("line " + std::to_string(whole + 1) + ": cut short"),
                std::string::npos);
      EXPECT_EQ(ReadPoseLog(file, /*allow_torn_tail=*/true).size(), whole);
    }
    PoseLog log(file, /*resume=*/true);
    EXPECT_EQ(log.torn_bytes(), cut - kept_bytes);
    const std::map<int, PoseRecord> done = ReadPoseLog(file);
    ASSERT_EQ(done.size(), whole);
    for (const PoseRecord& r : records) {
      if (!done.count(r.pose)) log.Append(r);
    }
    EXPECT_EQ(ReadText(file), full);
  }
}

TEST(PoseLog, ABadLineIsAnErrorNamingFileLineAndKey) {
  const nlohmann::json good = test::GoldenLines("ci_regression").front();
  const std::filesystem::path file = Temp("pose_log_bad.jsonl");
  auto with_second_line = [&](const nlohmann::json& second) {
    WriteText(file, good.dump() + "\n" + second.dump() + "\n");
    return ErrorOf(file);
  };
  nlohmann::json j = good;
  j["pose"] = 1;
  j["hand_points"] = "many";
  EXPECT_NE(with_second_line(j).find("pose_log_bad.jsonl: line 2: hand_points: expected an "
                                     "integer, got a string"),
            std::string::npos);
  j = good;
  j["pose"] = 1;
  j["methods"]["fk-icp"]["fitness_extra"] = 1.0;
  EXPECT_NE(with_second_line(j).find("line 2: methods.fk-icp.fitness_extra: unknown key"),
            std::string::npos);
  j = good;
  j["pose"] = 1;
  j.erase("joints");
  EXPECT_NE(with_second_line(j).find("line 2: joints: missing key"), std::string::npos);
  j = good;
  j["pose"] = 1;
  j["joints"]["motor_deg"].erase(0);
  EXPECT_NE(with_second_line(j).find("joints.motor_deg: expected 7 elements, got 6"),
            std::string::npos);
  j = good;
  j.erase("schema_version");
  EXPECT_NE(with_second_line(j).find("line 2: (root): no schema_version: written by an older "
                                     "twinbench"),
            std::string::npos);
  EXPECT_NE(with_second_line(good).find("line 2: pose 0 again (first on line 1)"),
            std::string::npos);
  WriteText(file, good.dump() + "\n{\"pose\": 1,\n");
  EXPECT_NE(ErrorOf(file).find("line 2: not JSON"), std::string::npos);
  EXPECT_TRUE(ReadPoseLog(Temp("pose_log_none.jsonl")).empty());
  EXPECT_THROW(PoseLog(Temp("no_such_folder") / "poses.jsonl", false), std::runtime_error);
}

}  // namespace
}  // namespace twinbench
