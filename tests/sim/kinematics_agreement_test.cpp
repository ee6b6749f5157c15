// The nominal kinematics three ways: DH formulas (core), the URDF (urdfdom, generic tree
// walk) and MuJoCo (the MJCF twin before any error is injected). They must agree.
#include <gtest/gtest.h>

#include <random>

#include "core/kinematics/ik.hpp"
#include "core/math/pose.hpp"
#include "sim/mujoco_handles.hpp"
#include "sim/urdf_kinematics.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

struct Deviation {
  double position = 0.0, rotation = 0.0;
  void Update(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    const PoseError e = ComputePoseError(a, b);
    position = std::max(position, e.e_t);
    rotation = std::max(rotation, e.e_theta);
  }
};

TEST(KinematicsAgreement, DhUrdfAndMujocoAgreeOn1000RandomConfigurations) {
  const UrdfKinematics urdf = UrdfKinematics::Load(test::TwinUrdf());
  const RobotKinematics kin = NominalKinematicsFromUrdf(urdf);
  MjModelPtr model = LoadMjcf(test::TwinMjcf());
  MjDataPtr data = MakeData(model.get());
  const mjModel* m = model.get();
  const int tcp = RequireId(m, mjOBJ_SITE, "tcp");
  const int sensor = RequireId(m, mjOBJ_SITE, "sensor");
  const int cam_left = RequireId(m, mjOBJ_CAMERA, "left");
  const int cam_right = RequireId(m, mjOBJ_CAMERA, "right");
  Eigen::Isometry3d mj_to_optical = Eigen::Isometry3d::Identity();
  mj_to_optical.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();

  std::mt19937 rng(2024);
  Deviation urdf_vs_dh, mj_vs_dh, cam_vs_dh;
  for (int trial = 0; trial < 1000; ++trial) {
    const RobotConfiguration c = RandomRobotConfiguration(kin, rng);
    const RobotFrames dh = ComputeFrames(kin, c);

    const auto joints = UrdfJointMap(c);
    urdf_vs_dh.Update(urdf.LinkPose("tcp", joints), dh.T_world_tcp);
    urdf_vs_dh.Update(urdf.LinkPose("sensor", joints), dh.T_world_sensor);
    urdf_vs_dh.Update(urdf.LinkPose("sensor_right", joints), dh.T_world_sensor_right);
    urdf_vs_dh.Update(urdf.LinkPose("arm_base", joints).inverse() * urdf.LinkPose("tcp", joints),
                      ArmTcpFk(kin, c.arm));

    mjData* d = data.get();
    d->qpos[m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "torso_yaw")]] = c.torso_yaw;
    d->qpos[m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "head_pan")]] = c.head[0];
    d->qpos[m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "head_tilt")]] = c.head[1];
    for (int i = 0; i < kArmDof; ++i) {
      d->qpos[m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "arm" + std::to_string(i + 1))]] = c.arm[i];
    }
    mj_kinematics(m, d);
    mj_camlight(m, d);
    mj_vs_dh.Update(PoseFromMj(d->site_xpos + 3 * tcp, d->site_xmat + 9 * tcp), dh.T_world_tcp);
    mj_vs_dh.Update(PoseFromMj(d->site_xpos + 3 * sensor, d->site_xmat + 9 * sensor),
                    dh.T_world_sensor);
    cam_vs_dh.Update(
        PoseFromMj(d->cam_xpos + 3 * cam_left, d->cam_xmat + 9 * cam_left) * mj_to_optical,
        dh.T_world_sensor);
    cam_vs_dh.Update(
        PoseFromMj(d->cam_xpos + 3 * cam_right, d->cam_xmat + 9 * cam_right) * mj_to_optical,
        dh.T_world_sensor_right);
  }
  RecordProperty("urdf_vs_dh_m", std::to_string(urdf_vs_dh.position));
  RecordProperty("mujoco_vs_dh_m", std::to_string(mj_vs_dh.position));
  std::printf(
      "max deviation over 1000 configurations: URDF-DH %.3g m %.3g rad; MuJoCo-DH %.3g m "
      "%.3g rad; cameras-DH %.3g m %.3g rad\n",
      urdf_vs_dh.position, urdf_vs_dh.rotation, mj_vs_dh.position, mj_vs_dh.rotation,
      cam_vs_dh.position, cam_vs_dh.rotation);
  EXPECT_LT(urdf_vs_dh.position, 1e-9);
  EXPECT_LT(urdf_vs_dh.rotation, 1e-9);
  EXPECT_LT(mj_vs_dh.position, 1e-9);
  EXPECT_LT(mj_vs_dh.rotation, 1e-9);
  EXPECT_LT(cam_vs_dh.position, 1e-9);
  EXPECT_LT(cam_vs_dh.rotation, 1e-9);
}

TEST(KinematicsAgreement, CameraIntrinsicsMatchTheRig) {
  MjModelPtr model = LoadMjcf(test::TwinMjcf());
  const int cam = RequireId(model.get(), mjOBJ_CAMERA, "left");
  const double fovy = model->cam_fovy[cam] * M_PI / 180.0;
  EXPECT_NEAR(290.0 / std::tan(fovy / 2.0), 732.5, 1e-9);
  EXPECT_EQ(model->vis.global.offwidth, 780);
  EXPECT_EQ(model->vis.global.offheight, 580);
  EXPECT_EQ(model->vis.quality.offsamples, 0);
}

TEST(KinematicsAgreement, NominalModelIsTable41WithDlrAlpha4) {
  const auto dh = JustinRightArmDh();
  EXPECT_DOUBLE_EQ(dh[2].d, 0.40);
  EXPECT_DOUBLE_EQ(dh[4].d, 0.39);
  EXPECT_DOUBLE_EQ(dh[3].alpha, M_PI_2);
  EXPECT_DOUBLE_EQ(dh[4].theta_offset, -M_PI);
  EXPECT_DOUBLE_EQ(JustinHeadDh()[1].alpha, -M_PI_2);
}

TEST(UrdfKinematics, InputContracts) {
  EXPECT_THROW(UrdfKinematics::Load("/nonexistent/robot.urdf"), std::runtime_error);
  const UrdfKinematics urdf = UrdfKinematics::Load(test::TwinUrdf());
  EXPECT_THROW(urdf.LinkPose("no_such_link", {}), std::runtime_error);
  EXPECT_THROW(urdf.JointOrigin("no_such_joint"), std::runtime_error);
}

}  // namespace
}  // namespace twinbench
