#include "core/registration/feature_evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/perception/filters.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A generic surface: a height field of random Gaussian bumps over 12 x 12 cm, sampled on a
// jittered 2 mm grid, seen from 0.5 m above (no symmetries, no repeated patches).
PointCloud GenericSurface(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.06, 0.06), h(-0.01, 0.01), w(0.01, 0.03),
      jitter(-0.0004, 0.0004);
  struct Bump {
    double x, y, h, w;
  };
  std::vector<Bump> bumps;
  for (int i = 0; i < 25; ++i) bumps.push_back({u(rng), u(rng), h(rng), w(rng)});
  PointCloud c;
  for (double x = -0.06; x <= 0.06; x += 0.002) {
    for (double y = -0.06; y <= 0.06; y += 0.002) {
      const double px = x + jitter(rng), py = y + jitter(rng);
      double z = 0.5;
      for (const auto& b : bumps) {
        z += b.h * std::exp(-((px - b.x) * (px - b.x) + (py - b.y) * (py - b.y)) / (b.w * b.w));
      }
      c.points.emplace_back(px, py, z);
      c.colors.push_back(Rgb(rng() % 256, rng() % 256, rng() % 256));
    }
  }
  return c;
}

Eigen::Isometry3d Motion(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).matrix();
  T.translation() = t;
  return T;
}

double PercentAt(const FeatureEvaluationResult& r, double threshold) {
  for (const auto& m : r.curve) {
    if (m.threshold_m >= threshold - 1e-12) return m.percent;
  }
  return r.curve.back().percent;
}

TEST(FeatureEvaluation, IdentityWithoutNoiseMatchesEveryFpfhExactly) {
  const PointCloud c = GenericSurface(1);
  FeatureEvaluationSettings s;
  s.num_threads = 2;
  const FeatureEvaluationResult r = EvaluateFeature(c, Eigen::Isometry3d::Identity(), s);
  ASSERT_EQ(r.curve.size(), 51u);
  EXPECT_EQ(r.curve.front().threshold_m, 0.0);
  EXPECT_NEAR(r.curve.back().threshold_m, 0.05, 1e-12);
  EXPECT_EQ(r.num_evaluated, c.size());
  EXPECT_GT(r.num_described, c.size() * 99 / 100);
  EXPECT_GT(r.curve.front().percent, 99.0);
  // Monotone in the threshold.
  for (std::size_t i = 1; i < r.curve.size(); ++i) {
    EXPECT_GE(r.curve[i].percent, r.curve[i - 1].percent);
  }
}

TEST(FeatureEvaluation, RigidMotionKeepsMatchesAndNoiseLowersThem) {
  const PointCloud c = GenericSurface(2);
  const Eigen::Isometry3d T = Motion(30.0 * kDeg, {1, -2, 0.5}, {0.05, 0.02, -0.03});
  FeatureEvaluationSettings s;
  s.num_threads = 2;
  s.viewpoint = Eigen::Vector3d::Zero();
  const FeatureEvaluationResult moved = EvaluateFeature(c, T, s);
  EXPECT_GT(PercentAt(moved, 0.001), 95.0);
  // Sec. 3.1.4: noise of 5, 10 and 20 % of the 2 cm radius lowers the matching rate.
  double last = PercentAt(moved, 0.01);
  for (double fraction : {0.05, 0.10, 0.20}) {
    s.noise_sigma = fraction * s.feature_radius;
    const FeatureEvaluationResult noisy = EvaluateFeature(c, T, s);
    const double p = PercentAt(noisy, 0.01);
    std::printf("FPFH noise %.0f %% of r: %.1f %% within 1 cm (%.1f %% within 5 cm)\n",
                fraction * 100, p, noisy.curve.back().percent);
    EXPECT_LT(p, fraction == 0.05 ? last - 20.0 : last) << fraction;
    last = p;
  }
}

TEST(FeatureEvaluation, ShotAndCshotOnTheHand) {
  const PointCloud hand = test::RenderDefaultHand().hand_cloud_sensor;
  const Eigen::Isometry3d T = Motion(20.0 * kDeg, {0, 1, 1}, {0.01, 0.0, 0.02});
  for (EvaluatedFeature f : {EvaluatedFeature::kShot, EvaluatedFeature::kCshot}) {
    FeatureEvaluationSettings s;
    s.feature = f;
    s.feature_radius = 0.03;
    s.leaf_size = 0.0025;
    s.keypoint_spacing = 0.006;  // evaluate a subsample, describe the whole clone
    s.num_threads = 2;
    const FeatureEvaluationResult moved = EvaluateFeature(hand, T, s);
    s.noise_sigma = 0.2 * s.feature_radius;
    const FeatureEvaluationResult noisy = EvaluateFeature(hand, T, s);
    std::printf("%s on the hand (%zu points): %.1f %% / %.1f %% (noise 20 %% r) within 1 cm\n",
                f == EvaluatedFeature::kShot ? "SHOT" : "CSHOT", moved.num_evaluated,
                PercentAt(moved, 0.01), PercentAt(noisy, 0.01));
    // The clone is voxelized on its own grid: its points lie up to a leaf from the moved
    // originals, so few matches fall within 1 mm but most within 1 cm.
    EXPECT_LT(PercentAt(moved, 0.001), 60.0);
    EXPECT_GT(PercentAt(moved, 0.01), 80.0);
    EXPECT_LT(PercentAt(noisy, 0.01), PercentAt(moved, 0.01) - 20.0);
  }
}

