// The whole perception chain in one call, on the default scenario's rendered stereo pair,
// scored against the render's hand labels; and its input contracts.
#include "core/perception/hand_cloud.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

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

// The two-way refinement (stereo.subpixel_symmetric) in the chain: only the points of the
// FK box's pixels move (those the window refinement refines), no pixel gains or loses its
// point, and the moved points' depth comes closer to the renderer's on the hand (measured:
// 44616 of 118456 points moved, median |dz| on the hand 0.2265 -> 0.2049 mm).
TEST(ExtractHandCloud, SymmetricRefinementMovesTheBoxPointsOnly) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const Eigen::Isometry3d T = FkGuess(h.T_sensor_tcp);
  HandCloudSettings settings;
  settings.stereo_region = StereoRegion::kHandBox;
  settings.stereo.subpixel_radius = 2;
  HandCloudSettings symmetric = settings;
  symmetric.stereo.subpixel_symmetric = true;
  const HandCloudResult one = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T,
                                               settings);
  const HandCloudResult two = ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T,
                                               symmetric);
  const PointCloud& a = one.stereo.cloud;
  const PointCloud& b = two.stereo.cloud;
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.pixels, b.pixels);
  // The box the refined pixels' matched points fell in, grown by the refinement's reach (at
  // most 1 px of disparity: ~6 mm of depth at 0.45 m).
  HandSegmentationSettings grown = settings.segmentation;
  grown.box_min -= Eigen::Vector3d::Constant(0.01);
  grown.box_max += Eigen::Vector3d::Constant(0.01);
  std::vector<char> in_box(a.size(), 0);
  for (const int i : InHandBox(a, T, grown)) in_box[i] = 1;
  int moved = 0, moved_outside = 0;
  std::vector<double> err_one, err_two;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a.points[k] == b.points[k]) continue;
    ++moved;
    if (!in_box[k]) ++moved_outside;
    const int u = a.pixels[k] % h.camera.width, v = a.pixels[k] / h.camera.width;
    const float z = h.left_depth.at<float>(v, u);
    if (!h.hand_mask.at<std::uint8_t>(v, u) || !(z > 0.0f)) continue;
    err_one.push_back(std::abs(a.points[k].z() - z));
    err_two.push_back(std::abs(b.points[k].z() - z));
  }
  auto median = [](std::vector<double> e) {
    std::sort(e.begin(), e.end());
    return e[e.size() / 2];
  };
  ASSERT_GT(err_one.size(), 10000u);
  std::printf("%d of %zu points moved (%zu on the hand): median |dz| %.4f -> %.4f mm\n", moved,
              a.size(), err_one.size(), 1e3 * median(err_one), 1e3 * median(err_two));
  EXPECT_EQ(moved_outside, 0);
  EXPECT_LT(median(err_two), median(err_one));
}

