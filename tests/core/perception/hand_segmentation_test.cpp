// Hand segmentation without ground truth (FK pose and hand size only), scored against the
// render's hand labels: on a synthetic scene with a known answer, on the twin's exact depth,
// and on the stereo pipeline of the default scenario with FK poses a few mm / 0.5 deg off.
#include "core/perception/hand_segmentation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/math/draws.hpp"
#include "core/perception/filters.hpp"
#include "core/perception/stereo.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The true TCP pose moved by `translation` (m) along a random direction and turned by
// `angle` (rad) about a random axis, both drawn from `rng`.
Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& T, double translation, double angle,
                            std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d dir = DrawVector3([&] { return double(n(rng)); }).normalized();
  const Eigen::Vector3d axis = DrawVector3([&] { return double(n(rng)); }).normalized();
  Eigen::Isometry3d out = T;
  out.translation() += translation * dir;
  out.linear() = T.linear() * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return out;
}

// The stereo cloud of the default view (default matcher) after the pass-through at 0.7 m,
// and that cloud voxelized at 2 mm: the reference for recall.
struct StereoClouds {
  PointCloud passed;
  PointCloud voxelized;
};
const StereoClouds& DefaultStereoClouds() {
  static const StereoClouds clouds = [] {
    const test::RenderedHand& h = test::RenderDefaultHand();
    StereoClouds c;
    c.passed = PassThrough(StereoCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline).cloud);
    c.voxelized = VoxelGrid(c.passed);
    return c;
  }();
  return clouds;
}

// ---------------------------------------------------------------------------------------
// A synthetic scene with a known answer.
// ---------------------------------------------------------------------------------------
TEST(SegmentHand, KeepsTheClusterAtTheTcpAndDropsTheRest) {
  // TCP at (0.05, -0.02, 0.45) in the sensor frame, turned 30 deg about the sensor's y.
  Eigen::Isometry3d T_sensor_tcp = Eigen::Isometry3d::Identity();
  T_sensor_tcp.translation() = Eigen::Vector3d(0.05, -0.02, 0.45);
  T_sensor_tcp.linear() = Eigen::AngleAxisd(30 * kPi / 180, Eigen::Vector3d::UnitY()).matrix();
  // In the TCP frame: a "palm" patch x = 0.01, |y| < 4 cm, -6 < z < 4 cm on a 2 mm grid
  // (kept); a blob in the box's far corner, 14 cm from the TCP and 11 cm from the palm
  // (its own cluster, dropped); a "forearm" patch below z_min and a wall behind x_max
  // (outside the box).
  PointCloud tcp;
  std::vector<int> label;  // 0 palm, 1 blob, 2 forearm, 3 wall
  for (double y = -0.04; y <= 0.04; y += 0.002) {
    for (double z = -0.06; z <= 0.04; z += 0.002) {
      tcp.points.emplace_back(0.01f, static_cast<float>(y), static_cast<float>(z));
      label.push_back(0);
    }
    for (double z = -0.12; z < -0.082; z += 0.002) {
      tcp.points.emplace_back(0.01f, static_cast<float>(y), static_cast<float>(z));
      label.push_back(2);
    }
    for (double z = -0.06; z <= 0.04; z += 0.002) {
      tcp.points.emplace_back(0.1f, static_cast<float>(y), static_cast<float>(z));
      label.push_back(3);
    }
  }
  for (double x = -0.09; x <= -0.07; x += 0.002) {
    for (double y = 0.03; y <= 0.05; y += 0.002) {
      tcp.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.12f);
      label.push_back(1);
    }
  }
  for (std::size_t i = 0; i < tcp.size(); ++i) tcp.pixels.push_back(static_cast<int>(i));
  const PointCloud sensor = Transformed(tcp, T_sensor_tcp);

  const HandSegmentationResult r = SegmentHand(sensor, T_sensor_tcp);
  const std::size_t palm = std::count(label.begin(), label.end(), 0);
  const std::size_t blob = std::count(label.begin(), label.end(), 1);
  EXPECT_EQ(r.in_box, palm + blob);
  EXPECT_EQ(r.num_clusters, 2u);
  EXPECT_EQ(r.clusters_kept, 1u);
  ASSERT_EQ(r.kept.size(), palm);
  for (int i : r.kept) EXPECT_EQ(label[i], 0) << i;
  ASSERT_EQ(r.cloud.pixels.size(), palm);
  for (std::size_t k = 0; k < palm; ++k) EXPECT_EQ(r.cloud.pixels[k], r.kept[k]);

  // Nothing near the TCP: an empty result, reported, not thrown.
  Eigen::Isometry3d far = T_sensor_tcp;
  far.translation().x() += 0.5;
  const HandSegmentationResult none = SegmentHand(sensor, far);
  EXPECT_TRUE(none.cloud.empty());
  EXPECT_EQ(none.clusters_kept, 0u);
}

