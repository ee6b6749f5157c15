// twinbench: verification of a humanoid robot's arm kinematics by 3D registration, on a
// simulated twin. main() parses arguments and calls the library; nothing else.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "sim/scenario.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "twinbench: a digital-twin test bench that verifies a humanoid robot's arm kinematics "
      "by 3D registration of stereo point clouds of its hand"};
  app.require_subcommand(1);

  twinbench::RenderOptions render;
  auto* r = app.add_subcommand(
      "render",
      "Render the twin's stereo pair for the scenario's poses; write left/right PNG, "
      "depth, labels and JSON; print the true vs nominal TCP error");
  r->add_option("scenario", render.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  r->add_option("--out", render.out_dir, "Output folder (default: out/<scenario name>)");
  r->add_option("--pose", render.pose, "Render only this pose index (default: all)")
      ->check(CLI::NonNegativeNumber);
  r->add_flag("!--no-labels", render.labels, "Skip the label images");

  twinbench::BenchOptions bench;
  auto* b = app.add_subcommand("bench", "Benchmarks that print per-stage times");
  b->require_subcommand(1);
  auto* bf = b->add_subcommand("foundation", "Stereo rendering, equilibrium and IK timings");
  bf->add_option("scenario", bench.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  bf->add_option("--repeats", bench.render_repeats, "Rendered stereo pairs per setting")
      ->check(CLI::PositiveNumber);
  bf->add_option("--ik-poses", bench.ik_poses, "Random reachable IK targets")
      ->check(CLI::PositiveNumber);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*r) return twinbench::RunRender(render);
    if (*bf) return twinbench::RunBench(bench);
  } catch (const twinbench::ScenarioError& e) {
    std::fprintf(stderr, "twinbench: scenario error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinbench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
