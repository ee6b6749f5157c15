// twinbench study as a user runs it: a 4-twin study on threads, the same on 2 MPI ranks
// (identical records apart from timing), killed with SIGKILL (once a twin is done, then at
// random moments) and resumed (nothing finished lost or redone, a torn last line cut off),
// every file the resume reads cut short, and bad study files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_paths.hpp"
#include "tools/run_twinbench.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
using test::RunTwinbench;
using test::SourcePath;

std::vector<std::string> Lines(const fs::path& p) {
  std::vector<std::string> lines;
  std::istringstream in(test::ReadFile(p));
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

// Every twin's record by index, without its timing (which varies with the machine).
std::map<int, nlohmann::json> Records(const fs::path& dir) {
  std::map<int, nlohmann::json> out;
  for (const std::string& l : Lines(dir / "twins.jsonl")) {
    nlohmann::json j = nlohmann::json::parse(l);
    j.erase("timing");
    out[j["twin"].get<int>()] = j;
  }
  return out;
}

// The MPI ranks of a study run whose command line names `dir`, by rank (their environment's
// OMPI_COMM_WORLD_RANK), from /proc.
std::map<int, pid_t> StudyRanks(const fs::path& dir) {
  std::map<int, pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (test::ReadFile(e.path() / "cmdline").find(dir.string()) == std::string::npos) continue;
    std::istringstream environ(test::ReadFile(e.path() / "environ"));
    const std::string key = "OMPI_COMM_WORLD_RANK=";
    for (std::string v; std::getline(environ, v, '\0');) {
      if (v.rfind(key, 0) == 0) out[std::stoi(v.substr(key.size()))] = std::stoi(name);
    }
  }
  return out;
}

// One test for the runs that share the model and the reference run (ctest runs each test in
// a process of its own, side by side).
TEST(StudyCli, ThreadsMpiKillAndResume) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "study_cli";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const std::string model = (tmp / "model").string();
  ASSERT_EQ(RunTwinbench("build-model " + SourcePath("scenarios/default.yaml") + " --out " + model),
            0);
  auto study = [&](const fs::path& out) {
    return "study " + SourcePath("scenarios/studies/ci_small.yaml") + " --model " + model +
           " --out " + out.string();
  };

#ifdef TWINBENCH_MPIEXEC
  // The study on two MPI ranks (CI runs as root; two ranks on two cores, oversubscribed:
  // rank 0 coordinates too).
  auto mpi_study = [&](const fs::path& dir) {
    return std::string(TWINBENCH_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 " +
           TWINBENCH_EXE + " " + study(dir);
  };
#endif

  // On threads.
  const fs::path out = tmp / "threads";
  const auto t_threads = std::chrono::steady_clock::now();
  {
    std::string output;
    ASSERT_EQ(RunTwinbench(study(out) + " --threads 2", &output), 0) << output;
  }
  const double threads_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_threads).count();
  const std::map<int, nlohmann::json> ref = Records(out);
  ASSERT_EQ(ref.size(), 4u);
  for (const auto& [k, j] : ref) {
    EXPECT_FALSE(j.contains("failure")) << j.dump();
    EXPECT_EQ(j["poses"], 4);
    EXPECT_TRUE(j.contains("recover"));
    EXPECT_TRUE(j.contains("identify"));
    EXPECT_FALSE(j["identify"]["parameters"].empty());
    // The twin's own folder is a campaign folder the verbs can read.
    char name[8];
    std::snprintf(name, sizeof name, "%04d", k);
    for (const char* f :
         {"scenario.yaml", "campaign/poses.jsonl", "campaign/summary.json",
          "campaign/campaign.json", "recover/recover.json", "tracker_log/log.csv"}) {
      EXPECT_TRUE(fs::exists(out / "twins" / name / f)) << name << "/" << f;
    }
    EXPECT_EQ(Lines(out / "twins" / name / "campaign" / "poses.jsonl").size(), 4u);
  }
  // Twins differ (their draws and seeds).
  EXPECT_NE(ref.at(0)["drawn"], ref.at(1)["drawn"]);
  EXPECT_NE(ref.at(0)["scenario_seed"], ref.at(1)["scenario_seed"]);
  const nlohmann::json summary = nlohmann::json::parse(test::ReadFile(out / "study.json"));
  EXPECT_EQ(summary["finished"], 4);
  EXPECT_EQ(summary["failed"], 0);
  ASSERT_EQ(summary["methods"].size(), 1u);
  EXPECT_EQ(summary["methods"][0]["verdict_without_truth"]["passed_and_right"].get<int>() +
                summary["methods"][0]["verdict_without_truth"]["passed_although_wrong"].get<int>() +
                summary["methods"][0]["verdict_without_truth"]["failed_and_right"].get<int>() +
                summary["methods"][0]["verdict_without_truth"]["failed_although_right"].get<int>(),
            4);
  EXPECT_FALSE(summary["parameters"].empty());
  EXPECT_EQ(Lines(out / "twins.csv").size(), 5u);  // header + a row per twin's method
  EXPECT_GT(Lines(out / "parameters.csv").size(), 4u);
  const std::string report = test::ReadFile(out / "report.html");
  EXPECT_NE(report.find("<svg"), std::string::npos);
  EXPECT_NE(report.find("verdict"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "plots" / "coverage_identify.png"));
  EXPECT_TRUE(fs::exists(out / "plots" / "qq.png"));

  // On two MPI ranks: the same records.
