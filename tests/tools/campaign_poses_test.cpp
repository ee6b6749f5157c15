// Where a campaign's random poses come from: the field of view from the camera's
// intrinsics, poses inside the verification volume (Eq. 6.10-6.16), seeded payloads.
#include "tools/engine/campaign_poses.hpp"

#include <gtest/gtest.h>

#include "sim/random_streams.hpp"
#include "sim/urdf_kinematics.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(CampaignPoses, TheFieldOfViewIsTheCamerasToATenthOfADegree) {
  PinholeCamera twin;  // 780 x 580 at 732.5 px
  const FieldOfView f = FieldOfViewOf(twin);
  EXPECT_EQ(f.half_x, 28.0 * kDeg);  // atan(390 / 732.5) = 28.03 deg
  EXPECT_EQ(f.half_y, 21.6 * kDeg);  // atan(290 / 732.5) = 21.598 deg
  PinholeCamera wide;
  wide.width = 640;
  wide.height = 480;
  wide.fx = wide.fy = 500.0;
  const FieldOfView w = FieldOfViewOf(wide);
  EXPECT_NEAR(w.half_x / kDeg, 32.6, 1e-12);  // atan(320 / 500) = 32.62 deg
  EXPECT_NEAR(w.half_y / kDeg, 25.6, 1e-12);  // atan(240 / 500) = 25.64 deg
}

TEST(CampaignPoses, RandomPosesLieInTheVerificationVolume) {
  const Scenario s = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  const RobotKinematics nominal = NominalKinematicsFromUrdf(UrdfKinematics::Load(s.urdf_path));
  const FieldOfView fov = FieldOfViewOf(PinholeCamera{});
  const VerificationConfig& vc = s.verification;
  for (unsigned i = 0; i < 200; ++i) {
    std::mt19937 rng = StreamRng(s.seed, RandomStream::kCampaignPose, i);
    const PoseConfig p = RandomPose(s, nominal, fov, rng);
    ASSERT_TRUE(p.T_sensor_tcp && p.ik_preferred);
    const Eigen::Vector3d t = p.T_sensor_tcp->translation();
    EXPECT_GE(t.z(), vc.z_min);
    EXPECT_LE(t.z(), vc.z_max);
    EXPECT_LE(std::abs(t.x()), t.z() * std::tan(fov.half_x) - vc.hand_margin + 1e-12);
    EXPECT_LE(std::abs(t.y()), t.z() * std::tan(fov.half_y) - vc.hand_margin + 1e-12);
    // Turned about the first pose's TCP z within the model's angle range.
    const Eigen::Matrix3d R =
        s.poses[0].T_sensor_tcp->linear().transpose() * p.T_sensor_tcp->linear();
    const double a = std::atan2(R(1, 0), R(0, 0));
    EXPECT_GE(a, vc.angle_min - 1e-9);
    EXPECT_LE(a, vc.angle_max + 1e-9);
    EXPECT_NEAR(R(2, 2), 1.0, 1e-12);
  }
}

TEST(CampaignPoses, PayloadsAreSeededPerPoseAndOnlyWhenAsked) {
  Scenario s = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  EXPECT_EQ(RandomPayload(s, 3), 0.0);
  s.verification.payload = Eigen::Vector2d(1.0, 4.0);
  for (int i = 0; i < 50; ++i) {
    const double m = RandomPayload(s, i);
    EXPECT_GE(m, 1.0);
    EXPECT_LE(m, 4.0);
    EXPECT_EQ(m, RandomPayload(s, i));
  }
  EXPECT_NE(RandomPayload(s, 1), RandomPayload(s, 2));
}

}  // namespace
}  // namespace twinbench
