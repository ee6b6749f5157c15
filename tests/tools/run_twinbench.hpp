#pragma once
// The twinbench program as a user runs it, for the command-line suites: its exit code, and
// what it printed (stdout and stderr) when asked; or killed with SIGKILL part way; and a
// small disk for it to fill.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace twinbench::test {

inline std::string OutputFileOfThisTest() {
  return ::testing::TempDir() + "/twinbench_output_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
}

/// A file's bytes (empty when it cannot be read).
inline std::string ReadFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline int RunTwinbench(const std::string& args, std::string* output = nullptr) {
  const std::string file = OutputFileOfThisTest();
  const std::string cmd = std::string(TWINBENCH_EXE) + " " + args + " > " + file + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (output) *output = ReadFile(file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// A record or summary without what differs between two runs of the same work: times
/// ("ms", "*_ms", "*_s", "*seconds*", "timing") and what this run did ("run",
/// "processed_now", "threads", and the tracker "calibration" only a run with poses to do
/// makes).
inline nlohmann::json WithoutRunTimes(const nlohmann::json& j) {
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(WithoutRunTimes(v));
    return out;
  }
  if (!j.is_object()) return j;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : j.items()) {
    const auto ends = [&k](const std::string& e) {
      return k.size() > e.size() && k.compare(k.size() - e.size(), e.size(), e) == 0;
    };
    const bool time = k == "run" || k == "timing" || k == "ms" || ends("_ms") || ends("_s") ||
                      k.find("seconds") != std::string::npos || k == "processed_now" ||
                      k == "threads" || k == "calibration";
    if (!time) out[k] = WithoutRunTimes(v);
  }
  return out;
}

struct KilledRun {
  bool killed = false;  ///< SIGKILLed (else it ended by itself with exit_code)
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};

/// Runs `twinbench args` through /bin/sh (after `prefix`, e.g. "cd dir && ulimit -f 8 &&")
/// in a process group of its own and SIGKILLs the group (gnuplot children too) after
/// `seconds`, unless it ended before.
inline KilledRun RunTwinbenchKilledAfter(const std::string& args, double seconds,
                                         const std::string& prefix = "") {
  const std::string file = OutputFileOfThisTest();
  const std::string cmd =
      prefix + " exec " + std::string(TWINBENCH_EXE) + " " + args + " > " + file + " 2>&1";
  KilledRun run;
  const pid_t pid = fork();
  if (pid < 0) return run;
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  run.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.output = ReadFile(file);
  return run;
}

/// The bytes of the files under `dir`.
inline std::uintmax_t FolderBytes(const std::filesystem::path& dir) {
  std::uintmax_t n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) n += e.file_size();
  }
  return n;
}

/// A small tmpfs mounted at `at` (a full disk for the bench to meet), or nothing where
/// mounting is not allowed (not root): mounted() says which.
class SmallDisk {
 public:
  SmallDisk(const std::filesystem::path& at, std::size_t bytes) : at_(at) {
    std::filesystem::create_directories(at);
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = mount("tmpfs", at.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) umount(at_.c_str());
  }
  bool mounted() const { return mounted_; }
  /// Fills the disk but for `free_bytes` (rounded to tmpfs's pages).
  void LeaveFree(std::size_t free_bytes) {
    std::filesystem::remove(at_ / "filler");
    const std::filesystem::space_info s = std::filesystem::space(at_);
    const std::size_t fill = s.available > free_bytes ? s.available - free_bytes : 0;
    std::ofstream(at_ / "filler", std::ios::binary) << std::string(fill, 'x');
  }
  void Empty() { std::filesystem::remove(at_ / "filler"); }

 private:
  std::filesystem::path at_;
  bool mounted_ = false;
};

}  // namespace twinbench::test
