#include "tools/bench_data.hpp"

#include <utility>

#include "core/perception/filters.hpp"
#include "core/perception/hand_cloud.hpp"
#include "sim/hand_views.hpp"
#include "sim/model_views.hpp"

namespace twinbench {

PointCloud MakeStereoHandCloud(const Scenario& scenario, double leaf,
                               Eigen::Isometry3d* T_sensor_tcp_true,
                               Eigen::Isometry3d* T_sensor_tcp_fk, double* stereo_ms,
                               double* filters_ms, PointCloud* hand_labels_only,
                               PointCloud* exact_hand) {
  HandViewRenderer noisy(scenario, /*camera_noise=*/true);
  const HandView v = noisy.Render(0, 0.0, 11);
  HandCloudSettings settings = scenario.perception;
  settings.voxel_leaf = leaf;
  HandCloudResult hand = ExtractHandCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline,
                                          v.held.T_sensor_tcp_fk, settings);
  if (stereo_ms) *stereo_ms = hand.stereo_ms;
  if (filters_ms) *filters_ms = hand.filters_ms;
  if (hand_labels_only) {
    std::vector<int> on_hand;
    for (std::size_t i = 0; i < hand.cloud.size(); ++i) {
      if (v.hand_mask.at<std::uint8_t>(hand.cloud.pixels[i])) on_hand.push_back(int(i));
    }
    *hand_labels_only = Subset(hand.cloud, on_hand);
  }
  if (exact_hand) {
    cv::Mat depth(v.frame.left_depth.size(), CV_32FC1, cv::Scalar(0));
    v.frame.left_depth.copyTo(depth, v.hand_mask);
    const PointCloud exact = CloudFromDepth(depth, v.frame.left_rgb, v.camera);
    *exact_hand = leaf > 0.0 ? VoxelGrid(exact, VoxelGridSettings{leaf}) : exact;
  }
  if (T_sensor_tcp_true) *T_sensor_tcp_true = v.held.T_sensor_tcp_true;
  if (T_sensor_tcp_fk) *T_sensor_tcp_fk = v.held.T_sensor_tcp_fk;
  return std::move(hand.cloud);
}

RegistrationBenchData MakeRegistrationBenchData(const Scenario& scenario) {
  RegistrationBenchData data;
  data.model_tcp = DesignHandModel(scenario, 0, {-40.0, -20.0, 0.0, 20.0, 40.0}, 0.001);
  Eigen::Isometry3d T_true, T_fk;
  data.source_sensor =
      MakeStereoHandCloud(scenario, 0.0015, &T_true, &T_fk, &data.stereo_ms, &data.filters_ms,
                          &data.source_hand_labels, &data.source_exact);
  data.T_tcp_sensor_true = T_true.inverse();
  data.H_fk = T_fk.inverse();
  return data;
}

}  // namespace twinbench
