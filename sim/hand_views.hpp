#pragma once
// Views of the twin's hand: a scenario pose, optionally with the hand turned about its TCP
// z axis (the thesis's view sequences, Sec. 4.1), held, rendered, with the hand's pixels
// known from the label image. Test data, benchmark data and datasets come from here.

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <random>

#include "core/perception/hand_cloud.hpp"
#include "sim/scenario.hpp"
#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"

namespace twinbench {

struct HandView {
  CameraIntrinsics camera;
  double baseline = 0.05;  ///< m, the true rig's
  StereoFrame frame;       ///< left / right RGB, depth, labels
  /// CV_8UC1, 255 where the left label is the hand (palm or finger); empty when rendered
  /// without labels.
  cv::Mat hand_mask;
  HeldPose held;  ///< joint data, true and FK poses
  /// A rectified real pair (a replayed dataset): `camera`, `baseline` and the images are the
  /// rectified pair's, whose left frame is the sensor frame turned by this
  /// (p_rect = R_rect_sensor p_sensor). The twin's cameras are rectified already: identity.
  Eigen::Matrix3d R_rect_sensor = Eigen::Matrix3d::Identity();
  /// The pixels rendered (StereoRenderer::Render's region); outside it the images show the
  /// renderer's frame. Empty: the whole image.
  cv::Rect rendered;
};

/// CV_8UC1 mask of the pixels whose label is a hand body ("hand" or "finger_*").
cv::Mat HandMask(const mjModel* model, const cv::Mat& labels);

/// Holds one twin and one renderer for many views of the same scenario.
class HandViewRenderer {
 public:
  /// camera_noise = false renders noise-free images (exact test data). labels = false skips
  /// the label pass (two of the four render passes per frame): no labels and no hand mask,
  /// for users that only need the images (the campaign).
  HandViewRenderer(const Scenario& scenario, bool camera_noise = true, bool labels = true);
  /// Renders scenario pose `pose_index`; for a TCP-target pose the target is first turned
  /// by `tcp_z_rotation_deg` about its own z (joint-angle poses ignore the rotation and
  /// throw std::invalid_argument if it is non-zero). Deterministic in (pose, angle, seed).
  HandView Render(int pose_index, double tcp_z_rotation_deg = 0.0, std::uint64_t noise_seed = 1);

  /// Renders a pose that is not in the scenario (e.g. a random campaign pose), the same way;
  /// the IK's null-space stream comes from (scenario seed, stream).
  HandView RenderPose(const PoseConfig& pose, unsigned stream, std::uint64_t noise_seed = 1);

  /// From now on renders only what ExtractHandCloud with `perception` reads of each view:
  /// its stereo region (HandStereoRegion at the held pose's FK), the rest framed
  /// (StereoRenderer::Render). The region's pixels are the whole render's byte for byte, so
  /// the hand clouds are the same; users of the whole image (datasets, pictures, the model
  /// build) keep the default.
  void RenderOnlyStereoRegion(const HandCloudSettings& perception) { region_of_ = perception; }

  Twin& twin() { return twin_; }
  /// The rendered cameras' intrinsics.
  CameraIntrinsics camera() const { return renderer_->intrinsics(); }

 private:
  HandView HoldAndRender(const RobotConfiguration& commanded, std::mt19937& rng,
                         std::uint64_t noise_seed);

  Scenario scenario_;
  Twin twin_;
  std::unique_ptr<StereoRenderer> renderer_;
  std::optional<HandCloudSettings> region_of_;
};

/// The commanded configuration HandViewRenderer::RenderPose(pose, stream) holds: the IK on
/// the nominal model with the null-space stream of (scenario seed, stream). Throws
/// std::runtime_error when the arm cannot reach the pose.
RobotConfiguration CommandedForPose(const Scenario& scenario, const PoseConfig& pose,
                                    unsigned stream, const RobotKinematics& nominal);

}  // namespace twinbench
