// Any URDF as a KinematicTree: the twin's own URDF agrees with the DH model, mimic and
// prismatic joints and inertials come through, and a bad URDF is an error naming the file.
#include "sim/urdf_tree.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/kinematics/ik.hpp"
#include "core/kinematics/robot_from_tree.hpp"
#include "sim/urdf_kinematics.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

// The tree's configuration vector of a robot configuration, by joint name.
Eigen::VectorXd TreeConfiguration(const KinematicTree& t, const RobotConfiguration& c) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(t.NumVariables());
  for (const auto& [name, value] : UrdfJointMap(c)) q[*t.VariableOf(t.JointIndex(name))] = value;
  return q;
}

double Deviation(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(UrdfTree, TheTwinsUrdfAgreesWithTheDhModelTo1e9) {
  const KinematicTree t = LoadUrdfTree(test::TwinUrdf());
  const RobotKinematics kin = NominalKinematicsFromUrdf(UrdfKinematics::Load(test::TwinUrdf()));
  ASSERT_EQ(t.NumVariables(), 10);  // torso yaw, pan, tilt, 7 arm joints
  EXPECT_EQ(t.links()[t.root()].name, "world");
  const int tcp = t.LinkIndex("tcp"), sensor = t.LinkIndex("sensor"),
            right = t.LinkIndex("sensor_right"), armbase = t.LinkIndex("arm_base");
  std::mt19937 rng(7);
  double worst = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const RobotConfiguration c = RandomRobotConfiguration(kin, rng);
    const RobotFrames dh = ComputeFrames(kin, c);
    const Eigen::VectorXd q = TreeConfiguration(t, c);
    const std::vector<Eigen::Isometry3d> T = t.LinkPoses(q);
    worst = std::max(
        {worst, Deviation(T[tcp], dh.T_world_tcp), Deviation(T[sensor], dh.T_world_sensor),
         Deviation(T[right], dh.T_world_sensor_right), Deviation(T[armbase], dh.T_world_armbase)});
    // The arm's columns of the tree's Jacobian, in arm-base coordinates, are the DH one's.
    const Eigen::MatrixXd J = t.PointJacobian(tcp, q);
    const Eigen::Matrix3d R = dh.T_world_armbase.linear().transpose();
    const ArmJacobian J_dh = ArmTcpJacobian(kin, c.arm);
    for (int i = 0; i < kArmDof; ++i) {
      const int v = *t.VariableOf(t.JointIndex("arm" + std::to_string(i + 1)));
      worst_jacobian = std::max(
          {worst_jacobian, (R * J.col(v).head<3>() - J_dh.col(i).head<3>()).cwiseAbs().maxCoeff(),
           (R * J.col(v).tail<3>() - J_dh.col(i).tail<3>()).cwiseAbs().maxCoeff()});
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-9);
  // Limits come through.
  const TreeJoint& arm2 = t.joints()[t.JointIndex("arm2")];
  EXPECT_DOUBLE_EQ(arm2.lower, kin.arm_lower[1]);
  EXPECT_DOUBLE_EQ(arm2.upper, kin.arm_upper[1]);
}

// Two arms and a head on a torso whose second joint follows the first (q_t2 = -q_t1 + 0.1),
// a prismatic gripper, and inertials.
const char* kDualArm = R"(<?xml version="1.0"?>
<robot name="dual">
  <link name="base"/>
  <link name="torso1"><inertial><origin xyz="0 0 0.2"/><mass value="10"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="torso2"/>
  <link name="left_upper"><inertial><origin xyz="0.15 0 0"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="right_upper"/>
  <link name="left_finger"/>
  <link name="head"/>
  <joint name="torso_1" type="revolute"><parent link="base"/><child link="torso1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="torso_2" type="revolute"><parent link="torso1"/><child link="torso2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="torso_1" multiplier="-1" offset="0.1"/></joint>
  <joint name="left_shoulder" type="revolute"><parent link="torso2"/><child link="left_upper"/>
    <origin xyz="0 0.2 0.1" rpy="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="right_shoulder" type="continuous"><parent link="torso2"/><child link="right_upper"/>
    <origin xyz="0 -0.2 0.1"/><axis xyz="1 0 0"/></joint>
  <joint name="left_gripper" type="prismatic"><parent link="left_upper"/><child link="left_finger"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.05" effort="1" velocity="1"/></joint>
  <joint name="neck" type="fixed"><parent link="torso2"/><child link="head"/><origin xyz="0 0 0.3"/></joint>
</robot>)";

