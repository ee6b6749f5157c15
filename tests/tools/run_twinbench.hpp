#pragma once
// The twinbench program as a user runs it, for the command-line suites: its exit code, and
// what it printed (stdout and stderr) when asked.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace twinbench::test {

inline int RunTwinbench(const std::string& args, std::string* output = nullptr) {
  const std::string file = ::testing::TempDir() + "/twinbench_output_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const std::string cmd = std::string(TWINBENCH_EXE) + " " + args + " > " + file + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (output) {
    std::ifstream in(file);
    output->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace twinbench::test
