#include <cstdio>
#include <filesystem>
#include <random>

#include "sim/random_streams.hpp"
#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"

namespace twinbench {

namespace {

std::string DefaultOutDir(const std::string& scenario_path) {
  return (std::filesystem::path("out") / std::filesystem::path(scenario_path).stem()).string();
}

}  // namespace

int RunRender(const RenderOptions& options) {
  const Scenario scenario = LoadScenario(options.scenario);
  Twin twin = MakeTwin(scenario);
  RenderSettings settings = RenderSettingsFor(scenario);
  settings.render_labels = options.labels;
  StereoRenderer renderer(twin.model(), settings);
  const CameraIntrinsics k = renderer.intrinsics();

  const std::filesystem::path out =
      options.out_dir.empty() ? DefaultOutDir(options.scenario) : options.out_dir;
  std::filesystem::create_directories(out);
  const int n = static_cast<int>(scenario.poses.size());
  if (options.pose >= n) {
    throw std::out_of_range(scenario.path + ": --pose " + std::to_string(options.pose) +
                            " but the scenario has " + std::to_string(n) + " pose(s)");
  }
  const int first = options.pose < 0 ? 0 : options.pose;
  const int last = options.pose < 0 ? n - 1 : options.pose;
  std::printf("twinbench render %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  for (int i = first; i <= last; ++i) {
    const RobotConfiguration commanded = CommandedConfiguration(scenario, i, twin.nominal());
    // Per-pose streams from (seed, pose): the same numbers whatever else is run.
    std::mt19937 rng =
        PoseStreamRng(scenario.seed, static_cast<unsigned>(i), PoseStream::kScenarioPoseHold);
    const HeldPose held = twin.Hold(commanded, rng);
    const std::uint64_t noise_seed =
        (static_cast<std::uint64_t>(scenario.seed) << 32) | static_cast<std::uint32_t>(i);
    const StereoFrame frame = renderer.Render(twin.model(), twin.data(), noise_seed);

    char stem[32];
    std::snprintf(stem, sizeof(stem), "pose_%03d", i);
    const auto file = [&](const std::string& suffix) {
      return (out / (std::string(stem) + suffix)).string();
    };
    WriteRgbPng(file("_left.png"), frame.left_rgb);
    WriteRgbPng(file("_right.png"), frame.right_rgb);
    WriteDepthPng(file("_depth_left.png"), frame.left_depth);
    WriteDepthPng(file("_depth_right.png"), frame.right_depth);
    WriteDepthPreviewPng(file("_depth_left_preview.png"), frame.left_depth, 0.2, 1.5);
    if (options.labels) {
      WriteLabelPng(file("_labels_left.png"), frame.left_labels);
      WriteLabelPng(file("_labels_right.png"), frame.right_labels);
    }

    nlohmann::json j;
    j["scenario"] = scenario.path;
    j["pose_index"] = i;
    j["seed"] = scenario.seed;
    j["intrinsics"] = IntrinsicsJson(k);
    j["baseline_m"] = twin.nominal().baseline;
    j["depth_png"] = "uint16, 0.1 mm per unit, 0 = no depth, 65535 = 6.5535 m or more";
    j["label_png"] = "uint16, MuJoCo body id + 1, 0 = no geometry; legend in label_legend";
    j["held_pose"] = HeldPoseJson(held);
    const Eigen::Vector3d p = held.T_sensor_tcp_true.translation();
    j["tcp_true_pixel_left"] = {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
    j["label_legend"] = LabelLegendJson(twin.model());
    WriteJson(file(".json"), j);

    std::printf(
        "pose %d: true vs nominal TCP error  world: |e_t| = %.3f mm, e_theta = %.4f deg   "
        "sensor frame: |e_t| = %.3f mm, e_theta = %.4f deg\n",
        i, held.tcp_error_world.e_t * 1e3, held.tcp_error_world.e_theta * 180.0 / M_PI,
        held.tcp_error_sensor.e_t * 1e3, held.tcp_error_sensor.e_theta * 180.0 / M_PI);
    std::printf("        TCP in sensor frame: true (%.4f, %.4f, %.4f) m, FK (%.4f, %.4f, %.4f) m\n",
                p.x(), p.y(), p.z(), held.T_sensor_tcp_fk.translation().x(),
                held.T_sensor_tcp_fk.translation().y(), held.T_sensor_tcp_fk.translation().z());
  }
  return 0;
}

}  // namespace twinbench
