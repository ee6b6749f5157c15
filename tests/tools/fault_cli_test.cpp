// Faults a run meets on a real machine, on the default twin: a campaign and a recover killed
// with SIGKILL at random moments and resumed, every file a resume reads cut short at several
// bytes, a full disk (a small tmpfs) and a file size limit (ulimit -f). Whatever happens,
// nothing finished is lost, nothing corrupt is read as valid, and a run that could not write
// its results says so and leaves no summary behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "test_paths.hpp"
#include "tools/run_twinbench.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
using test::FolderBytes;
using test::KilledRun;
using test::RunTwinbench;
using test::RunTwinbenchKilledAfter;
using test::SmallDisk;
using test::SourcePath;
using test::WithoutRunTimes;

constexpr int kPoses = 4;

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(test::ReadFile(p)); }

// poses.jsonl as a killed run may leave it: whole lines, each a record (here without its
// times), and at most a torn last piece without its newline (`torn` says whether there is
// one).
std::map<int, nlohmann::json> WholeRecords(const fs::path& jsonl, bool* torn) {
  std::map<int, nlohmann::json> records;
  const std::string text = test::ReadFile(jsonl);
  std::size_t start = 0;
  *torn = false;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      *torn = true;
      break;
    }
    const nlohmann::json j = nlohmann::json::parse(text.substr(start, end - start));
    const int pose = j.at("pose").get<int>();
    EXPECT_EQ(records.count(pose), 0u) << jsonl << ": pose " << pose << " twice";
    records[pose] = WithoutRunTimes(j);
    start = end + 1;
  }
  return records;
}

// A campaign folder after a kill, a cut file or a full disk: every whole record is the
// reference's; summary.json only with every pose, equal to the reference's, and then
// errors.csv and the report beside it.
void ExpectCampaignConsistent(const fs::path& dir, const std::map<int, nlohmann::json>& ref,
                              const nlohmann::json& ref_summary, const std::string& when) {
  SCOPED_TRACE(when);
  bool torn = false;
  const std::map<int, nlohmann::json> records = fs::exists(dir / "poses.jsonl")
                                                    ? WholeRecords(dir / "poses.jsonl", &torn)
                                                    : std::map<int, nlohmann::json>{};
  for (const auto& [pose, j] : records) {
    ASSERT_TRUE(ref.count(pose)) << "pose " << pose;
    EXPECT_TRUE(j == ref.at(pose)) << "pose " << pose << " is not the reference's";
  }
  if (fs::exists(dir / "summary.json")) {
    EXPECT_EQ(records.size(), ref.size());
    EXPECT_FALSE(torn);
    EXPECT_TRUE(WithoutRunTimes(ReadJson(dir / "summary.json")) == WithoutRunTimes(ref_summary))
        << "summary.json is not the reference's";
    EXPECT_TRUE(fs::exists(dir / "errors.csv"));
    EXPECT_TRUE(fs::exists(dir / "report.html"));
  }
}

// The repository's recover scenarios in `dir`, the models at their absolute path, and one on
// top with `poses` poses: `recover` runs its campaign beside them, in out/ of the working
// folder.
std::string WriteRecoverScenario(const fs::path& dir, int poses) {
  fs::create_directories(dir);
  for (const char* name : {"default.yaml", "recover_base.yaml", "recover_single_offset.yaml"}) {
    std::string text = test::ReadFile(SourcePath(std::string("scenarios/") + name));
    for (std::size_t at = text.find("../models/"); at != std::string::npos;
         at = text.find("../models/", at)) {
      text.replace(at, 10, SourcePath("models/"));
    }
    std::ofstream(dir / name) << text;
  }
  std::ofstream(dir / "faults.yaml") << "extends: recover_single_offset.yaml\nverification:\n"
                                     << "  poses: " << poses << "\n";
  return (dir / "faults.yaml").string();
}

// A file copied aside and put back when the scope ends (none for an empty path).
class RestoredAfter {
 public:
  explicit RestoredAfter(fs::path file) : file_(std::move(file)) {
    if (!file_.empty()) fs::copy_file(file_, Aside(), fs::copy_options::overwrite_existing);
  }
  ~RestoredAfter() {
    if (!file_.empty()) fs::rename(Aside(), file_);
  }
  RestoredAfter(const RestoredAfter&) = delete;
  RestoredAfter& operator=(const RestoredAfter&) = delete;

 private:
  fs::path Aside() const { return file_.string() + ".aside"; }
  fs::path file_;
};