// The hand at the image's left edge: the default pair cut on the left so that the hand
// starts 90 px from the cut images' edge, within the disparity reach (128 px) there. The
// hand's points at ~0.45 m (disparity ~80 px) are in both cut images; stereo_pad_left
// matches them as well as the rest of the hand (against the renderer's depth), and without
// it the leftmost 128 columns go unmatched.
TEST(ExtractHandCloud, LeftPaddingMatchesTheHandAtTheImagesLeftEdge) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const Eigen::Isometry3d T = FkGuess(h.T_sensor_tcp);
  int u_min = h.hand_mask.cols;
  for (int y = 0; y < h.hand_mask.rows; ++y) {
    for (int x = 0; x < u_min; ++x) {
      if (h.hand_mask.at<uchar>(y, x)) u_min = x;
    }
  }
  const int c0 = u_min - 90;
  ASSERT_GT(c0, 0);
  const cv::Rect cut(c0, 0, h.camera.width - c0, h.camera.height);
  const cv::Mat left = h.left_rgb(cut).clone(), right = h.right_rgb(cut).clone();
  const cv::Mat depth = h.left_depth(cut), mask = h.hand_mask(cut);
  PinholeCamera camera = h.camera;
  camera.width = cut.width;
  camera.cx -= c0;

  HandCloudSettings settings;
  settings.stereo_region = StereoRegion::kHandBox;
  settings.stereo.subpixel_radius = 2;
  EXPECT_FALSE(settings.stereo_pad_left);  // the default: OpenCV's (the thesis's)
  const int reach = DisparityReach(camera, h.baseline, settings.stereo);
  int missing_whole = -1, missing_cut = -1;
  HandCloudSettings image = settings;
  image.stereo_region = StereoRegion::kImage;
  EXPECT_EQ(HandStereoRegion(camera, h.baseline, T, image, &missing_whole),
            cv::Rect(0, 0, cut.width, cut.height));
  EXPECT_EQ(missing_whole, reach);
  const cv::Rect region = HandStereoRegion(camera, h.baseline, T, settings, &missing_cut);
  EXPECT_EQ(region.x, 0);
  EXPECT_GT(missing_cut, 0);
  EXPECT_LE(missing_cut, reach);

  HandCloudSettings padded = settings;
  padded.stereo_pad_left = true;
  const HandCloudResult plain = ExtractHandCloud(left, right, camera, h.baseline, T, settings);
  const HandCloudResult pad = ExtractHandCloud(left, right, camera, h.baseline, T, padded);
  EXPECT_EQ(plain.pad_left, 0);
  EXPECT_EQ(pad.pad_left, missing_cut);
  // Per run, in the leftmost `reach` columns and right of them: the hand pixels with a box
  // point, and the box points' depth error on the hand.
  struct Part {
    int hand_pixels = 0, matched = 0;
    std::vector<double> errors;
    double Median() {
      std::sort(errors.begin(), errors.end());
      return errors.empty() ? 1e9 : errors[errors.size() / 2];
    }
  };
  auto parts = [&](const HandCloudResult& r) {
    std::array<Part, 2> p;  // [0]: x < reach, [1]: the rest
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) p[x >= reach].hand_pixels += mask.at<uchar>(y, x) != 0;
    }
    for (int i : InHandBox(r.stereo.cloud, T, settings.segmentation)) {
      const int px = r.stereo.cloud.pixels[i], x = px % camera.width, y = px / camera.width;
      if (!mask.at<uchar>(y, x)) continue;
      Part& q = p[x >= reach];
      ++q.matched;
      q.errors.push_back(std::abs(r.stereo.cloud.points[i].z() - depth.at<float>(y, x)));
    }
    return p;
  };
  std::array<Part, 2> a = parts(plain), b = parts(pad);
  const double share_left = double(b[0].matched) / b[0].hand_pixels;
  const double share_rest = double(b[1].matched) / b[1].hand_pixels;
  std::printf(
      "hand from column %d of the cut pair, %d columns padded: of its pixels in the first %d "
      "columns %d of %d matched (unpadded %d), median |dz| %.3f mm; right of them %.1f %% "
      "(unpadded %.1f %%), %.3f mm; hand %zu points (unpadded %zu)\n",
      u_min - c0, pad.pad_left, reach, b[0].matched, b[0].hand_pixels, a[0].matched,
      b[0].Median() * 1e3, 100 * share_rest, 100.0 * a[1].matched / a[1].hand_pixels,
      b[1].Median() * 1e3, pad.hand, plain.hand);
  ASSERT_GT(b[0].hand_pixels, 1000);
  EXPECT_EQ(a[0].matched, 0);
  EXPECT_GT(share_left, 0.95 * share_rest);
  // Measured: 0.380 mm on the fingers there, 0.247 mm on the rest (mostly the palm).
  EXPECT_LT(b[0].Median(), 2.0 * b[1].Median());
  EXPECT_LT(b[0].Median(), 0.6e-3);
  EXPECT_NEAR(b[1].matched, a[1].matched, 0.01 * a[1].matched);
  EXPECT_GT(double(pad.hand), double(plain.hand) + 0.03 * plain.hand);  // measured +4.9 %
}

}  // namespace
}  // namespace twinbench
