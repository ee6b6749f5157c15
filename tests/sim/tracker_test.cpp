#include "sim/tracker.hpp"

#include <gtest/gtest.h>

#include "core/math/pose.hpp"
#include "sim/twin.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

struct Held {
  Scenario scenario = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  Twin twin = MakeTwin(scenario);
  HeldPose held;
  Held() {
    std::mt19937 rng(1);
    held = twin.Hold(CommandedConfiguration(scenario, 0, twin.nominal()), rng);
  }
};

TEST(Tracker, NoiseFreeMeasurementIsTheTruePoseThroughTheMounting) {
  Held h;
  TrackerConfig c = TrackerConfig::Default();
  c.translation_sigma = c.rotation_sigma = 0.0;
  // All six cameras: fewer than two of the default four see the back of the hand at this
  // pose.
  c.camera_enabled.fill(true);
  const TrackerSim tracker(h.twin.model(), c);
  std::mt19937 rng(2);
  const TrackerMeasurement m = tracker.Measure(h.twin.data(), TrackerTarget::kHand, 0, rng);
  ASSERT_TRUE(m.valid) << m.cameras_seeing << " cameras";
  const Eigen::Isometry3d expected =
      c.T_world_tracker.inverse() * h.held.T_world_tcp_true * c.T_tcp_target;
  EXPECT_LT(ComputePoseError(m.T_tracker_target, expected).e_t, 1e-12);
  EXPECT_LT(ComputePoseError(m.T_tracker_target, expected).e_theta, 1e-9);
  const TrackerMeasurement head = tracker.Measure(h.twin.data(), TrackerTarget::kHead, 0, rng);
  EXPECT_TRUE(head.valid) << head.cameras_seeing << " cameras";
}

TEST(Tracker, NeedsTwoWorkingCameras) {
  Held h;
  TrackerConfig c = TrackerConfig::Default();
  c.camera_enabled = {true, false, false, false, false, false};
  std::mt19937 rng(2);
  for (auto target : {TrackerTarget::kHand, TrackerTarget::kHead}) {
    const TrackerMeasurement m =
        TrackerSim(h.twin.model(), c).Measure(h.twin.data(), target, 0, rng);
    EXPECT_FALSE(m.valid);
    EXPECT_LE(m.cameras_seeing, 1);
  }
}

TEST(Tracker, TargetFacingIntoTheHandIsOccluded) {
  // Mounted on the palm side but facing into the hand: the palm blocks every ray.
  Held h;
  TrackerConfig c = TrackerConfig::Default();
  c.camera_enabled.fill(true);
  c.T_tcp_target = PoseFromXyzRpy({0.03, 0.0, -0.02}, {0.0, -M_PI_2, 0.0});
  std::mt19937 rng(2);
  const TrackerMeasurement m =
      TrackerSim(h.twin.model(), c).Measure(h.twin.data(), TrackerTarget::kHand, 0, rng);
  EXPECT_FALSE(m.valid) << m.cameras_seeing << " cameras";
}

TEST(Tracker, SeededNoiseWithTheConfiguredSigmaAnd100HzTimestamps) {
  Held h;
  const TrackerConfig c = TrackerConfig::Default();
  const TrackerSim tracker(h.twin.model(), c);
  const Eigen::Isometry3d truth = tracker.TrueTargetPose(h.twin.data(), TrackerTarget::kHand);
  std::mt19937 rng(3);
  double sum_t = 0.0, sum_r = 0.0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    const TrackerMeasurement m = tracker.Measure(h.twin.data(), TrackerTarget::kHand, k, rng);
    const Eigen::Isometry3d d = truth.inverse() * m.T_tracker_target;
    sum_t += d.translation().squaredNorm();
    sum_r += RotationLog(d.linear()).squaredNorm();
    if (k == 250) {
      EXPECT_DOUBLE_EQ(m.timestamp, 2.5);
    }
  }
  EXPECT_NEAR(std::sqrt(sum_t / (3 * n)), c.translation_sigma, 0.05 * c.translation_sigma);
  EXPECT_NEAR(std::sqrt(sum_r / (3 * n)), c.rotation_sigma, 0.05 * c.rotation_sigma);
  std::mt19937 a(9), b(9);
  EXPECT_TRUE(
      tracker.Measure(h.twin.data(), TrackerTarget::kHand, 0, a)
          .T_tracker_target.isApprox(
              tracker.Measure(h.twin.data(), TrackerTarget::kHand, 0, b).T_tracker_target, 0.0));
}

TEST(Tracker, InputContracts) {
  Held h;
  TrackerConfig c = TrackerConfig::Default();
  c.translation_sigma = -1.0;
  EXPECT_THROW(TrackerSim(h.twin.model(), c), std::invalid_argument);
  c = TrackerConfig::Default();
  c.rate_hz = 0.0;
  EXPECT_THROW(TrackerSim(h.twin.model(), c), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
