#include "support/rendered_hand.hpp"

#include <map>
#include <mutex>

#include "sim/hand_views.hpp"
#include "test_paths.hpp"

namespace twinbench::test {

namespace {
PointCloud MaskedCloud(const HandView& v) {
  cv::Mat masked(v.frame.left_depth.size(), CV_32FC1, cv::Scalar(0));
  v.frame.left_depth.copyTo(masked, v.hand_mask);
  return CloudFromDepth(masked, v.frame.left_rgb, v.camera);
}
}  // namespace

const RenderedHand& RenderDefaultHand(int pose_index, bool noise) {
  static std::mutex mutex;
  static std::map<std::pair<int, bool>, RenderedHand> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(pose_index, noise);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;

  HandViewRenderer renderer(LoadScenario(SourcePath("scenarios/default.yaml")), noise);
  const HandView v = renderer.Render(pose_index, 0.0, 7);
  RenderedHand h;
  h.camera = v.camera;
  h.baseline = v.baseline;
  h.left_rgb = v.frame.left_rgb;
  h.right_rgb = v.frame.right_rgb;
  h.left_depth = v.frame.left_depth;
  h.right_depth = v.frame.right_depth;
  h.left_labels = v.frame.left_labels;
  h.hand_mask = v.hand_mask;
  h.hand_cloud_sensor = MaskedCloud(v);
  h.T_sensor_tcp = v.held.T_sensor_tcp_true;
  return cache.emplace(key, std::move(h)).first->second;
}

PointCloud HandViewInTcpFrame(double angle_deg) {
  HandViewRenderer renderer(LoadScenario(SourcePath("scenarios/default.yaml")), false);
  const HandView v = renderer.Render(0, angle_deg, 1);
  return Transformed(MaskedCloud(v), v.held.T_sensor_tcp_true.inverse());
}

}  // namespace twinbench::test