#ifdef TWINBENCH_MPIEXEC
  {
    const fs::path mpi_out = tmp / "mpi";
    std::string output;
    const std::string cmd = mpi_study(mpi_out) + " > " + (tmp / "mpi.txt").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    output = test::ReadFile(tmp / "mpi.txt");
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
    EXPECT_NE(output.find("on 2 MPI ranks"), std::string::npos) << output;
    const std::map<int, nlohmann::json> mpi = Records(mpi_out);
    ASSERT_EQ(mpi.size(), 4u);
    EXPECT_EQ(mpi, ref);
    // Both ranks ran twins.
    std::set<int> ranks;
    for (const std::string& l : Lines(mpi_out / "twins.jsonl")) {
      ranks.insert(nlohmann::json::parse(l)["timing"]["rank"].get<int>());
    }
    EXPECT_EQ(ranks.size(), 2u) << output;
  }
#else
  std::printf("built without MPI: the MPI run is not tested\n");
#endif

  // Killed with SIGKILL once a twin is done, in the middle of the next, then resumed.
  const fs::path killed = tmp / "killed";
  const std::string cmd = std::string("exec ") + TWINBENCH_EXE + " " + study(killed) +
                          " --threads 1 > " + (tmp / "killed.txt").string() + " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (Lines(killed / "twins.jsonl").size() < 1 &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << test::ReadFile(tmp / "killed.txt");
  std::vector<std::string> before = Lines(killed / "twins.jsonl");
  ASSERT_GE(before.size(), 1u);
  ASSERT_LT(before.size(), 4u) << "the study finished before it was killed";
  // A crash in the middle of a write leaves a torn line: it is cut off, its twin redone.
  { std::ofstream(killed / "twins.jsonl", std::ios::app) << R"({"schema_version":2,"twin":3,"dr)"; }

  std::string output;
  ASSERT_EQ(RunTwinbench(study(killed) + " --threads 2 --resume", &output), 0) << output;
  EXPECT_NE(output.find("cut off a torn last line"), std::string::npos) << output;
  EXPECT_NE(output.find("resume: " + std::to_string(before.size()) + " of 4 twins already done"),
            std::string::npos)
      << output;
  const std::vector<std::string> after = Lines(killed / "twins.jsonl");
  ASSERT_EQ(after.size(), 4u);
  // The twins done before the kill are kept as they were (not redone: same timing too).
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]);
  EXPECT_EQ(Records(killed), ref);

  // Resuming a finished study runs nothing.
  ASSERT_EQ(RunTwinbench(study(killed) + " --resume", &output), 0) << output;
  EXPECT_NE(output.find("0 twins to run"), std::string::npos) << output;
  EXPECT_EQ(Lines(killed / "twins.jsonl").size(), 4u);

  // A resume against another study's folder is refused, and the folder left as it was.
  const fs::path other = tmp / "other_study.yaml";
  std::ofstream(other) << "base: " << SourcePath("scenarios/default.yaml")
                       << "\ntwins: 4\nseed: 99\nposes: 4\n";
  EXPECT_NE(RunTwinbench("study " + other.string() + " --model " + model + " --out " +
                             killed.string() + " --resume",
                         &output),
            0);
  EXPECT_NE(output.find("made with another study"), std::string::npos) << output;
  EXPECT_EQ(Records(killed), ref);

  // Killed at random moments and resumed each time: whatever a kill leaves holds whole
  // records only, each the reference's, and study.json only with every twin, equal to the
  // reference's; the last resume ends with the reference.
  const nlohmann::json ref_study =
      test::WithoutRunTimes(nlohmann::json::parse(test::ReadFile(out / "study.json")));
  const auto consistent = [&](const fs::path& dir, const std::string& when) {
    SCOPED_TRACE(when);
    const std::string text = test::ReadFile(dir / "twins.jsonl");
    const std::size_t whole = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    std::map<int, nlohmann::json> got;
    std::istringstream in(text.substr(0, whole));
    for (std::string l; std::getline(in, l);) {
      nlohmann::json j = nlohmann::json::parse(l);
      j.erase("timing");
      const int k = j["twin"].get<int>();
      ASSERT_TRUE(ref.count(k)) << l;
      EXPECT_EQ(j, ref.at(k));
      got[k] = j;
    }
    if (fs::exists(dir / "study.json")) {
      EXPECT_EQ(got, ref);
      EXPECT_EQ(test::WithoutRunTimes(nlohmann::json::parse(test::ReadFile(dir / "study.json"))),
                ref_study);
      EXPECT_TRUE(fs::exists(dir / "report.html"));
    }
  };
  {
    const fs::path dir = tmp / "killed_random";
    std::mt19937 rng(1224);
    std::uniform_real_distribution<double> when(0.1, 1.1 * threads_s);
    int kills = 0;
    // Until 3 kills (a run that ends before its moment counts as a resume, not a kill). A
    // run that completes the study starts the next one afresh: a resume of a finished study
    // has nothing left to kill (the moments are drawn against the reference run's time, and
    // under ctest's load a run may be faster than that one was).
    for (int k = 0; k < 12 && kills < 3; ++k) {
      const double t = when(rng);
      const test::KilledRun run =
          test::RunTwinbenchKilledAfter(study(dir) + " --threads 2 --resume", t);
      if (run.killed) {
        ++kills;
      } else {
        EXPECT_EQ(run.exit_code, 0) << run.output;
      }
      consistent(dir, "killed after " + std::to_string(t) + " s");
      if (!run.killed && kills < 3) fs::remove_all(dir);
    }
    std::printf("study killed %d times at random moments\n", kills);
    EXPECT_GE(kills, 3);
    ASSERT_EQ(RunTwinbench(study(dir) + " --threads 2 --resume", &output), 0) << output;
    EXPECT_EQ(Records(dir), ref);
    consistent(dir, "resumed after the kills");
    EXPECT_TRUE(fs::exists(dir / "study.json"));
  }

