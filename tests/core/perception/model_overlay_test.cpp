// The model drawn onto an image: a point lands on its Eq. 2.2-2.5 pixel, the z-buffer keeps
// the near surface (shaded brighter than the far one behind it), the rectification turn is
// applied, points behind the camera are skipped, the twin's hand drawn at its true TCP covers
// the hand in the render, and a wrong image is refused.
#include "core/perception/model_overlay.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

PointCloud Square(double half, double z, int n) {
  PointCloud c;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      c.points.emplace_back(static_cast<float>(-half + 2 * half * i / n),
                            static_cast<float>(-half + 2 * half * j / n), static_cast<float>(z));
    }
  }
  return c;
}

TEST(ModelOverlay, APointLandsOnItsPixel) {
  const PinholeCamera cam;  // 780 x 580, f 732.5, c (389.5, 289.5)
  const cv::Mat black(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  PointCloud one;
  one.points.emplace_back(0.01f, 0.02f, 0.0f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.02, 0.5);  // the point at (0.01, 0.04, 0.5)
  const ModelOverlay o =
      DrawModelOverlay(black, cam, Eigen::Matrix3d::Identity(), one, T, {200, 100, 0}, 1.0, 1);
  // u = 732.5 * 0.02 + 389.5 = 404.15, v = 732.5 * 0.08 + 289.5 = 348.1
  EXPECT_EQ(o.pixels, 1);
  EXPECT_EQ(o.drawn, cv::Rect(404, 348, 1, 1));
  EXPECT_EQ(o.image.at<cv::Vec3b>(348, 404), cv::Vec3b(200, 100, 0));
  EXPECT_EQ(black.at<cv::Vec3b>(348, 404), cv::Vec3b(0, 0, 0)) << "the input is left as it was";
  // The rectified frame turned 90 deg about z: (x, y) -> (-y, x).
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  const ModelOverlay r = DrawModelOverlay(black, cam, Rz, one, T, {200, 100, 0}, 1.0, 1);
  // (-0.04, 0.01, 0.5): u = 389.5 - 58.6 = 330.9, v = 289.5 + 14.65 = 304.15
  EXPECT_EQ(r.drawn, cv::Rect(331, 304, 1, 1));
  // Behind the camera: nothing drawn.
  T.translation().z() = -0.5;
  EXPECT_EQ(DrawModelOverlay(black, cam, Eigen::Matrix3d::Identity(), one, T, {1, 1, 1}).pixels, 0);
}

TEST(ModelOverlay, TheNearSurfaceHidesTheFarOneAndIsBrighter) {
  const PinholeCamera cam;
  const cv::Mat grey(cam.height, cam.width, CV_8UC3, cv::Scalar(100, 100, 100));
  // A 2 cm square at 0.5 m in front of a 6 cm one at 0.55 m (the model's two sides).
  PointCloud model = Square(0.01, 0.0, 60);
  Append(model, Square(0.03, 0.05, 180));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = 0.5;
  const ModelOverlay o =
      DrawModelOverlay(grey, cam, Eigen::Matrix3d::Identity(), model, T, {0, 255, 0}, 1.0);
  // The centre shows the near square at full colour; beside it only the far one, at half.
  const cv::Vec3b centre = o.image.at<cv::Vec3b>(290, 390);
  EXPECT_EQ(centre, cv::Vec3b(0, 255, 0));
  const cv::Vec3b far = o.image.at<cv::Vec3b>(290, 390 + 30);  // 0.041 m out at 0.55 m
  EXPECT_EQ(far, cv::Vec3b(0, 128, 0));
  // The far square spans 0.06 m at 0.55 m: ~80 px.
  EXPECT_NEAR(o.drawn.width, 732.5 * 0.06 / 0.55, 3.0);
  EXPECT_NEAR(o.drawn.height, 732.5 * 0.06 / 0.55, 3.0);
  // Half blended over the grey.
  const ModelOverlay h =
      DrawModelOverlay(grey, cam, Eigen::Matrix3d::Identity(), model, T, {0, 255, 0}, 0.5);
  EXPECT_EQ(h.image.at<cv::Vec3b>(290, 390), cv::Vec3b(50, 178, 50));
}

// On the twin's own render: the hand's exact-depth points, in the TCP frame and drawn at the
// true TCP, cover the hand's pixels in the label image; 5 mm off, a sixth fewer.
TEST(ModelOverlay, TheHandDrawnAtTheTrueTcpCoversTheHandInTheImage) {
  const test::RenderedHand& h = test::RenderDefaultHand(0, /*noise=*/false);
  const PointCloud model = Transformed(h.hand_cloud_sensor, h.T_sensor_tcp.inverse());
  const auto iou = [&](const Eigen::Isometry3d& T) {
    const ModelOverlay o = DrawModelOverlay(h.left_rgb, h.camera, Eigen::Matrix3d::Identity(),
                                            model, T, {0, 255, 0}, 1.0, 1);
    const double both = cv::countNonZero(o.mask & h.hand_mask);
    const double either = cv::countNonZero(o.mask | h.hand_mask);
    return both / either;
  };
  const double at_truth = iou(h.T_sensor_tcp);
  Eigen::Isometry3d off = h.T_sensor_tcp;
  off.translation().x() += 0.005;
  const double shifted = iou(off);
  std::printf("hand pixels covered (IoU): %.3f at the true TCP, %.3f 5 mm off\n", at_truth,
              shifted);
  // Measured: 1.000 and 0.826 (5 mm is ~8 px at the hand's 0.45 m).
  EXPECT_GT(at_truth, 0.99);
  EXPECT_LT(shifted, 0.9);
}

TEST(ModelOverlay, AWrongImageIsRefused) {
  const PinholeCamera cam;
  PointCloud one;
  one.points.emplace_back(0.0f, 0.0f, 0.5f);
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_THROW(DrawModelOverlay(cv::Mat(10, 10, CV_8UC3), cam, Eigen::Matrix3d::Identity(), one, T,
                                {1, 1, 1}),
               std::invalid_argument);
  EXPECT_THROW(DrawModelOverlay(cv::Mat(cam.height, cam.width, CV_8UC1), cam,
                                Eigen::Matrix3d::Identity(), one, T, {1, 1, 1}),
               std::invalid_argument);
  EXPECT_THROW(DrawModelOverlay(cv::Mat(cam.height, cam.width, CV_8UC3), cam,
                                Eigen::Matrix3d::Identity(), one, T, {1, 1, 1}, 1.5),
               std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
