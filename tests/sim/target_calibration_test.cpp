// Calibrating the twin's tracker targets (Sec. 5.2.4) and the tracker-based TCP error
// (Sec. 5.3, Eq. 5.45-5.46), against the twin's true mountings and true TCP.
#include "sim/target_calibration.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_paths.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

Scenario DefaultScenario() { return LoadScenario(test::SourcePath("scenarios/default.yaml")); }

// The default scenario with a perfect robot: no kinematic errors, the true stiffness known.
Scenario ExactRobot() {
  Scenario s = DefaultScenario();
  s.errors = KinematicErrors{};
  s.stiffness.k_true = s.stiffness.k_nominal;
  s.sensor_noise = SensorNoiseConfig{};
  return s;
}

// The first hand calibration whose whole grid is reachable and seen, from references
// drawn as `twinbench tracker-calib` draws them.
TargetCalibration FirstHandCalibration(Twin& twin, const TrackerSim& tracker, const Scenario& s,
                                       std::mt19937& rng, long* frame) {
  const RobotConfiguration base = CommandedConfiguration(s, 0, twin.nominal());
  TargetCalibration c;
  for (int k = 0; k < 30 && !c.ok; ++k) {
    const auto ref = HandCalibrationReference(twin.nominal(), tracker, base, k ? 0.1 : 0.0,
                                              k ? 20 * kDeg : 0.0, rng);
    if (ref) c = CalibrateHandTarget(twin, tracker, *ref, TargetCalibrationSettings{}, rng, frame);
  }
  return c;
}

TEST(TargetCalibration, HandMountingOfAnExactRobotIsRecoveredToTheTrackerNoise) {
  const Scenario s = ExactRobot();
  Twin twin = MakeTwin(s);
  const TrackerSim tracker(twin.model(), s.tracker);  // 0.2 mm / 0.1 deg per frame
  std::mt19937 rng(5);
  long frame = 0;
  const TargetCalibration c = FirstHandCalibration(twin, tracker, s, rng, &frame);
  ASSERT_TRUE(c.ok) << c.failure;
  EXPECT_EQ(c.grid.T_art_target.size(), 25u);
  EXPECT_EQ(frame % 10, 0);  // 10 frames per grid pose
  EXPECT_NEAR(c.frame.axes_angle, M_PI_2, 0.2 * kDeg);
  EXPECT_LT(c.error.e_t, 0.2e-3) << c.error.e_t * 1e3 << " mm";
  EXPECT_LT(c.error.e_theta, 0.1 * kDeg) << c.error.e_theta / kDeg << " deg";
}

TEST(TargetCalibration, HandMountingOfTheDefaultTwinCarriesItsKinematicErrors) {
  // The arm's errors bend the calibration circles: the estimate is off by about the
  // size of the TCP errors (a few mm, < 1 deg), more than the tracker noise alone gives.
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  const TrackerSim tracker(twin.model(), s.tracker);
  std::mt19937 rng(5);
  long frame = 0;
  const TargetCalibration c = FirstHandCalibration(twin, tracker, s, rng, &frame);
  ASSERT_TRUE(c.ok) << c.failure;
  EXPECT_GT(c.error.e_t, 0.3e-3);
  EXPECT_LT(c.error.e_t, 5e-3);
  EXPECT_LT(c.error.e_theta, 1.0 * kDeg);
}

TEST(TargetCalibration, HeadMountingIsRecovered) {
  // The head has no injected errors: only the tracker's noise remains.
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  const TrackerSim tracker(twin.model(), s.tracker);
  RobotConfiguration ref = CommandedConfiguration(s, 0, twin.nominal());
  ref.arm = ParkedArm();
  std::mt19937 rng(6);
  long frame = 0;
  const TargetCalibration c =
      CalibrateHeadTarget(twin, tracker, ref, TargetCalibrationSettings{}, rng, &frame);
  ASSERT_TRUE(c.ok) << c.failure;
  EXPECT_LT(c.error.e_t, 0.3e-3) << c.error.e_t * 1e3 << " mm";
  EXPECT_LT(c.error.e_theta, 0.1 * kDeg) << c.error.e_theta / kDeg << " deg";
}

TEST(TargetCalibration, UnseenTargetIsAFailureNamingTheGridPointNotAnError) {
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  TrackerConfig one = s.tracker;
  one.camera_enabled = {true, false, false, false, false, false};
  const TrackerSim tracker(twin.model(), one);
  RobotConfiguration ref = CommandedConfiguration(s, 0, twin.nominal());
  ref.arm = ParkedArm();
  std::mt19937 rng(6);
  long frame = 0;
  const TargetCalibration c =
      CalibrateHeadTarget(twin, tracker, ref, TargetCalibrationSettings{}, rng, &frame);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.failure.find("head target is not seen at pan -60.0 deg, tilt -20.0 deg"),
            std::string::npos)
      << c.failure;
  TargetCalibrationSettings two;
  two.z_count = 2;
  EXPECT_THROW(CalibrateHeadTarget(twin, tracker, ref, two, rng, &frame), std::invalid_argument);
}

