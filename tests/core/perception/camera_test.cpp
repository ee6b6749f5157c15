#include "core/perception/camera.hpp"

#include <gtest/gtest.h>

#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

TEST(CloudFromDepth, BackProjectsAKnownPlaneExactly) {
  // A fronto-parallel plane at 0.5 m: every pixel becomes (z (u-cx)/fx, z (v-cy)/fy, z).
  PinholeCamera cam;
  cam.width = 40;
  cam.height = 30;
  cam.fx = 50.0;
  cam.fy = 48.0;
  cam.cx = 19.5;
  cam.cy = 14.5;
  cv::Mat depth(30, 40, CV_32FC1, cv::Scalar(0.5f));
  depth.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(5, 6) = 0.0f;
  const PointCloud c = CloudFromDepth(depth, cv::Mat(), cam);
  ASSERT_EQ(c.size(), 40u * 30u - 2u);
  ASSERT_EQ(c.pixels.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int r = c.pixels[i] / 40, col = c.pixels[i] % 40;
    EXPECT_NEAR(c.points[i].x(), 0.5 * (col - 19.5) / 50.0, 1e-7);
    EXPECT_NEAR(c.points[i].y(), 0.5 * (r - 14.5) / 48.0, 1e-7);
    EXPECT_FLOAT_EQ(c.points[i].z(), 0.5f);
  }
  EXPECT_TRUE(CloudFromDepth(depth, cv::Mat(), cam, 0.6, 1.0).empty());
}

TEST(CloudFromDepth, InputContracts) {
  PinholeCamera cam;
  EXPECT_THROW(CloudFromDepth(cv::Mat(580, 780, CV_8UC1), cv::Mat(), cam), std::invalid_argument);
  EXPECT_THROW(CloudFromDepth(cv::Mat(10, 10, CV_32FC1), cv::Mat(), cam), std::invalid_argument);
  EXPECT_THROW(
      CloudFromDepth(cv::Mat(580, 780, CV_32FC1, cv::Scalar(1.f)), cv::Mat(580, 780, CV_8UC1), cam),
      std::invalid_argument);
}

TEST(RenderedHand, HandCloudLiesAroundTheTrueTcp) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  EXPECT_GT(h.hand_cloud_sensor.size(), 20000u);
  const Eigen::Vector3f tcp = h.T_sensor_tcp.translation().cast<float>();
  for (const auto& p : h.hand_cloud_sensor.points) EXPECT_LT((p - tcp).norm(), 0.2f);
  std::printf("rendered hand cloud: %zu points\n", h.hand_cloud_sensor.size());
}

}  // namespace
}  // namespace twinbench