TEST(FeatureEvaluation, SiftKeypointRepeatability) {
  const PointCloud hand = test::RenderDefaultHand().hand_cloud_sensor;
  FeatureEvaluationSettings s;
  s.feature = EvaluatedFeature::kSift;
  // Table 3.1's contrast 5 (0-255 grey levels) leaves only ~16 keypoints on the twin's
  // low-contrast hand texture; 1 leaves ~200.
  s.sift.min_contrast = 1.0;
  s.num_threads = 2;
  const FeatureEvaluationResult exact = EvaluateFeature(hand, Eigen::Isometry3d::Identity(), s);
  ASSERT_GT(exact.num_evaluated, 100u);
  EXPECT_EQ(exact.curve.front().percent, 100.0);
  // Sec. 3.1.4: 1-4 mm of noise spreads the re-detected keypoints.
  const Eigen::Isometry3d T = Motion(10.0 * kDeg, {0, 0, 1}, {0.0, 0.01, 0.0});
  double last = 101.0;
  for (double sigma : {0.0, 0.001, 0.004}) {
    s.noise_sigma = sigma;
    const FeatureEvaluationResult r = EvaluateFeature(hand, T, s);
    const double p = PercentAt(r, 0.003);
    std::printf(
        "SIFT noise %.0f mm: %zu / %zu keypoints, %.1f %% within 3 mm, %.1f %% within 1 cm\n",
        sigma * 1e3, r.num_evaluated, r.num_described, p, PercentAt(r, 0.01));
    EXPECT_LT(p, last) << sigma;
    last = p;
  }
}

TEST(FeatureEvaluation, DeterministicForASeedAndAnyThreadCount) {
  const PointCloud c = GenericSurface(3);
  const Eigen::Isometry3d T = Motion(15.0 * kDeg, {0, 1, 0}, {0.0, 0.0, 0.01});
  FeatureEvaluationSettings s;
  s.noise_sigma = 0.002;
  s.num_threads = 1;
  const FeatureEvaluationResult a = EvaluateFeature(c, T, s);
  s.num_threads = 2;
  const FeatureEvaluationResult b = EvaluateFeature(c, T, s);
  s.seed = 9;
  const FeatureEvaluationResult other = EvaluateFeature(c, T, s);
  ASSERT_EQ(a.match_distances.size(), b.match_distances.size());
  EXPECT_TRUE(a.match_distances == b.match_distances);
  EXPECT_FALSE(a.match_distances == other.match_distances);
}

TEST(FeatureEvaluation, InputContracts) {
  const PointCloud c = GenericSurface(4);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  FeatureEvaluationSettings s;
  EXPECT_THROW(EvaluateFeature(PointCloud{}, I, s), std::invalid_argument);
  PointCloud nan = c;
  nan.points[3].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(EvaluateFeature(nan, I, s), std::invalid_argument);
  EXPECT_THROW(EvaluateFeature(c, Eigen::Isometry3d(Eigen::Matrix4d::Constant(NAN)), s),
               std::invalid_argument);
  PointCloud grey = c;
  grey.colors.clear();
  for (EvaluatedFeature f : {EvaluatedFeature::kCshot, EvaluatedFeature::kSift}) {
    FeatureEvaluationSettings sf;
    sf.feature = f;
    EXPECT_THROW(EvaluateFeature(grey, I, sf), std::invalid_argument);
  }
  for (auto change : std::vector<void (*)(FeatureEvaluationSettings&)>{
           [](FeatureEvaluationSettings& x) { x.feature_radius = 0.0; },
           [](FeatureEvaluationSettings& x) { x.leaf_size = -1.0; },
           [](FeatureEvaluationSettings& x) { x.noise_sigma = NAN; },
           [](FeatureEvaluationSettings& x) { x.num_thresholds = 1; },
           [](FeatureEvaluationSettings& x) { x.max_threshold = 0.0; },
           [](FeatureEvaluationSettings& x) { x.num_threads = 0; }}) {
    FeatureEvaluationSettings bad = s;
    change(bad);
    EXPECT_THROW(EvaluateFeature(c, I, bad), std::invalid_argument);
  }
  // A cloud too sparse to describe gives 0 %, not an error or a fake success.
  PointCloud sparse;
  for (int i = 0; i < 10; ++i) sparse.points.emplace_back(0.05f * i, 0.0f, 0.5f);
  const FeatureEvaluationResult r = EvaluateFeature(sparse, I, s);
  EXPECT_EQ(r.num_described, 0u);
  EXPECT_EQ(r.curve.back().percent, 0.0);
}

}  // namespace
}  // namespace twinbench
