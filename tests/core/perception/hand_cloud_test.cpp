// The whole perception chain in one call, on the default scenario's rendered stereo pair,
// scored against the render's hand labels; and its input contracts.
#include "core/perception/hand_cloud.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>
#include <stdexcept>

#include "core/registration/kdtree.hpp"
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

// The outlier removal's lists, carried to the hand cloud: where they hold a point's 20
// nearest (the GICP covariances' k) they are the 20 nearest within the hand cloud.
TEST(ExtractHandCloud, ItsNeighborsAreTheNearestWithinTheHandCloud) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const HandCloudResult r =
      ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, FkGuess(h.T_sensor_tcp));
  const CloudNeighbors& nb = r.neighbors;
  ASSERT_EQ(nb.size(), r.cloud.size());
  ASSERT_GT(r.cloud.size(), 5000u);
  const KdTree tree(r.cloud.points);
  std::vector<Neighbor> nearest;
  std::size_t held = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (!nb.HoldsNearest(i, 20)) continue;
    ++held;
    tree.KNearest(r.cloud.points[i], 20, nearest);
    for (int m = 0; m < 20; ++m) {
      ASSERT_EQ(nb.index[i * nb.stride + m], nearest[m].index) << "point " << i << ", " << m;
      ASSERT_EQ(nb.sq_distance[i * nb.stride + m], nearest[m].sq_distance);
    }
  }
  std::printf("the lists hold the 20 nearest of %zu of %zu hand points\n", held, r.cloud.size());
  EXPECT_GT(held, r.cloud.size() * 8 / 10);
  // Without the outlier removal there are no lists.
  HandCloudSettings no_outliers;
  no_outliers.remove_outliers = false;
  EXPECT_TRUE(ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline,
                               FkGuess(h.T_sensor_tcp), no_outliers)
                  .neighbors.empty());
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

// The matcher runs on the FK hand box's part of the pair: every exact hand point in the box
// projects into it, it is a fraction of the image, and the hand's points match the whole
// image's (the SGM paths start afresh at the region's border; the margin lets them settle).
// With whole columns (stereo_region_rows off) the box's points are the whole image's to
// 1 in 1000; with the box's rows too OpenCV's 3-way SGBM cuts its row stripes elsewhere, and
// 0.4 % of them move (on the default pose, 558 of 580 rows).
void CheckHandBoxRegion(bool rows) {
  SCOPED_TRACE(rows ? "rows and columns" : "columns");
  const test::RenderedHand& h = test::RenderDefaultHand();
  const Eigen::Isometry3d T = FkGuess(h.T_sensor_tcp);
  HandCloudSettings settings;
  EXPECT_EQ(settings.stereo_region, StereoRegion::kImage);  // the default (README.md)
  settings.stereo_region = StereoRegion::kHandBox;
  settings.stereo_region_rows = rows;
  const cv::Rect region = HandStereoRegion(h.camera, h.baseline, T, settings);
  const cv::Rect image(0, 0, h.camera.width, h.camera.height);
  EXPECT_EQ(region & image, region);
  EXPECT_LT(region.area(), image.area()) << region;
  const PointCloud& exact = h.hand_cloud_sensor;
  const std::vector<int> in_box = InHandBox(exact, T, settings.segmentation);
  ASSERT_GT(in_box.size(), 1000u);
  const int reach = DisparityReach(h.camera, h.baseline, settings.stereo);
  EXPECT_EQ(reach, 48 + 80);  // minDisparity 48 and 80 disparities at 0.29-0.76 m
  StereoMatcherSettings reversed;
  reversed.min_depth = 0.8;
  EXPECT_THROW(DisparityReach(h.camera, h.baseline, reversed), std::invalid_argument);
  for (int i : in_box) {
    const Eigen::Vector3f& p = exact.points[i];
    const double u = h.camera.fx * p.x() / p.z() + h.camera.cx;
    const double v = h.camera.fy * p.y() / p.z() + h.camera.cy;
    // Inside by the margin, or the region reaches the image's edge there.
    const int m = settings.stereo_region_margin;
    ASSERT_GE(u, region.x + reach + (region.x > 0 ? m : 0));
    ASSERT_LT(u, region.br().x - (region.br().x < image.width ? m : 0));
    ASSERT_GE(v, region.y + (region.y > 0 ? m : 0));
    ASSERT_LT(v, region.br().y - (region.br().y < image.height ? m : 0));
  }

  HandCloudSettings whole = settings;
  whole.stereo_region = StereoRegion::kImage;
  EXPECT_EQ(HandStereoRegion(h.camera, h.baseline, T, whole), image);
  const HandCloudResult a =
      ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T, settings);
  const HandCloudResult b =
      ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T, whole);
  EXPECT_EQ(a.region, region);
  EXPECT_EQ(a.stereo.depth.size(), region.size());
  EXPECT_EQ(b.region, image);
  // The region's points carry the whole image's pixel indices: each projects onto its pixel.
  for (std::size_t i = 0; i < a.stereo.cloud.size(); ++i) {
    const Eigen::Vector3f& p = a.stereo.cloud.points[i];
    const int px = a.stereo.cloud.pixels[i];
    ASSERT_NEAR(h.camera.fx * p.x() / p.z() + h.camera.cx, px % h.camera.width, 1e-3);
    ASSERT_NEAR(h.camera.fy * p.y() / p.z() + h.camera.cy, px / h.camera.width, 1e-3);
  }
  // The box's points of both, pixel by pixel.
  std::map<int, float> depth_b;
  for (std::size_t i = 0; i < b.stereo.cloud.size(); ++i) {
    depth_b[b.stereo.cloud.pixels[i]] = b.stereo.cloud.points[i].z();
  }
  const std::vector<int> box_a = InHandBox(a.stereo.cloud, T, settings.segmentation);
  std::size_t same = 0, missing = 0;
  double worst = 0.0;
  for (int i : box_a) {
    const auto it = depth_b.find(a.stereo.cloud.pixels[i]);
    if (it == depth_b.end()) {
      ++missing;
      continue;
    }
    const double dz = std::abs(it->second - a.stereo.cloud.points[i].z());
    same += dz == 0.0 ? 1 : 0;
    worst = std::max(worst, dz);
  }
  std::printf(
      "hand box region %dx%d of %dx%d: %zu box points, %zu identical, %zu not in the "
      "whole image's, worst depth difference %.3g mm; hand %zu vs %zu points\n",
      region.width, region.height, image.width, image.height, box_a.size(), same, missing,
      worst * 1e3, a.hand, b.hand);
  EXPECT_NEAR(double(a.in_box), double(b.in_box), 0.01 * b.in_box);
  if (rows) {
    EXPECT_LT(region.height, image.height);
    EXPECT_GT(double(same), 0.99 * box_a.size());
    EXPECT_LT(double(missing), 0.003 * box_a.size());
  } else {
    EXPECT_EQ(region.height, image.height);
    EXPECT_GT(double(same), 0.999 * box_a.size());
    EXPECT_LT(double(missing), 0.001 * box_a.size());
  }
  EXPECT_NEAR(double(a.hand), double(b.hand), 0.002 * b.hand);
}

TEST(ExtractHandCloud, MatchesTheHandBoxRegionAsTheWholeImageWould) {
  CheckHandBoxRegion(false);
  CheckHandBoxRegion(true);
}

}  // namespace
}  // namespace twinbench
