// Real cameras (core/perception/rectification): a pinhole pair rectifies to itself; the
// twin's rendered pair, distorted and its right camera turned by known amounts, rectifies
// back to depth as accurate (within 10 %) as the undistorted pair's.
#include "core/perception/rectification.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/perception/stereo.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Rectification, APinholePairAlongXRectifiesToItself) {
  CalibratedCamera c;
  c.intrinsics = {780, 580, 732.5, 732.5, 389.5, 289.5};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0, 0);
  const StereoRectification r = MakeStereoRectification(c, c, T);
  EXPECT_NEAR(r.baseline, 0.05, 1e-12);
  EXPECT_NEAR(r.camera.fx, 732.5, 1e-6);
  EXPECT_NEAR(r.camera.cx, 389.5, 1e-6);
  EXPECT_NEAR(r.camera.cy, 289.5, 1e-6);
  EXPECT_LT((r.R_rect_sensor - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // The maps are the identity.
  EXPECT_NEAR(r.left_x.at<float>(100, 200), 200.0f, 1e-3);
  EXPECT_NEAR(r.right_y.at<float>(100, 200), 100.0f, 1e-3);
  CalibratedCamera bad = c;
  bad.distortion = {0.1, 0.2};
  EXPECT_THROW(MakeStereoRectification(bad, c, T), std::invalid_argument);
  EXPECT_THROW(MakeStereoRectification(c, c, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

// Median |depth error| (m) of a cloud in the ideal left camera's frame against the true
// depth, over the hand's pixels.
double MedianDepthError(const PointCloud& cloud_sensor, const test::RenderedHand& h) {
  std::vector<double> e;
  for (const Eigen::Vector3f& p : cloud_sensor.points) {
    const int u = static_cast<int>(std::lround(h.camera.fx * p.x() / p.z() + h.camera.cx));
    const int v = static_cast<int>(std::lround(h.camera.fy * p.y() / p.z() + h.camera.cy));
    if (u < 0 || v < 0 || u >= h.camera.width || v >= h.camera.height) continue;
    if (!h.hand_mask.at<std::uint8_t>(v, u)) continue;
    const float z = h.left_depth.at<float>(v, u);
    if (!(z > 0.0f)) continue;
    e.push_back(std::abs(p.z() - z));
  }
  EXPECT_GT(e.size(), 500u);
  std::sort(e.begin(), e.end());
  return e[e.size() / 2];
}

TEST(Rectification, ADistortedTurnedPairOfTheTwinRectifiesBackToItsDepth) {
  const test::RenderedHand& h = test::RenderDefaultHand(0, /*noise=*/true);
  // The undistorted twin's depth on the hand.
  const StereoCloudResult ideal = StereoCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline);
  const double ideal_error = MedianDepthError(ideal.cloud, h);
  // Real cameras: plumb-bob distortion of a typical lens, the right camera turned by
  // (0.3, -0.4, 0.25) deg.
  CalibratedCamera raw;
  raw.intrinsics = h.camera;
  raw.distortion = {-0.12, 0.08, 4e-4, -3e-4, -0.01};
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.4 * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.25 * kDeg, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const cv::Mat left_raw =
      DistortImage(h.left_rgb, MakeDistortionMap(h.camera, raw, Eigen::Matrix3d::Identity()));
  const cv::Mat right_raw = DistortImage(h.right_rgb, MakeDistortionMap(h.camera, raw, R));
  // Matched as they are, the turned right camera's rows miss the left's.
  const StereoCloudResult unrectified = StereoCloud(left_raw, right_raw, h.camera, h.baseline);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(h.baseline, 0, 0);
  const StereoRectification r = MakeStereoRectification(raw, raw, T);
  cv::Mat left, right;
  Rectify(r, left_raw, right_raw, &left, &right);
  const RectificationError before = MeasureRectification(left_raw, right_raw);
  const RectificationError after = MeasureRectification(left, right);
  EXPECT_GT(after.matches, 100);
  EXPECT_LT(after.median_dy, 0.5);
  EXPECT_GT(before.p95_dy, after.p95_dy);
  const StereoCloudResult rectified = StereoCloud(left, right, r.camera, r.baseline);
  Eigen::Isometry3d T_sensor_rect = Eigen::Isometry3d::Identity();
  T_sensor_rect.linear() = r.R_rect_sensor.transpose();
  const double rectified_error = MedianDepthError(Transformed(rectified.cloud, T_sensor_rect), h);
  RecordProperty("ideal_median_mm", std::to_string(ideal_error * 1e3));
  RecordProperty("rectified_median_mm", std::to_string(rectified_error * 1e3));
  RecordProperty("dy_before_px",
                 std::to_string(before.median_dy) + " / " + std::to_string(before.p95_dy));
  RecordProperty("dy_after_px",
                 std::to_string(after.median_dy) + " / " + std::to_string(after.p95_dy));
  EXPECT_LT(rectified_error, 1.1 * ideal_error) << ideal_error << " " << rectified_error;
  // With the window sub-pixel refinement (default.yaml's) both are far better, and the
  // rectified pair, resampled twice (the lens here, the rectification), loses more of its
  // precision (measured: 0.255 mm ideal, 0.294 rectified with Lanczos resampling, 0.314 with
  // cubic; unrefined 0.582 / 0.594).
  StereoMatcherSettings refine;
  refine.subpixel_radius = 2;
  const double ideal_refined =
      MedianDepthError(StereoCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, refine).cloud, h);
  const double rectified_refined = MedianDepthError(
      Transformed(StereoCloud(left, right, r.camera, r.baseline, refine).cloud, T_sensor_rect), h);
  RecordProperty("ideal_refined_median_mm", std::to_string(ideal_refined * 1e3));
  RecordProperty("rectified_refined_median_mm", std::to_string(rectified_refined * 1e3));
  EXPECT_LT(ideal_refined, 0.6 * ideal_error);
  EXPECT_LT(rectified_refined, 0.6 * rectified_error);
  EXPECT_LT(rectified_refined, 1.2 * ideal_refined);
  // Without the rectification the depth is far worse (or the hand is not matched at all).
  const std::size_t n_unrect = unrectified.cloud.size();
  RecordProperty("unrectified_points", std::to_string(n_unrect));
  if (n_unrect > 1000) {
    const double unrectified_error = MedianDepthError(unrectified.cloud, h);
    RecordProperty("unrectified_median_mm", std::to_string(unrectified_error * 1e3));
    EXPECT_GT(unrectified_error, 1.5 * ideal_error);
  }
}

}  // namespace
}  // namespace twinbench
