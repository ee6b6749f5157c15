// twinbench depth-sweep (Sec. 6.3): the first pose's TCP moved along the line of sight, the
// registration error of each method against the truth, and the stable range.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

// The longest run of depths where every method is within the tolerance: [start, start+len).
std::pair<std::size_t, std::size_t> StableRange(const std::vector<bool>& good) {
  std::size_t best_start = 0, best_len = 0;
  for (std::size_t a = 0; a < good.size();) {
    if (!good[a]) {
      ++a;
      continue;
    }
    std::size_t b = a;
    while (b < good.size() && good[b]) ++b;
    if (b - a > best_len) {
      best_len = b - a;
      best_start = a;
    }
    a = b;
  }
  return {best_start, best_len};
}

struct Sweep {
  std::vector<std::vector<double>> rows;
  std::vector<double> z;
  std::vector<bool> good;
  std::vector<PlotSeries> series;
};

// Each depth 0.20-0.60 m in 2 cm steps: rendered, measured, printed.
Sweep RunSweep(const CampaignSettings& settings, const FineRegistrationTarget& target,
               const RegistrationPipelineSettings& reg) {
  const Scenario& scenario = settings.scenario;
  const std::vector<RegistrationMethod>& methods = scenario.verification.methods;
  HandViewRenderer renderer(scenario, /*camera_noise=*/true);
  // Sec. 6.3: the first pose's TCP moved along its line of sight.
  const Eigen::Vector3d ray = scenario.poses[0].T_sensor_tcp->translation().normalized();
  Sweep s;
  for (RegistrationMethod m : methods) s.series.push_back({MethodName(m), {}, {}});
  for (int k = 0; 0.20 + 0.02 * k <= 0.6001; ++k) {
    const double z = 0.20 + 0.02 * k;
    PoseConfig pose = scenario.poses[0];
    pose.T_sensor_tcp->translation() = ray * (z / ray.z());
    HandView v;
    try {
      v = renderer.RenderPose(pose, 1000u + k, 500 + k);
    } catch (const std::runtime_error&) {
      std::printf("  %.2f   unreachable\n", z);
      continue;
    }
    const PoseRecord r = MeasurePose({v}, scenario.perception, methods, target, reg);
    std::printf("  %.2f   %8.2f", z, r.true_error.e_t_mm);
    std::vector<double> row = {z, r.true_error.e_t_mm, r.true_error.e_theta_deg};
    bool all_good = true;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const std::optional<RegisteredTcp>& reg_tcp = r.methods[m].registered;
      const double et = reg_tcp ? reg_tcp->registration_error.e_t_mm : -1.0;
      const double eth = reg_tcp ? reg_tcp->registration_error.e_theta_deg : -1.0;
      std::printf("  %15.3f %8.3f", et, eth);
      row.push_back(et);
      row.push_back(eth);
      all_good = all_good && reg_tcp && et <= scenario.verification.verdict.bound_t * 1e3;
      if (reg_tcp) {
        s.series[m].x.push_back(z);
        s.series[m].y.push_back(et);
      }
    }
    std::printf("\n");
    s.rows.push_back(row);
    s.z.push_back(z);
    s.good.push_back(all_good);
  }
  return s;
}

}  // namespace

int RunDepthSweep(const DepthSweepOptions& o) {
  const CampaignSettings settings = ResolveCampaignSettings(o.scenario, {}, o.out_dir, o.model_dir);
  const Scenario& scenario = settings.scenario;
  const VerificationConfig& vc = scenario.verification;
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "depth_sweep");
  std::filesystem::create_directories(out);
  std::printf("twinbench depth-sweep %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  const PointCloud model = LoadRegistrationTarget(settings);
  RegistrationPipelineSettings reg = scenario.registration;
  reg.fine.num_threads = reg.sift.num_threads = 2;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 2;
  const FineRegistrationTarget target(model, reg.fine);
  std::printf("  %-6s %8s", "z (m)", "true mm");
  for (RegistrationMethod m : vc.methods) std::printf("  %8s reg mm  reg deg", MethodName(m));
  std::printf("\n");
  const Sweep s = RunSweep(settings, target, reg);
  std::vector<std::string> header = {"z_m", "true_e_t_mm", "true_e_theta_deg"};
  for (RegistrationMethod m : vc.methods) {
    header.push_back(std::string(MethodName(m)) + "_registration_e_t_mm");
    header.push_back(std::string(MethodName(m)) + "_registration_e_theta_deg");
  }
  WriteCsv((out / "depth_sweep.csv").string(), header, s.rows);
  PlotSpec plot;
  plot.title = "registration error against the truth along the line of sight (Sec. 6.3)";
  plot.xlabel = "TCP depth (m)";
  plot.ylabel = "|e_t| of the registered TCP (mm)";
  plot.series = s.series;
  Plot((out / "depth_sweep").string(), plot);
  const auto [start, len] = StableRange(s.good);
  if (len == 0) {
    std::printf("\nno depth where every method is within %.1f mm of the truth\n",
                vc.verdict.bound_t * 1e3);
  } else {
    std::printf(
        "\nstable range (every method within %.1f mm of the truth): %.2f-%.2f m (thesis: "
        "0.32-0.55 m); the scenario's campaign draws depths from %.2f-%.2f m\n",
        vc.verdict.bound_t * 1e3, s.z[start], s.z[start + len - 1], vc.z_min, vc.z_max);
  }
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace twinbench
