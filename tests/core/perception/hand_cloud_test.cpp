// The whole perception chain in one call, on the default scenario's rendered stereo pair,
// scored against the render's hand labels; and its input contracts.
#include "core/perception/hand_cloud.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// What FK believes: the true TCP 3 mm and 0.5 deg off (the default scenario's size).
Eigen::Isometry3d FkGuess(const Eigen::Isometry3d& T_true) {
  Eigen::Isometry3d T = T_true;
  T.translation() += Eigen::Vector3d(0.002, -0.0015, 0.0016);
  T.linear() = T.linear() *
               Eigen::AngleAxisd(0.5 * kPi / 180, Eigen::Vector3d(1, 1, 0).normalized()).matrix();
  return T;
}

TEST(ExtractHandCloud, KeepsTheHandOfTheRenderedPair) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const HandCloudResult r =
      ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, FkGuess(h.T_sensor_tcp));
  // Every stage only removes points.
  EXPECT_GE(r.valid, r.near);
  EXPECT_GE(r.near, r.in_box);
  EXPECT_GE(r.in_box, r.voxels);
  EXPECT_GE(r.voxels, r.inliers);
  EXPECT_GE(r.inliers, r.hand);
  EXPECT_EQ(r.hand, r.cloud.size());
  EXPECT_EQ(r.valid, r.stereo.cloud.size());
  ASSERT_TRUE(r.cloud.has_pixels());
  ASSERT_TRUE(r.cloud.has_colors());
  // Against the labels: most kept points are the hand's, and the hand's 2 mm voxels are
  // mostly kept (each voxel carries the pixel of its member nearest the centroid).
  std::size_t on_hand = 0;
  for (const int px : r.cloud.pixels) on_hand += h.hand_mask.at<std::uint8_t>(px) ? 1 : 0;
  const double precision = double(on_hand) / r.cloud.size();
  EXPECT_GT(precision, 0.75) << on_hand << " of " << r.cloud.size();
  // The hand's area at 2 mm: the exact hand cloud voxelized, in the sensor frame.
  const std::size_t hand_voxels = VoxelGrid(h.hand_cloud_sensor).size();
  EXPECT_GT(double(on_hand), 0.8 * hand_voxels) << hand_voxels;
  EXPECT_LT(double(r.cloud.size()), 1.6 * hand_voxels);
  // Every kept point lies near the true hand.
  const Eigen::Isometry3f T_tcp_sensor = h.T_sensor_tcp.inverse().cast<float>();
  for (const Eigen::Vector3f& p : r.cloud.points) {
    ASSERT_LT((T_tcp_sensor * p).norm(), 0.2f);
  }
}

TEST(ExtractHandCloud, SameInputSameCloud) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const Eigen::Isometry3d T = FkGuess(h.T_sensor_tcp);
  const HandCloudResult a = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T);
  const HandCloudResult b = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    ASSERT_EQ(a.cloud.points[i], b.cloud.points[i]);
  }
}

TEST(ExtractHandCloud, NoVoxelGridNoOutlierRemovalKeepsMorePoints) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  HandCloudSettings raw;
  raw.voxel_leaf = 0.0;
  raw.remove_outliers = false;
  const Eigen::Isometry3d T = FkGuess(h.T_sensor_tcp);
  const HandCloudResult r = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T, raw);
  const HandCloudResult d = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T);
  EXPECT_EQ(r.voxels, r.in_box);
  EXPECT_EQ(r.inliers, r.voxels);
  EXPECT_GT(r.hand, 2 * d.hand);
}

TEST(ExtractHandCloud, HandOutOfViewIsAnEmptyResultNotAnError) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  Eigen::Isometry3d far = h.T_sensor_tcp;
  far.translation() += Eigen::Vector3d(1.0, 0.0, 0.0);
  const HandCloudResult r = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, far);
  EXPECT_TRUE(r.cloud.empty());
  EXPECT_EQ(r.in_box, 0u);
  EXPECT_GT(r.valid, 0u);
}

TEST(ExtractHandCloud, BadSettingsAreErrorsNamingTheField) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  HandCloudSettings leaf;
  leaf.voxel_leaf = -0.001;
  try {
    ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, h.T_sensor_tcp, leaf);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_leaf"), std::string::npos) << e.what();
  }
  HandCloudSettings k;
  k.outliers.k = 0;
  EXPECT_THROW(ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, h.T_sensor_tcp, k),
               std::invalid_argument);
  EXPECT_THROW(ExtractHandCloud(cv::Mat(), h.right_rgb, h.camera, h.baseline, h.T_sensor_tcp),
               std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