// ---------------------------------------------------------------------------------------
// The twin's hand.
// ---------------------------------------------------------------------------------------
TEST(SegmentHand, ExactDepthWithTheTruePose) {
  // The scene from the renderer's exact depth: what the box and clustering leave out of
  // the hand is the 5 mm of wrist adapter below z_min; nothing else is in the box.
  const test::RenderedHand& h = test::RenderDefaultHand();
  const PointCloud scene = PassThrough(CloudFromDepth(h.left_depth, h.left_rgb, h.camera));
  const HandSegmentationResult r = SegmentHand(scene, h.T_sensor_tcp);
  const SegmentationQuality q = EvaluateSegmentation(r.cloud, scene, h.hand_mask);
  std::printf("exact depth, true pose: precision %.4f recall %.4f (%zu of %zu hand points)\n",
              q.precision, q.recall, q.kept_hand, q.input_hand);
  EXPECT_GT(q.precision, 0.999);
  EXPECT_GT(q.recall, 0.97);
}

TEST(SegmentHand, StereoPipelineWithPerturbedFkPoses) {
  // FK poses 3 mm and 0.5 deg off the truth in 8 seeded random directions, through the two
  // orders of the filters: the thesis's (voxel grid, outlier removal, then segmentation)
  // and the box first (InHandBox right after the pass-through: 5x cheaper). Precision
  // counts the render's labels: stereo gives the hand's depth to some background pixels next
  // to the fingers (edge fattening), and those points sit on the hand's surface, where no
  // geometric test can tell them from the hand.
  const test::RenderedHand& h = test::RenderDefaultHand();
  const StereoClouds& clouds = DefaultStereoClouds();
  const PointCloud thesis_order = RemoveStatisticalOutliers(clouds.voxelized).cloud;
  std::mt19937 rng(2012);
  double worst_precision[2] = {1.0, 1.0}, worst_recall[2] = {1.0, 1.0};
  for (int i = 0; i < 8; ++i) {
    const Eigen::Isometry3d T_fk = Perturbed(h.T_sensor_tcp, 0.003, 0.5 * kPi / 180, rng);
    const PointCloud box = Subset(clouds.passed, InHandBox(clouds.passed, T_fk));
    const PointCloud box_first = RemoveStatisticalOutliers(VoxelGrid(box)).cloud;
    for (int order = 0; order < 2; ++order) {
      const HandSegmentationResult r = SegmentHand(order == 0 ? thesis_order : box_first, T_fk);
      const SegmentationQuality q = EvaluateSegmentation(r.cloud, clouds.voxelized, h.hand_mask);
      std::printf(
          "FK perturbation %d, %s: %zu points kept, %zu clusters (%zu kept), "
          "precision %.3f recall %.3f\n",
          i, order == 0 ? "thesis order" : "box first  ", r.cloud.size(), r.num_clusters,
          r.clusters_kept, q.precision, q.recall);
      worst_precision[order] = std::min(worst_precision[order], q.precision);
      worst_recall[order] = std::min(worst_recall[order], q.recall);
    }
  }
  // Measured: thesis order precision 0.800-0.805, recall 0.961-0.984; box first
  // precision 0.811-0.820, recall 0.949-0.975 (outlier removal on the hand's region alone
  // has a smaller sigma_k and trims more of the hand's rim).
  for (int order = 0; order < 2; ++order) {
    EXPECT_GT(worst_precision[order], 0.77) << order;
    EXPECT_GT(worst_recall[order], 0.93) << order;
  }
}

