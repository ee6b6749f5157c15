// Ch. 8's attribution on synthetic data with a known cause: a single joint's offset, or a
// single joint's compliance error, is explained almost entirely by that joint's column.
#include "core/identification/attribution.hpp"

#include <gtest/gtest.h>

#include "tests/core/identification/synthetic_arm.hpp"

namespace twinbench {
namespace {

using test::kDeg;
using test::NominalStiffness;
using test::Samples;
using test::TestRobot;

int Best(const ArmVector& v) {
  int best = 0;
  v.maxCoeff(&best);
  return best;
}

TEST(Attribution, ASingleJointOffsetIsAttributedToThatJoint) {
  const RobotKinematics kin = TestRobot();
  for (int joint : {1, 3, 5}) {
    KinematicParameters truth = NominalParameters(NominalStiffness());
    truth.errors.joint_offsets[joint] = 0.3 * kDeg;
    const auto samples = Samples(kin, truth, 25, 0.0, 0.0, 10 + joint);
    const JointAttribution a = AttributeToJoints(kin, NominalStiffness(), samples, 0.3e-3, 1e-3);
    EXPECT_EQ(Best(a.offset), joint) << "joint " << joint + 1;
    EXPECT_GT(a.offset[joint], 0.999) << "joint " << joint + 1;
    // The first-order fit finds the offset itself.
    EXPECT_NEAR(a.offset_value[joint], 0.3 * kDeg, 0.003 * kDeg) << "joint " << joint + 1;
    ASSERT_EQ(a.pose_offset.size(), samples.size());
    for (std::size_t p = 0; p < samples.size(); ++p) {
      EXPECT_GT(a.pose_offset[p][joint], 0.999) << "pose " << p;
      for (int i = 0; i < kArmDof; ++i) {
        EXPECT_GE(a.pose_offset[p][i], -1e-12);
        EXPECT_LE(a.pose_offset[p][i], 1.0 + 1e-12);
      }
    }
  }
}

TEST(Attribution, ACompliantJointIsAttributedToItsCompliance) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = NominalParameters(NominalStiffness());
  truth.compliance[1] = 1.0 / (0.7 * NominalStiffness()[1]);  // joint 2 30 % softer
  const auto samples = Samples(kin, truth, 25, 0.0, 0.0, 21);
  const JointAttribution a = AttributeToJoints(kin, NominalStiffness(), samples, 0.3e-3, 1e-3);
  EXPECT_EQ(Best(a.compliance), 1);
  EXPECT_GT(a.compliance[1], 0.99);
  // A constant offset of the same joint explains it far less: the torques vary in sign.
  EXPECT_LT(a.offset[1], 0.5);
}

TEST(Attribution, NoPosesAttributeNothingAndBadInputThrows) {
  const RobotKinematics kin = TestRobot();
  const auto samples = Samples(kin, NominalParameters(NominalStiffness()), 5, 0.0, 0.0, 3);
  const JointAttribution none = AttributeToJoints(kin, NominalStiffness(), {}, 0.3e-3, 1e-3);
  EXPECT_EQ(none.offset, ArmVector::Zero());
  EXPECT_EQ(none.compliance, ArmVector::Zero());
  EXPECT_TRUE(AttributeToJoints(kin, NominalStiffness(), {}, 0.3e-3, 1e-3).pose_offset.empty());
  EXPECT_THROW(AttributeToJoints(kin, -NominalStiffness(), samples, 0.3e-3, 1e-3),
               std::invalid_argument);
  EXPECT_THROW(AttributeToJoints(kin, NominalStiffness(), samples, 0.0, 1e-3),
               std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