TEST(TrackerErrors, WithTheTrueMountingsAndNoNoiseTheTrackerSeesTheTrueTcp) {
  // Eq. 5.45 with exact inputs is the truth: TCP_art = TCP_true to rounding.
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  TrackerConfig exact = s.tracker;
  exact.translation_sigma = exact.rotation_sigma = 0.0;
  const TrackerSim tracker(twin.model(), exact);
  std::mt19937 rng(7);
  long frame = 0;
  const RobotConfiguration base = CommandedConfiguration(s, 0, twin.nominal());
  const Eigen::Isometry3d T0 = ComputeFrames(twin.nominal(), base).T_sensor_tcp;
  TrackerErrorSample e;
  for (int k = 0; k < 30 && !e.ok; ++k) {
    const auto q = RandomConfigurationNear(twin.nominal(), base, T0, 0.08, 25 * kDeg, rng);
    if (!q) continue;
    e = IdentifyTcpError(twin, tracker, *q, exact.T_head_target.inverse() * HeadFrameToJointFrame(),
                         exact.T_tcp_target.inverse(), 1, rng, &frame);
  }
  ASSERT_TRUE(e.ok) << e.head_cameras << " / " << e.hand_cameras << " cameras";
  EXPECT_LT(e.tracker_vs_truth.e_t, 1e-9);
  EXPECT_LT(e.tracker_vs_truth.e_theta, 1e-9);
  EXPECT_NEAR(e.tracker_error.e_t, e.true_error.e_t, 1e-9);
  // The default scenario's TCP error (sensor-frame figure 2.73 mm; here in the head frame,
  // which the extrinsic error does not touch).
  EXPECT_GT(e.true_error.e_t, 1e-3);
  EXPECT_LT(e.true_error.e_t, 6e-3);
}

TEST(TrackerErrors, CalibratedTrackerFindsTheTrueTcpWithin1p5mm) {
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  const TrackerSim tracker(twin.model(), s.tracker);
  std::mt19937 rng(8);
  long frame = 0;
  const RobotConfiguration base = CommandedConfiguration(s, 0, twin.nominal());
  // Five hand calibrations and two torso angles for the head, averaged.
  std::vector<Eigen::Isometry3d> hand, head;
  for (int k = 0; k < 5; ++k) {
    const TargetCalibration c = FirstHandCalibration(twin, tracker, s, rng, &frame);
    ASSERT_TRUE(c.ok) << c.failure;
    hand.push_back(c.frame.mounting.T_target_joint);
  }
  for (const double torso : {0.0, -30.0}) {
    RobotConfiguration ref = base;
    ref.arm = ParkedArm();
    ref.torso_yaw = torso * kDeg;
    const TargetCalibration c =
        CalibrateHeadTarget(twin, tracker, ref, TargetCalibrationSettings{}, rng, &frame);
    ASSERT_TRUE(c.ok) << c.failure;
    head.push_back(c.frame.mounting.T_target_joint);
  }
  const Eigen::Isometry3d T_hand = AveragePoses(hand), T_head = AveragePoses(head);
  // Random poses near the scenario's, at two torso angles, until 8 are seen.
  const Eigen::Isometry3d T0 = ComputeFrames(twin.nominal(), base).T_sensor_tcp;
  int seen = 0;
  for (int k = 0; k < 40 && seen < 8; ++k) {
    auto q = RandomConfigurationNear(twin.nominal(), base, T0, 0.08, 25 * kDeg, rng);
    if (!q) continue;
    q->torso_yaw = (k % 2 ? 90.0 : 0.0) * kDeg;
    {
      const TrackerErrorSample e =
          IdentifyTcpError(twin, tracker, *q, T_head, T_hand, 10, rng, &frame);
      if (!e.ok) continue;
      ++seen;
      EXPECT_LT(e.tracker_vs_truth.e_t, 1.5e-3) << "draw " << k;
      EXPECT_LT(std::abs(e.tracker_error.e_t - e.true_error.e_t), 1.5e-3);
      EXPECT_LT(e.tracker_vs_truth.e_theta, 0.6 * kDeg);
    }
  }
  EXPECT_EQ(seen, 8);
}

TEST(TrackerSim, MovingTheRobotInTheRoomMovesTheCamerasAndTheTrackerFrame) {
  const Scenario s = DefaultScenario();
  Twin twin = MakeTwin(s);
  std::mt19937 rng(9);
  twin.Hold(CommandedConfiguration(s, 0, twin.nominal()), rng);
  TrackerSim tracker(twin.model(), s.tracker);
  const Eigen::Isometry3d at_origin = tracker.TrueTargetPose(twin.data(), TrackerTarget::kHand);
  const Eigen::Vector3d c1 = tracker.camera_positions()[0];
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();
  placement.translation() = Eigen::Vector3d(0.4, 0.3, 0.0);
  placement.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tracker.SetRobotPlacement(placement);
  // In the tracker's (room-fixed) frame the target moves with the robot.
  const Eigen::Isometry3d moved = tracker.TrueTargetPose(twin.data(), TrackerTarget::kHand);
  const Eigen::Isometry3d T_tracker_room = s.tracker.T_world_tracker.inverse();
  const Eigen::Isometry3d expected =
      T_tracker_room * placement * s.tracker.T_world_tracker * at_origin;
  EXPECT_LT(ComputePoseError(moved, expected).e_t, 1e-12);
  EXPECT_LT((tracker.camera_positions()[0] - placement.inverse() * c1).norm(), 1e-12);
}

}  // namespace
}  // namespace twinbench
