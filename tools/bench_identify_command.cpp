// `twinbench bench identify`: the identification engine's speed on a log with a known truth
// (synth-log of an identify config): reading the log, then every rung's fit and its k-fold
// cross-validation, the calibrated URDF; median of repeats.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "tools/engine/identify_engine.hpp"
#include "tools/identify_commands.hpp"

namespace twinbench {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int RunIdentifyBench(const IdentifyBenchOptions& o) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "twinbench_bench_identify";
  std::filesystem::remove_all(dir);
  SynthLogOptions synth;
  synth.config = o.config;
  synth.out_dir = dir.string();
  synth.samples = o.samples;
  synth.seed = o.seed;
  if (RunSynthLog(synth) != 0) return 1;
  std::vector<double> read, total, urdf;
  std::vector<std::vector<double>> fit, cv;
  IdentifyInputs in;
  for (int r = 0; r < o.repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    in = LoadIdentifyInputs((dir / "identify.yaml").string());
    read.push_back(Since(t0));
    in.config.settings.threads = o.threads;
    const auto t1 = std::chrono::steady_clock::now();
    const IdentifyResult result = RunIdentify(in);
    total.push_back(Since(t1));
    const auto& rungs = result.identification.rungs;
    fit.resize(rungs.size());
    cv.resize(rungs.size());
    double rung_sum = 0.0;
    for (std::size_t k = 0; k < rungs.size(); ++k) {
      fit[k].push_back(rungs[k].seconds_fit);
      cv[k].push_back(rungs[k].seconds_cv);
      rung_sum += rungs[k].seconds_fit + rungs[k].seconds_cv;
    }
    urdf.push_back(total.back() - rung_sum);
    if (r + 1 == o.repeats) {
      std::printf(
          "\n%d samples, %d frame measurements, %zu frames, %zu rungs, %d-fold "
          "cross-validation, %d threads; median of %d runs\n",
          result.identification.samples, result.identification.blocks, in.problem.frames.size(),
          rungs.size(), in.config.settings.folds, o.threads, o.repeats);
      std::printf("  %-30s %10s %8s %8s %8s %10s\n", "stage", "parameters", "used", "fit s", "CV s",
                  "CV RMS mm");
      std::printf("  %-30s %10s %8s %8.3f\n", "read config, URDF and log", "", "", Median(read));
      for (std::size_t k = 0; k < rungs.size(); ++k) {
        int used = 0;
        for (const TreeEstimate& e : rungs[k].parameters) used += e.identifiable;
        std::printf("  %-30s %10zu %8d %8.3f %8.3f %10.4f\n",
                    ("rung " + std::to_string(k + 1) + " '" + rungs[k].name + "'").c_str(),
                    rungs[k].parameters.size(), used, Median(fit[k]), Median(cv[k]),
                    rungs[k].cv.rms_t * 1e3);
      }
      std::printf("  %-30s %10s %8s %8.3f\n", "truth, calibrated URDF, check", "", "",
                  Median(urdf));
      std::printf("  %-30s %10s %8s %8.3f   (the issue's budget: 5 s on 2 cores)\n",
                  "identify in all", "", "", Median(total));
    }
  }
  return 0;
}

}  // namespace twinbench