TEST(UrdfTree, MimicPrismaticSeveralChainsAndInertialsComeThrough) {
  const KinematicTree t = ParseUrdfTree(kDualArm, "dual.urdf");
  ASSERT_EQ(t.NumVariables(), 4);  // torso_1, both shoulders, the gripper
  EXPECT_FALSE(t.VariableOf(t.JointIndex("torso_2")));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  q[*t.VariableOf(t.JointIndex("torso_1"))] = 0.3;
  q[*t.VariableOf(t.JointIndex("left_gripper"))] = 0.02;
  // The head sits on torso2: with torso_2 = -0.3 + 0.1 the tilts nearly cancel.
  const Eigen::Isometry3d head = t.LinkPose(t.LinkIndex("head"), q);
  const Eigen::Isometry3d expected =
      Eigen::Translation3d(0, 0, 0.3) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
      Eigen::Translation3d(0, 0, 0.4) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
      Eigen::Translation3d(0, 0, 0.3);
  EXPECT_LT(Deviation(head, expected), 1e-12);
  const TreeJoint& gripper = t.joints()[t.JointIndex("left_gripper")];
  EXPECT_EQ(gripper.type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(gripper.upper, 0.05);
  EXPECT_EQ(t.joints()[t.JointIndex("right_shoulder")].type, JointType::kContinuous);
  const TreeLink& torso = t.links()[t.LinkIndex("torso1")];
  EXPECT_DOUBLE_EQ(torso.inertial.mass, 10.0);
  EXPECT_LT((torso.inertial.com - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-15);
  // Gravity loads the torso joint (the masses sit off its axis once it tilts).
  const Eigen::VectorXd Q = t.GravityLoad(q, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_GT(std::abs(Q[*t.VariableOf(t.JointIndex("torso_1"))]), 1.0);
}

TEST(UrdfTree, ABadUrdfIsAnErrorNamingTheFileAndTheProblem) {
  auto error = [](const std::string& xml) {
    try {
      ParseUrdfTree(xml, "bad.urdf");
    } catch (const UrdfError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("<robot name='x'><link name='a'></robot>").find("bad.urdf: not a valid URDF"),
            std::string::npos);
  const std::string floating =
      "<robot name='x'><link name='a'/><link name='b'/><joint name='free' type='floating'>"
      "<parent link='a'/><child link='b'/></joint></robot>";
  EXPECT_NE(error(floating).find("bad.urdf: joint 'free' is floating or planar"),
            std::string::npos);
  const std::string cycle =
      "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/><mimic joint='j2'/></joint>"
      "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/><mimic joint='j1'/></joint></robot>";
  EXPECT_NE(error(cycle).find("mimics form a cycle"), std::string::npos) << error(cycle);
  EXPECT_THROW(LoadUrdfTree("/nonexistent.urdf"), UrdfError);
}

// The bench's robot read from a tree by roles: the twin's URDF gives its DH model (every
// frame to 1e-12 over 200 configurations); a robot with other dimensions and link names
// gives its own; a tree of another structure is refused, naming the joint or link.
TEST(UrdfTree, TheRobotsKinematicsComeFromAnyTreeOfItsStructure) {
  const KinematicTree t = LoadUrdfTree(test::TwinUrdf());
  const RobotKinematics kin = NominalKinematicsFromUrdf(UrdfKinematics::Load(test::TwinUrdf()));
  const RobotKinematics read = RobotKinematicsFromTree(t, RobotRoles{}, kin.baseline);
  std::mt19937 rng(11);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const RobotConfiguration c = RandomRobotConfiguration(kin, rng);
    const RobotFrames a = ComputeFrames(kin, c), b = ComputeFrames(read, c);
    worst = std::max({worst, Deviation(a.T_sensor_tcp, b.T_sensor_tcp),
                      Deviation(a.T_world_tcp, b.T_world_tcp),
                      Deviation(a.T_world_sensor, b.T_world_sensor)});
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(read.arm_lower, kin.arm_lower);
  EXPECT_EQ(read.head_upper, kin.head_upper);

  // Another robot: arm3 5 mm longer along its axis (d), the camera and TCP links renamed
  // and behind an extra fixed joint each.
  std::vector<TreeLink> links = t.links();
  std::vector<TreeJoint> joints = t.joints();
  const Eigen::Isometry3d tool =
      Eigen::Translation3d(0.0, 0.0, 0.02) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  for (TreeJoint& j : joints) {
    if (j.name == "arm3") j.origin = j.origin * Eigen::Translation3d(0.0, 0.0, 0.005);
  }
  links.push_back({"left_optical", {}});
  links.push_back({"tool0", {}});
  joints.push_back({"optical_fixed",
                    JointType::kFixed,
                    "sensor",
                    "left_optical",
                    Eigen::Isometry3d::Identity(),
                    Eigen::Vector3d::UnitZ(),
                    0,
                    0,
                    {}});
  joints.push_back(
      {"tool_fixed", JointType::kFixed, "tcp", "tool0", tool, Eigen::Vector3d::UnitZ(), 0, 0, {}});
  const KinematicTree other(links, joints);
  RobotRoles roles;
  roles.camera_link = "left_optical";
  roles.tcp_link = "tool0";
  const RobotKinematics o = RobotKinematicsFromTree(other, roles, kin.baseline);
  EXPECT_NEAR(o.arm_dh[2].d, kin.arm_dh[2].d + 0.005, 1e-12);
  EXPECT_LT(Deviation(o.T_flange_tcp, kin.T_flange_tcp * tool), 1e-12);
  const RobotConfiguration c = RandomRobotConfiguration(kin, rng);
  Eigen::VectorXd q = TreeConfiguration(other, c);
  const Eigen::Isometry3d expected = other.LinkPose(other.LinkIndex("left_optical"), q).inverse() *
                                     other.LinkPose(other.LinkIndex("tool0"), q);
  EXPECT_LT(Deviation(ComputeFrames(o, c).T_sensor_tcp, expected), 1e-12);

  // Not of the structure: each refused with the reason.
  auto refused = [&](std::vector<TreeJoint> js, const RobotRoles& r, const std::string& why) {
    try {
      RobotKinematicsFromTree(KinematicTree(t.links(), std::move(js)), r, 0.1);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  RobotRoles missing;
  missing.arm_joints[6] = "wrist";
  refused(t.joints(), missing, "arm joint 'wrist': not in the robot");
  RobotRoles no_camera;
  no_camera.camera_link = "eye";
  refused(t.joints(), no_camera, "camera link 'eye': not in the robot");
  std::vector<TreeJoint> tilted = t.joints();
  for (TreeJoint& j : tilted) {
    if (j.name == "arm4") j.axis = Eigen::Vector3d::UnitY();
  }
  refused(tilted, RobotRoles{}, "arm joint 'arm4': turns about (0.000000, 1.000000, 0.000000)");
  std::vector<TreeJoint> skewed = t.joints();
  for (TreeJoint& j : skewed) {
    if (j.name == "arm2") j.origin = j.origin * Eigen::Translation3d(0.0, 0.004, 0.0);
  }
  refused(skewed, RobotRoles{}, "arm joint 'arm2': its origin is no modified DH row");
  RobotRoles swapped;
  std::swap(swapped.arm_joints[2], swapped.arm_joints[3]);
  refused(t.joints(), swapped, "arm joint 'arm4': its parent link");
  RobotRoles camera_on_arm;
  camera_on_arm.camera_link = "tcp";
  refused(t.joints(), camera_on_arm,
          "camera: 'head_tilt' is not on the way from the root to 'tcp'");
}

}  // namespace
}  // namespace twinbench
