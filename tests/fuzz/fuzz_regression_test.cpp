// Every fuzz target on its seeds and on every input a fuzzer once crashed on
// (tests/fuzz/regressions/<target>/): each must read as data or as the reader's own error.
// Runs in every build (the libFuzzer programs need clang; these inputs do not).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "tests/fuzz/fuzz_targets.hpp"

namespace twinbench::fuzz {
namespace {

namespace fs = std::filesystem;

// The seeds tools/fuzz.sh gathers for a target: the repository's own files of its kind,
// the seeds kept for it, and its regressions.
std::vector<fs::path> Inputs(const std::string& target) {
  const fs::path src = TWINBENCH_SOURCE_DIR;
  std::vector<fs::path> files;
  const auto add_dir = [&](const fs::path& dir, const std::string& ext = "") {
    if (!fs::is_directory(dir)) return;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && (ext.empty() || e.path().extension() == ext)) {
        files.push_back(e.path());
      }
    }
  };
  if (target == "scenario") add_dir(src / "scenarios", ".yaml");
  if (target == "identify") add_dir(src / "scenarios" / "identify", ".yaml");
  if (target == "urdf") {
    add_dir(src / "models", ".urdf");
    add_dir(src / "models" / "robots", ".urdf");
  }
  if (target == "poses_jsonl") {
    for (const auto& e : fs::directory_iterator(src / "tests" / "data" / "golden")) {
      if (fs::exists(e.path() / "poses.jsonl")) files.push_back(e.path() / "poses.jsonl");
    }
  }
  add_dir(src / "tests" / "fuzz" / "seeds" / target);
  add_dir(src / "tests" / "fuzz" / "regressions" / target);
  return files;
}

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(FuzzRegressions, EveryTargetReadsItsSeedsAndRegressions) {
  for (const NamedTarget& t : Targets()) {
    const std::vector<fs::path> inputs = Inputs(t.name);
    EXPECT_FALSE(inputs.empty()) << t.name << ": no seeds";
    for (const fs::path& file : inputs) {
      const std::string bytes = Bytes(file);
      EXPECT_NO_THROW(t.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()))
          << t.name << ": " << file;
    }
  }
}

// The targets themselves on inputs with known outcomes: empty and garbage bytes are the
// readers' own errors, not crashes.
TEST(FuzzRegressions, EmptyAndGarbageInputsAreTheReadersErrors) {
  const std::string garbage = "\x01\xff{[:\n\0\x7f ---\n- - -\n<robot name=\"\"><link/></robot>";
  for (const NamedTarget& t : Targets()) {
    EXPECT_NO_THROW(t.run(nullptr, 0)) << t.name;
    EXPECT_NO_THROW(t.run(reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size()))
        << t.name;
  }
}

}  // namespace
}  // namespace twinbench::fuzz
