#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "core/math/pose.hpp"
#include "core/registration/pipeline.hpp"
#include "tools/bench_data.hpp"
#include "tools/commands.hpp"
#include "tools/peers.hpp"
#include "tools/timing.hpp"

namespace twinbench {

namespace {

struct Row {
  std::string name;
  int threads = 1;
  double ms = 0.0;
  PoseError error;
  bool converged = false;
  int iterations = 0;
  double thesis_s = 0.0;  ///< the thesis's time per pose, 0 = none
};

void PrintRow(const Row& r) {
  std::printf("  %-40s %2d  %10.1f ms   %7.3f mm  %7.4f deg   %-3s %4d", r.name.c_str(), r.threads,
              r.ms, r.error.e_t * 1e3, r.error.e_theta * 180.0 / M_PI, r.converged ? "yes" : "no",
              r.iterations);
  if (r.thesis_s > 0.0) std::printf("   thesis %4.0f s", r.thesis_s);
  std::printf("\n");
}

double ThesisSeconds(RegistrationMethod m) {
  switch (m) {  // Tables 6.3-6.8: mean time per pose
    case RegistrationMethod::kFkIcp:
      return 64;
    case RegistrationMethod::kSift:
      return 170;
    case RegistrationMethod::kFpfh:
      return 329;
    case RegistrationMethod::kShot:
      return 731;
    case RegistrationMethod::kCshot:
      return 512;
  }
  return 0;
}

// Every method at one thread count: our fine residuals from H_fk, then every method of
// Ch. 6, each the median of `repeats` timed runs.
void BenchMethods(const Scenario& scenario, const RegistrationBenchData& data, int threads,
                  int repeats) {
  RegistrationPipelineSettings s = scenario.registration;
  s.fine.num_threads = s.sift.num_threads = threads;
  s.fpfh.num_threads = s.shot.num_threads = s.cshot.num_threads = threads;
  // The model was seen from the sensor: its normals point toward it (TCP frame).
  const Eigen::Vector3d viewpoint_model = data.T_tcp_sensor_true.translation();
  s.fpfh.target_viewpoint = s.shot.target_viewpoint = s.cshot.target_viewpoint = viewpoint_model;
  const auto t0 = std::chrono::steady_clock::now();
  const FineRegistrationTarget target(data.model_tcp, s.fine);
  const double prepare_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("  (model prepared once per run: %.1f ms at %d thread%s)\n", prepare_ms, threads,
              threads > 1 ? "s" : "");
  std::vector<std::pair<std::string, std::function<RegistrationResult()>>> runs;
  // Targets are prepared outside the timed runs, once per residual (as a campaign would).
  std::vector<std::unique_ptr<FineRegistrationTarget>> targets;
  for (const auto residual :
       {FineResidual::kPointToPoint, FineResidual::kPointToPlane, FineResidual::kGeneralized}) {
    FineRegistrationSettings f = s.fine;
    f.residual = residual;
    targets.push_back(std::make_unique<FineRegistrationTarget>(data.model_tcp, f));
    const FineRegistrationTarget* t = targets.back().get();
    const std::string name = std::string("ours ") + FineResidualName(residual);
    runs.emplace_back(
        name, [&data, t, f]() { return RegisterFine(data.source_sensor, *t, data.H_fk, f); });
  }
  for (const RegistrationMethod m : AllMethods()) {
    runs.emplace_back(std::string("method ") + MethodName(m), [&, m]() {
      return RegisterWithMethod(m, data.source_sensor, target, data.H_fk, s);
    });
  }
  for (auto& [name, run] : runs) {
    Row row;
    row.name = name;
    row.threads = threads;
    std::vector<double> times;
    RegistrationResult r;
    for (int k = 0; k < repeats; ++k) {
      const auto a = std::chrono::steady_clock::now();
      r = run();
      times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
    row.ms = Median(times);
    row.error = ComputePoseError(r.T_target_source, data.T_tcp_sensor_true);
    row.converged = r.converged;
    row.iterations = r.iterations;
    if (name.rfind("method ", 0) == 0) row.thesis_s = ThesisSeconds(*ParseMethod(name.substr(7)));
    PrintRow(row);
  }
}

// Where the error of the fine stage comes from: the same loop (1 m, the thesis's) and a
// 1 cm correspondence limit, on the source as segmented, on its points that are truly the
// hand's (perfect segmentation), and on the exact hand (no stereo error at all).
void ErrorSources(const Scenario& scenario, const RegistrationBenchData& data) {
  std::printf("\n  where the error comes from (ours point-to-point / gicp from H_fk, 1 thread):\n");
  std::printf("  %-44s %7s  %10s  %11s\n", "source", "points", "|e_t|", "e_theta");
  const std::pair<const char*, const PointCloud*> sources[] = {
      {"as segmented", &data.source_sensor},
      {"on hand labels only", &data.source_hand_labels},
      {"exact depth, hand only", &data.source_exact}};
  for (const auto residual : {FineResidual::kPointToPoint, FineResidual::kGeneralized}) {
    for (const double d_max : {1.0, 0.01}) {
      FineRegistrationSettings f = scenario.registration.fine;
      f.residual = residual;
      f.max_correspondence_distance = d_max;
      const FineRegistrationTarget t(data.model_tcp, f);
      for (const auto& [what, cloud] : sources) {
        const RegistrationResult r = RegisterFine(*cloud, t, data.H_fk, f);
        const PoseError e = ComputePoseError(r.T_target_source, data.T_tcp_sensor_true);
        char name[96];
        std::snprintf(name, sizeof(name), "%s, %s, d_max %g m", FineResidualName(residual), what,
                      d_max);
        std::printf("  %-44s %7zu  %7.3f mm  %7.4f deg\n", name, cloud->size(), e.e_t * 1e3,
                    e.e_theta * 180.0 / M_PI);
      }
    }
  }
}

// How far the fine stage's end point moves when a few points of its source go: the source
// (as segmented, and the exact hand) registered whole and with 1 % of its points dropped
// (8 seeded draws), the scenario's fine stage and refinement (RegisterFineAndRefine). The
// stage ends at a stationary point of its cost, so this is the cost's own sensitivity: with
// least squares a few heavy pairs (GICP's normal weights, the silhouette's band) steer it,
// and the robust loss (gicp_robust_scale) takes them down.
void Repeatability(const Scenario& scenario, const RegistrationBenchData& data) {
  std::printf(
      "\n  repeatability (the scenario's fine stage; 1 %% of the source dropped, 8 draws):\n");
  std::printf("  %-26s %7s  %13s  %13s  %13s\n", "source", "points", "whole: e_t", "moved: rms",
              "max");
  const FineRegistrationSettings& f = scenario.registration.fine;
  const FineRegistrationTarget t(data.model_tcp, f);
  const std::pair<const char*, const PointCloud*> sources[] = {
      {"as segmented", &data.source_sensor}, {"exact depth, hand only", &data.source_exact}};
  for (const auto& [what, cloud] : sources) {
    const RegistrationResult whole = RegisterFineAndRefine(*cloud, t, data.H_fk, f);
    const PoseError e = ComputePoseError(whole.T_target_source, data.T_tcp_sensor_true);
    double sum_t = 0.0, sum_r = 0.0, max_t = 0.0, max_r = 0.0;
    const int draws = 8;
    for (int k = 0; k < draws; ++k) {
      std::mt19937 rng(1000 + k);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      std::vector<int> keep;
      for (int i = 0; i < static_cast<int>(cloud->size()); ++i) {
        if (u(rng) >= 0.01) keep.push_back(i);
      }
      const RegistrationResult r = RegisterFineAndRefine(Subset(*cloud, keep), t, data.H_fk, f);
      const PoseError d = ComputePoseError(r.T_target_source, whole.T_target_source);
      sum_t += d.e_t * d.e_t, sum_r += d.e_theta * d.e_theta;
      max_t = std::max(max_t, d.e_t), max_r = std::max(max_r, d.e_theta);
    }
    const double deg = 180.0 / M_PI;
    std::printf("  %-26s %7zu  %6.3f mm %6.4f deg  %6.3f mm %6.4f deg  %6.3f mm %6.4f deg\n", what,
                cloud->size(), e.e_t * 1e3, e.e_theta * deg, std::sqrt(sum_t / draws) * 1e3,
                std::sqrt(sum_r / draws) * deg, max_t * 1e3, max_r * deg);
  }
}

// PCL's stock ICP / GICP and Open3D's, on the same data from the same start.
void Peers(const RegistrationBenchData& data, const std::vector<int>& thread_counts) {
  std::printf("\n  peers (same data, same start):\n");
  std::vector<PeerResult> peers = RunPclPeers(data.source_sensor, data.model_tcp, data.H_fk);
  for (const int threads : thread_counts) {
    for (auto& p : RunOpen3dPeers(data.source_sensor, data.model_tcp, data.H_fk, threads)) {
      p.name += " (" + std::to_string(threads) + " th)";
      peers.push_back(p);
    }
  }
  if (!HaveOpen3d()) std::printf("  (Open3D: not built; configure with it installed)\n");
  for (const auto& p : peers) {
    Row row;
    row.name = p.name;
    row.ms = p.ms;
    row.error = ComputePoseError(p.T_target_source, data.T_tcp_sensor_true);
    row.converged = p.converged;
    PrintRow(row);
  }
}

}  // namespace

int RunRegistrationBench(const RegistrationBenchOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  std::printf("twinbench bench registration %s\n", scenario.path.c_str());
  const RegistrationBenchData data = MakeRegistrationBenchData(scenario);
  const PoseError start = ComputePoseError(data.H_fk, data.T_tcp_sensor_true);
  std::printf(
      "data: model %zu points (exact views, TCP frame), source %zu points (stereo, "
      "filtered, segmented)\n",
      data.model_tcp.size(), data.source_sensor.size());
  std::printf(
      "      stereo %.1f ms, filters + segmentation %.1f ms; FK pre-guess H_fk is "
      "%.3f mm / %.4f deg from the truth\n",
      data.stereo_ms, data.filters_ms, start.e_t * 1e3, start.e_theta * 180.0 / M_PI);
  std::printf("\n  %-40s %2s  %13s   %10s  %11s   %-3s %4s\n", "method", "th", "median time",
              "|e_t|", "e_theta", "cnv", "iter");
  for (const int threads : o.threads) BenchMethods(scenario, data, threads, o.repeats);
  ErrorSources(scenario, data);
  Repeatability(scenario, data);
  if (o.peers) Peers(data, o.threads);
  std::printf(
      "\nerrors are of the registered pose against the twin's truth (model <- source);\n"
      "thesis times are its mean per pose (Tables 6.3-6.8), on a 2012 machine.\n");
  return 0;
}

}  // namespace twinbench