// One test for the runs that share the model and the reference runs (ctest runs each test
// in a process of its own, side by side).
TEST(Faults, KilledCutShortAndOutOfSpaceNothingLostNothingCorruptReadAsValid) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "faults";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const fs::path model = tmp / "model";
  const std::string scenario = SourcePath("scenarios/default.yaml");
  ASSERT_EQ(RunTwinbench("build-model " + scenario + " --out " + model.string()), 0);
  const auto campaign = [&](const fs::path& out, int threads = 2) {
    return "campaign " + scenario + " --model " + model.string() + " --out " + out.string() +
           " --poses " + std::to_string(kPoses) + " --threads " + std::to_string(threads);
  };

  // The reference: the campaign run once, undisturbed.
  const fs::path ref_dir = tmp / "ref";
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::string output;
    ASSERT_EQ(RunTwinbench(campaign(ref_dir), &output), 0) << output;
  }
  const double ref_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool torn = false;
  const std::map<int, nlohmann::json> ref = WholeRecords(ref_dir / "poses.jsonl", &torn);
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(kPoses));
  const nlohmann::json ref_summary = ReadJson(ref_dir / "summary.json");
  std::printf("reference campaign: %d poses in %.1f s, %ju bytes written\n", kPoses, ref_s,
              FolderBytes(ref_dir));

  // 1. SIGKILL at random moments of the run, resumed each time: what each kill leaves is
  // consistent, and the last resume finishes with the reference's records and summary. On
  // one thread (the same records), so that the poses take longer than the set-up.
  {
    const fs::path dir = tmp / "killed";
    std::mt19937 rng(20261224);
    std::uniform_real_distribution<double> when(0.05, ref_s);
    int kills = 0;
    std::string moments;
    // Until 5 kills (a run that ends before its moment counts as a resume, not a kill).
    for (int k = 0; k < 20 && kills < 5; ++k) {
      const double t = when(rng);
      const KilledRun run = RunTwinbenchKilledAfter(campaign(dir, 1) + " --resume", t);
      if (!run.killed) {
        ASSERT_EQ(run.exit_code, 0) << run.output;
      } else {
        ++kills;
      }
      ExpectCampaignConsistent(dir, ref, ref_summary, "campaign killed after " + moments);
      const std::size_t done =
          fs::exists(dir / "poses.jsonl") ? WholeRecords(dir / "poses.jsonl", &torn).size() : 0;
      char m[64];
      std::snprintf(m, sizeof m, "%s%.2f s (%zu poses%s%s)", k ? ", " : "", t, done,
                    torn ? ", a torn line" : "", run.killed ? "" : ", finished");
      moments += m;
    }
    std::printf("campaign killed %d times, at %s\n", kills, moments.c_str());
    EXPECT_GE(kills, 5);
    std::string output;
    ASSERT_EQ(RunTwinbench(campaign(dir) + " --resume", &output), 0) << output;
    ASSERT_TRUE(fs::exists(dir / "summary.json"));
    ExpectCampaignConsistent(dir, ref, ref_summary, "resumed after the kills");
    EXPECT_TRUE(WholeRecords(dir / "poses.jsonl", &torn) == ref);
  }

  // 2. Every file a resume or a recover reads, cut short at several bytes: the run either
  // ends at the reference (a resume redoing what the cut took, or a cut that took only the
  // final newline) or stops with an error naming the file; never a result from a cut file.
  const fs::path ref_recover_dir = tmp / "recover_of_ref";
  {
    std::string output;
    ASSERT_EQ(RunTwinbench("recover " + scenario + " --campaign " + ref_dir.string() + " --out " +
                               ref_recover_dir.string(),
                           &output),
              0)
        << output;
  }
  // Without the folder it read ("campaign"), the one thing a copy changes.
  const auto recovered = [](const fs::path& file) {
    nlohmann::json j = WithoutRunTimes(ReadJson(file));
    j.erase("campaign");
    return j;
  };
  const nlohmann::json ref_recover = recovered(ref_recover_dir / "recover.json");
  struct Cut {
    std::string file;  // in the campaign folder, or model/...
    std::string verb;  // "campaign" (--resume) or "recover" (--campaign of the folder)
  };
  const std::vector<Cut> cuts = {{"poses.jsonl", "campaign"},         {"campaign.json", "campaign"},
                                 {"model/model_tcp.pcd", "campaign"}, {"poses.jsonl", "recover"},
                                 {"summary.json", "recover"},         {"campaign.json", "recover"}};
  int cut_cases = 0, cut_errors = 0, cut_done = 0;
  for (const Cut& c : cuts) {
    const bool in_model = c.file.rfind("model/", 0) == 0;
    const fs::path original = in_model ? model / c.file.substr(6) : ref_dir / c.file;
    const std::string text = test::ReadFile(original);
    const std::uintmax_t size = text.size();
    // The first byte, one, a third, the end of the first line, half, the final newline.
    std::vector<std::uintmax_t> offsets = {0, 1, size / 3, size / 2, size - 1};
    if (const std::size_t nl = text.find('\n'); nl != std::string::npos && nl + 1 < size) {
      offsets.push_back(nl + 1);
    }
    for (const std::uintmax_t at : offsets) {
      const std::string when = c.verb + " with " + c.file + " cut at byte " + std::to_string(at) +
                               " of " + std::to_string(size);
      SCOPED_TRACE(when);
      const fs::path dir = tmp / "cut", out = tmp / "cut_recover";
      for (const fs::path& d : {dir, out}) fs::remove_all(d);
      fs::copy(ref_dir, dir, fs::copy_options::recursive);
      // The model is cut where it is (the campaign's fingerprint names its folder) and put
      // back after the run.
      const RestoredAfter restore(in_model ? original : fs::path());
      fs::resize_file(in_model ? original : dir / c.file, at);
      if (in_model) {
        // Poses left to do, so that a model read wrongly would show in their records.
        const std::string jsonl = test::ReadFile(dir / "poses.jsonl");
        fs::resize_file(dir / "poses.jsonl", jsonl.find('\n') + 1);
        fs::remove(dir / "summary.json");
      }
      std::string output;
      const int code = c.verb == "campaign"
                           ? RunTwinbench("campaign " + scenario + " --model " + model.string() +
                                              " --out " + dir.string() + " --poses " +
                                              std::to_string(kPoses) + " --threads 2 --resume",
                                          &output)
                           : RunTwinbench("recover " + scenario + " --campaign " + dir.string() +
                                              " --out " + out.string(),
                                          &output);
      ++cut_cases;
      if (code == 0) {
        ++cut_done;
        if (c.verb == "campaign") {
          EXPECT_TRUE(WholeRecords(dir / "poses.jsonl", &torn) == ref) << output;
          ExpectCampaignConsistent(dir, ref, ref_summary, when);
        } else {
          EXPECT_TRUE(recovered(out / "recover.json") == ref_recover) << output;
        }
      } else {
        ++cut_errors;
        EXPECT_TRUE(code == 1 || code == 2) << "exit " << code << ": " << output;
        EXPECT_NE(output.find(fs::path(c.file).filename().string()), std::string::npos) << output;
        EXPECT_FALSE(fs::exists(out / "recover.json")) << output;
        if (c.verb == "campaign") ExpectCampaignConsistent(dir, ref, ref_summary, when);
      }
    }
  }
  std::printf("%d cut files: %d ended at the reference, %d stopped with an error naming the file\n",
              cut_cases, cut_done, cut_errors);

  // 3. A full disk (a tmpfs) at several points of the run: a clear error naming the file and
  // "No space left on device", exit 1, no summary; with space again the resume finishes.
  {
    const std::uintmax_t jsonl_bytes = fs::file_size(ref_dir / "poses.jsonl");
    const std::uintmax_t all_bytes = FolderBytes(ref_dir);
    SmallDisk disk(tmp / "disk", 4 * all_bytes + (1 << 20));
    if (!disk.mounted()) {
      std::printf("no tmpfs could be mounted here (not root?): the full disk is not tested\n");
    } else {
      const fs::path dir = tmp / "disk" / "campaign";
      // Room for none of it; for half the poses' lines; for the lines and not the plots
      // and report; for all but the last few kB (the report or summary).
      for (const std::uintmax_t free : {std::uintmax_t{0}, jsonl_bytes / 2, jsonl_bytes + 8192,
                                        all_bytes > 16384 ? all_bytes - 16384 : all_bytes / 2}) {
        const std::string when = "a full disk with " + std::to_string(free) + " bytes free";
        SCOPED_TRACE(when);
        fs::remove_all(dir);
        disk.LeaveFree(free);
        std::string output;
        const int code = RunTwinbench(campaign(dir), &output);
        EXPECT_EQ(code, 1) << output;
        const std::size_t error = output.find("twinbench: error: ");
        std::printf("%s: %s\n", when.c_str(),
                    error == std::string::npos
                        ? "no error"
                        : output.substr(error, output.find('\n', error) - error).c_str());
        // The system's reason; gnuplot, a program of its own, only fails to finish its
        // figure, which the bench checks and reports with the space left.
        EXPECT_TRUE(output.find("No space left on device") != std::string::npos ||
                    output.find("gnuplot wrote no whole figure") != std::string::npos)
            << output;
        EXPECT_NE(output.find(dir.string()), std::string::npos) << output;
        EXPECT_FALSE(fs::exists(dir / "summary.json"));
        EXPECT_EQ(output.find("results in"), std::string::npos) << output;
        ExpectCampaignConsistent(dir, ref, ref_summary, when);
        if (fs::exists(dir / "poses.jsonl")) {
          WholeRecords(dir / "poses.jsonl", &torn);
          EXPECT_FALSE(torn) << "a line that could not be written is taken back off";
        }
        disk.Empty();
        ASSERT_EQ(RunTwinbench(campaign(dir) + " --resume", &output), 0) << output;
        ExpectCampaignConsistent(dir, ref, ref_summary, when + ", resumed");
        EXPECT_TRUE(fs::exists(dir / "summary.json"));
      }
    }
  }

  // 4. A file size limit (ulimit -f, 512-byte blocks in Debian's sh): the write over it is
  // an error naming the file and "File too large" (not SIGXFSZ), and the resume finishes.
  {
    const fs::path dir = tmp / "limited";
    const std::uintmax_t jsonl_bytes = fs::file_size(ref_dir / "poses.jsonl");
    const KilledRun run = RunTwinbenchKilledAfter(
        campaign(dir), 600, "ulimit -f " + std::to_string(jsonl_bytes / 2 / 512) + " &&");
    EXPECT_FALSE(run.killed);
    EXPECT_EQ(run.exit_code, 1) << run.output;
    const std::size_t error = run.output.find("twinbench: error: ");
    if (error != std::string::npos) {
      std::printf("over a file size limit: %s\n",
                  run.output.substr(error, run.output.find('\n', error) - error).c_str());
    }
    EXPECT_NE(run.output.find("poses.jsonl: cannot write: File too large"), std::string::npos)
        << run.output;
    EXPECT_FALSE(fs::exists(dir / "summary.json"));
    ExpectCampaignConsistent(dir, ref, ref_summary, "over a file size limit");
    std::string output;
    ASSERT_EQ(RunTwinbench(campaign(dir) + " --resume", &output), 0) << output;
    ExpectCampaignConsistent(dir, ref, ref_summary, "over a file size limit, resumed");
    EXPECT_TRUE(fs::exists(dir / "summary.json"));
  }

  // 5. recover runs (resumes) its scenario's campaign, then recovers: killed at random
  // moments and run again it ends with the undisturbed run's recover.json; a kill never
  // leaves a recover.json that is not it.
  {
    const std::string faults = WriteRecoverScenario(tmp / "scenarios", 6);
    const auto recover_in = [&](const fs::path& cwd) {
      fs::create_directories(cwd / "out" / "default");
      fs::create_directory_symlink(model, cwd / "out" / "default" / "model_upright_fk-icp");
      return "cd " + cwd.string() + " &&";
    };
    const fs::path ref_cwd = tmp / "recover_ref", cwd = tmp / "recover_killed";
    const auto t1 = std::chrono::steady_clock::now();
    const KilledRun done = RunTwinbenchKilledAfter("recover " + faults, 900, recover_in(ref_cwd));
    ASSERT_EQ(done.exit_code, 0) << done.output;
    const double recover_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    const fs::path undisturbed = ref_cwd / "out" / "faults" / "recover" / "recover.json";
    ASSERT_TRUE(fs::exists(undisturbed));
    const nlohmann::json want = WithoutRunTimes(ReadJson(undisturbed));
    const std::string prefix = recover_in(cwd);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> when(0.05, 1.1 * recover_s);
    int kills = 0;
    for (int k = 0; k < 16 && kills < 3; ++k) {
      const KilledRun run = RunTwinbenchKilledAfter("recover " + faults, when(rng), prefix);
      kills += run.killed;
      if (!run.killed) {
        EXPECT_EQ(run.exit_code, 0) << run.output;
      }
      const fs::path got = cwd / "out" / "faults" / "recover" / "recover.json";
      if (fs::exists(got)) {
        EXPECT_TRUE(WithoutRunTimes(ReadJson(got)) == want) << "kill " << k;
      }
    }
    const KilledRun last = RunTwinbenchKilledAfter("recover " + faults, 900, prefix);
    ASSERT_EQ(last.exit_code, 0) << last.output;
    EXPECT_TRUE(WithoutRunTimes(ReadJson(cwd / "out" / "faults" / "recover" / "recover.json")) ==
                want);
    std::printf("recover (%.1f s undisturbed) killed %d times, then finished as undisturbed\n",
                recover_s, kills);
    EXPECT_GE(kills, 3);
  }
}

}  // namespace
}  // namespace twinbench
