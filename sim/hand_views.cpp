#include "sim/hand_views.hpp"

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/math/pose.hpp"
#include "sim/random_streams.hpp"

namespace twinbench {

cv::Mat HandMask(const mjModel* model, const cv::Mat& labels) {
  std::vector<std::uint8_t> is_hand(model->nbody, 0);
  for (int b = 0; b < model->nbody; ++b) {
    const char* name = mj_id2name(model, mjOBJ_BODY, b);
    const std::string n = name ? name : "";
    is_hand[b] = (n == "hand" || n.rfind("finger_", 0) == 0) ? 255 : 0;
  }
  cv::Mat mask(labels.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < labels.rows; ++r) {
    const int* l = labels.ptr<int>(r);
    auto* m = mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) m[c] = l[c] >= 0 ? is_hand[l[c]] : 0;
  }
  return mask;
}

namespace {
RenderSettings SettingsFor(const Scenario& s, bool noise, bool labels) {
  RenderSettings r = RenderSettingsFor(s);
  if (!noise) r.noise.read_sigma = r.noise.shot_gain = 0.0;
  r.render_labels = labels;
  return r;
}
}  // namespace

HandViewRenderer::HandViewRenderer(const Scenario& scenario, bool camera_noise, bool labels)
    : scenario_(scenario),
      twin_(MakeTwin(scenario)),
      renderer_(std::make_unique<StereoRenderer>(twin_.model(),
                                                 SettingsFor(scenario, camera_noise, labels))) {}

HandView HandViewRenderer::HoldAndRender(const RobotConfiguration& commanded, std::mt19937& rng,
                                         std::uint64_t noise_seed) {
  HandView v;
  v.held = twin_.Hold(commanded, rng);
  v.camera = renderer_->intrinsics();
  v.baseline = twin_.true_kinematics().baseline;
  if (region_of_) {
    v.rendered = HandStereoRegion(v.camera, v.baseline, v.held.T_sensor_tcp_fk, *region_of_);
  }
  v.frame = renderer_->Render(twin_.model(), twin_.data(), noise_seed, v.rendered);
  if (!v.frame.left_labels.empty()) v.hand_mask = HandMask(twin_.model(), v.frame.left_labels);
  return v;
}

namespace {
// The seed of an off-scenario pose's streams (its IK null space, its hold's sensor noise).
unsigned StreamSeed(unsigned scenario_seed, unsigned stream) {
  return scenario_seed ^ (0x9e3779b9u * (stream + 1));
}
}  // namespace

RobotConfiguration CommandedForPose(const Scenario& scenario, const PoseConfig& pose,
                                    unsigned stream, const RobotKinematics& nominal) {
  Scenario s = scenario;
  s.poses.assign(1, pose);
  s.seed = StreamSeed(scenario.seed, stream);
  return CommandedConfiguration(s, 0, nominal);
}

HandView HandViewRenderer::RenderPose(const PoseConfig& pose, unsigned stream,
                                      std::uint64_t noise_seed) {
  const RobotConfiguration commanded = CommandedForPose(scenario_, pose, stream, twin_.nominal());
  std::mt19937 rng =
      PoseStreamRng(StreamSeed(scenario_.seed, stream), stream, PoseStream::kOffScenarioPoseHold);
  return HoldAndRender(commanded, rng, noise_seed);
}

HandView HandViewRenderer::Render(int pose_index, double tcp_z_rotation_deg,
                                  std::uint64_t noise_seed) {
  Scenario s = scenario_;
  PoseConfig& pose = s.poses.at(pose_index);
  if (tcp_z_rotation_deg != 0.0) {
    if (!pose.T_sensor_tcp) {
      throw std::invalid_argument("HandViewRenderer: pose " + std::to_string(pose_index) +
                                  " is given by joint angles and cannot be turned about the TCP");
    }
    pose.T_sensor_tcp = *pose.T_sensor_tcp *
                        PoseFromXyzRpy(Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d(0, 0, tcp_z_rotation_deg * M_PI / 180.0));
  }
  const RobotConfiguration commanded = CommandedConfiguration(s, pose_index, twin_.nominal());
  std::mt19937 rng =
      PoseStreamRng(s.seed, static_cast<unsigned>(pose_index), PoseStream::kScenarioPoseHold);
  return HoldAndRender(commanded, rng, noise_seed);
}

}  // namespace twinbench
