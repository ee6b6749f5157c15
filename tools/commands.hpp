#pragma once
// The verbs of the twinbench command line; main() in twinbench.cpp only parses arguments.

#include <string>

namespace twinbench {

struct RenderOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario name>
  int pose = -1;        ///< -1 = every pose of the scenario
  bool labels = true;
};
/// Renders the twin for the scenario's poses, writes images and JSON, prints the true vs
/// nominal TCP error per pose. Returns the process exit code.
int RunRender(const RenderOptions& options);

struct BenchOptions {
  std::string scenario;
  int render_repeats = 20;
  int ik_poses = 200;
  int equilibrium_repeats = 50;
};
/// Per-stage timings of the foundation: stereo render, equilibrium, IK.
int RunBench(const BenchOptions& options);

}  // namespace twinbench
