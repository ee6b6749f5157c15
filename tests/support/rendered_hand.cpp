#include "support/rendered_hand.hpp"

#include <map>
#include <mutex>
#include <random>
#include <string>

#include "core/kinematics/ik.hpp"
#include "core/math/pose.hpp"
#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"
#include "test_paths.hpp"

namespace twinbench::test {

namespace {

cv::Mat HandMask(const mjModel* m, const cv::Mat& labels) {
  std::vector<bool> is_hand(m->nbody, false);
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    const std::string n = name ? name : "";
    is_hand[b] = n == "hand" || n.rfind("finger_", 0) == 0;
  }
  cv::Mat mask(labels.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < labels.rows; ++r) {
    for (int c = 0; c < labels.cols; ++c) {
      const int b = labels.at<int>(r, c);
      if (b >= 0 && is_hand[b]) mask.at<std::uint8_t>(r, c) = 255;
    }
  }
  return mask;
}

PointCloud MaskedCloud(const cv::Mat& depth, const cv::Mat& rgb, const cv::Mat& mask,
                       const PinholeCamera& camera) {
  cv::Mat masked(depth.size(), CV_32FC1, cv::Scalar(0));
  depth.copyTo(masked, mask);
  return CloudFromDepth(masked, rgb, camera);
}

}  // namespace

const RenderedHand& RenderDefaultHand(int pose_index, bool noise) {
  static std::mutex mutex;
  static std::map<std::pair<int, bool>, RenderedHand> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(pose_index, noise);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;

  const Scenario scenario = LoadScenario(SourcePath("scenarios/default.yaml"));
  Twin twin = MakeTwin(scenario);
  RenderSettings settings;
  settings.background = scenario.environment.background;
  settings.exposure_ms = scenario.environment.exposure_ms;
  settings.shadows = scenario.environment.shadows;
  settings.noise = scenario.camera_noise;
  if (!noise) settings.noise.read_sigma = settings.noise.shot_gain = 0.0;
  StereoRenderer renderer(twin.model(), settings);
  std::mt19937 rng(1);
  const HeldPose held =
      twin.Hold(CommandedConfiguration(scenario, pose_index, twin.nominal()), rng);
  const StereoFrame frame = renderer.Render(twin.model(), twin.data(), 7);

  RenderedHand h;
  h.camera = renderer.intrinsics();
  h.baseline = twin.true_kinematics().baseline;
  h.left_rgb = frame.left_rgb;
  h.right_rgb = frame.right_rgb;
  h.left_depth = frame.left_depth;
  h.right_depth = frame.right_depth;
  h.left_labels = frame.left_labels;
  h.hand_mask = HandMask(twin.model(), frame.left_labels);
  h.hand_cloud_sensor = MaskedCloud(frame.left_depth, frame.left_rgb, h.hand_mask, h.camera);
  h.T_sensor_tcp = held.T_sensor_tcp_true;
  return cache.emplace(key, std::move(h)).first->second;
}

PointCloud HandViewInTcpFrame(double angle_deg) {
  Scenario scenario = LoadScenario(SourcePath("scenarios/default.yaml"));
  PoseConfig& pose = scenario.poses.at(0);
  pose.T_sensor_tcp =
      *pose.T_sensor_tcp *
      PoseFromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, angle_deg * M_PI / 180.0));
  Twin twin = MakeTwin(scenario);
  RenderSettings settings;
  settings.background = scenario.environment.background;
  settings.noise.read_sigma = settings.noise.shot_gain = 0.0;
  StereoRenderer renderer(twin.model(), settings);
  std::mt19937 rng(1);
  const HeldPose held = twin.Hold(CommandedConfiguration(scenario, 0, twin.nominal()), rng);
  const StereoFrame frame = renderer.Render(twin.model(), twin.data(), 1);
  const PointCloud cloud_sensor =
      MaskedCloud(frame.left_depth, frame.left_rgb, HandMask(twin.model(), frame.left_labels),
                  renderer.intrinsics());
  return Transformed(cloud_sensor, held.T_sensor_tcp_true.inverse());
}

}  // namespace twinbench::test