TEST(SegmentHand, AFarWrongFkPoseLosesTheHand) {
  // 5 cm off along the fingers: the box misses much of the hand (the test above can fail).
  const test::RenderedHand& h = test::RenderDefaultHand();
  const PointCloud& cloud = DefaultStereoClouds().voxelized;
  Eigen::Isometry3d T_fk = h.T_sensor_tcp;
  T_fk.translation() += h.T_sensor_tcp.linear() * Eigen::Vector3d(0.0, 0.0, 0.05);
  const SegmentationQuality q =
      EvaluateSegmentation(SegmentHand(cloud, T_fk).cloud, cloud, h.hand_mask);
  std::printf("FK 5 cm along the fingers: precision %.3f recall %.3f\n", q.precision, q.recall);
  EXPECT_LT(q.recall, 0.8);
}

// ---------------------------------------------------------------------------------------
// Input contracts.
// ---------------------------------------------------------------------------------------
TEST(SegmentHand, InputContracts) {
  PointCloud c;
  for (int i = 0; i < 30; ++i) c.points.emplace_back(0.001f * i, 0.0f, 0.45f);
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  PointCloud nan = c;
  nan.points[5].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(SegmentHand(nan, T), std::invalid_argument);
  EXPECT_THROW(InHandBox(nan, T), std::invalid_argument);
  PointCloud sizes = c;
  sizes.colors.resize(3);
  EXPECT_THROW(SegmentHand(sizes, T), std::invalid_argument);
  Eigen::Isometry3d bad = T;
  bad.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SegmentHand(c, bad), std::invalid_argument);
  HandSegmentationSettings s;
  s.box_min.z() = 0.2;  // above box_max.z
  EXPECT_THROW(SegmentHand(c, T, s), std::invalid_argument);
  s = {};
  s.cluster_tolerance = 0.0;
  EXPECT_THROW(SegmentHand(c, T, s), std::invalid_argument);
  s = {};
  s.keep_radius = -1.0;
  EXPECT_THROW(SegmentHand(c, T, s), std::invalid_argument);
  EXPECT_TRUE(SegmentHand(PointCloud{}, T).cloud.empty());
}

TEST(EvaluateSegmentation, CountsAndContracts) {
  cv::Mat mask(2, 3, CV_8UC1, cv::Scalar(0));
  mask.at<std::uint8_t>(0, 1) = 255;
  mask.at<std::uint8_t>(1, 2) = 255;
  PointCloud input;
  for (int p = 0; p < 6; ++p) {
    input.points.emplace_back(0.0f, 0.0f, 0.5f);
    input.pixels.push_back(p);
  }
  const PointCloud kept = Subset(input, {1, 3, 4});  // one hand pixel (1), two not
  const SegmentationQuality q = EvaluateSegmentation(kept, input, mask);
  EXPECT_EQ(q.kept, 3u);
  EXPECT_EQ(q.kept_hand, 1u);
  EXPECT_EQ(q.input_hand, 2u);
  EXPECT_DOUBLE_EQ(q.precision, 1.0 / 3);
  EXPECT_DOUBLE_EQ(q.recall, 0.5);
  const SegmentationQuality empty = EvaluateSegmentation(PointCloud{}, input, mask);
  EXPECT_EQ(empty.precision, 0.0);
  EXPECT_EQ(empty.recall, 0.0);

  PointCloud no_pixels = kept;
  no_pixels.pixels.clear();
  EXPECT_THROW(EvaluateSegmentation(no_pixels, input, mask), std::invalid_argument);
  PointCloud outside = kept;
  outside.pixels[0] = 6;
  EXPECT_THROW(EvaluateSegmentation(outside, input, mask), std::invalid_argument);
  EXPECT_THROW(EvaluateSegmentation(kept, input, cv::Mat(2, 3, CV_32FC1)), std::invalid_argument);
  EXPECT_THROW(EvaluateSegmentation(kept, input, cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