#ifdef TWINBENCH_MPIEXEC
  // The MPI coordinator (rank 0) SIGKILLed once a twin is recorded, in the middle of the
  // next: the launcher ends the job by itself (the worker rank waits for no one forever),
  // no rank is left running, the folder holds whole records of the reference's only, and a
  // resume on two ranks ends at the reference.
  {
    const fs::path dir = tmp / "mpi_coordinator_killed";
    const std::string log = (tmp / "mpi_killed.txt").string();
    const std::string launch = "exec " + mpi_study(dir) + " > " + log + " 2>&1";
    const pid_t launcher = fork();
    ASSERT_GE(launcher, 0);
    if (launcher == 0) {
      setpgid(0, 0);
      execl("/bin/sh", "sh", "-c", launch.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    setpgid(launcher, launcher);
    const auto started = std::chrono::steady_clock::now();
    while (Lines(dir / "twins.jsonl").size() < 1 &&
           std::chrono::steady_clock::now() - started < std::chrono::seconds(300)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const std::map<int, pid_t> ranks = StudyRanks(dir);
    ASSERT_EQ(ranks.size(), 2u) << test::ReadFile(log);
    ASSERT_TRUE(ranks.count(0)) << "no rank 0 among the study's processes\n" << test::ReadFile(log);
    kill(ranks.at(0), SIGKILL);
    int launcher_status = 0;
    bool ended = false;
    const auto killed_at = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - killed_at < std::chrono::seconds(60)) {
      if (waitpid(launcher, &launcher_status, WNOHANG) == launcher) {
        ended = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!ended) {
      kill(-launcher, SIGKILL);
      waitpid(launcher, &launcher_status, 0);
    }
    const std::string printed = test::ReadFile(log);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
    ASSERT_TRUE(ended) << "the launcher still ran 60 s after rank 0 was killed\n" << printed;
    EXPECT_FALSE(WIFEXITED(launcher_status) && WEXITSTATUS(launcher_status) == 0) << printed;
    // The worker rank went with the job.
    std::map<int, pid_t> left = StudyRanks(dir);
    for (int i = 0; i < 50 && !left.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      left = StudyRanks(dir);
    }
    EXPECT_TRUE(left.empty()) << left.size() << " rank(s) left running";
    for (const auto& [rank, p] : left) kill(p, SIGKILL);
    const std::size_t recorded = Lines(dir / "twins.jsonl").size();
    std::printf("MPI coordinator killed with %zu of 4 twins recorded: the launcher ended %.1f s "
                "later\n",
                recorded, took);
    EXPECT_LT(recorded, 4u) << "the study finished before rank 0 was killed";
    consistent(dir, "rank 0 killed");
    const std::string resume = mpi_study(dir) + " --resume > " + log + " 2>&1";
    const int code = std::system(resume.c_str());
    ASSERT_TRUE(WIFEXITED(code) && WEXITSTATUS(code) == 0) << test::ReadFile(log);
    EXPECT_EQ(Records(dir), ref);
    consistent(dir, "resumed on two ranks");
  }
#endif

  // A full disk (a small tmpfs) under the study: it stops with an error naming the file and
  // the reason, exit 1, and counts no twin as failed for it; with space again the resume
  // ends at the reference.
  {
    test::SmallDisk disk(tmp / "disk", 64u << 20);
    if (!disk.mounted()) {
      std::printf("no tmpfs could be mounted here (not root?): the full disk is not tested\n");
    } else {
      const fs::path dir = tmp / "disk" / "study";
      // Room for the first twin's files and not all four's.
      disk.LeaveFree(test::FolderBytes(out / "twins" / "0000") + 4096);
      const int code = RunTwinbench(study(dir) + " --threads 2", &output);
      EXPECT_EQ(code, 1) << output;
      EXPECT_NE(output.find("No space left on device"), std::string::npos) << output;
      const std::size_t error = output.find("twinbench: error: ");
      if (error != std::string::npos) {
        std::printf("study on a full disk (%zu twins recorded): %s\n", Records(dir).size(),
                    output.substr(error, output.find('\n', error) - error).c_str());
      }
      EXPECT_FALSE(fs::exists(dir / "study.json"));
      for (const auto& [k, j] : Records(dir)) {
        EXPECT_FALSE(j.contains("failure")) << "twin " << k << ": " << j.dump();
      }
      consistent(dir, "on a full disk");
      disk.Empty();
      ASSERT_EQ(RunTwinbench(study(dir) + " --threads 2 --resume", &output), 0) << output;
      EXPECT_EQ(Records(dir), ref);
    }
  }

  // Every file the resume reads cut short: twins.jsonl (its lost twins redone),
  // fingerprint.json (an error naming it), study.json (written anew); never a result that
  // is not the reference's.
  for (const char* file : {"twins.jsonl", "fingerprint.json", "study.json"}) {
    const std::string text = test::ReadFile(out / file);
    const std::size_t nl = text.find('\n');
    for (const std::size_t at : {std::size_t{0}, text.size() / 2, nl + 1, text.size() - 1}) {
      SCOPED_TRACE(std::string(file) + " cut at byte " + std::to_string(at) + " of " +
                   std::to_string(text.size()));
      const fs::path dir = tmp / "cut";
      fs::remove_all(dir);
      fs::copy(out, dir, fs::copy_options::recursive);
      fs::resize_file(dir / file, at);
      const int code = RunTwinbench(study(dir) + " --threads 2 --resume", &output);
      if (code == 0) {
        EXPECT_EQ(Records(dir), ref) << output;
        consistent(dir, "resumed");
      } else {
        EXPECT_TRUE(code == 1 || code == 2) << output;
        EXPECT_NE(output.find(file), std::string::npos) << output;
      }
    }
  }
}

TEST(StudyCli, BadStudyFilesAreClearErrors) {
  const fs::path dir = fs::path(::testing::TempDir()) / "study_cli_bad";
  fs::create_directories(dir);
  struct Case {
    std::string body, expected;
  };
  const std::string base = "base: " + SourcePath("scenarios/default.yaml") + "\n";
  const std::vector<Case> cases = {
      {base + "twins: 2\ntwinz: 3\n", "twinz: unknown key"},
      {base + "twins: 2\nvary:\n  errors.joint_offsets_deg: {uniform: [1, 0]}\n", "lo < hi"},
      // A draw out of the key's range: named by twin and key.
      {base + "twins: 3\nvary:\n  camera_noise.read_sigma: {uniform: [40, 80]}\n",
       "camera_noise.read_sigma"},
      {"twins: 2\n", "base: missing required key"},
  };
  for (const Case& c : cases) {
    const fs::path f = dir / "bad_study.yaml";
    std::ofstream(f) << c.body;
    std::string output;
    EXPECT_EQ(RunTwinbench("study " + f.string() + " --out " + (dir / "out").string(), &output), 2)
        << c.body << output;
    EXPECT_NE(output.find("bad_study.yaml"), std::string::npos) << output;
    EXPECT_NE(output.find(c.expected), std::string::npos) << c.body << output;
  }
}

}  // namespace
}  // namespace twinbench
