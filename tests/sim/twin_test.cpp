// The twin's truth against the nominal model: exact agreement without errors, and errors
// that match their first-order predictions when injected.
#include "sim/twin.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "core/kinematics/ik.hpp"
#include "sim/mujoco_handles.hpp"
#include "sim/urdf_kinematics.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

RobotKinematics Nominal() {
  return NominalKinematicsFromUrdf(UrdfKinematics::Load(test::TwinUrdf()));
}

JointStiffness EqualStiffness() {
  JointStiffness k;
  k.k_nominal << 20000, 20000, 12000, 12000, 6000, 5000, 5000;
  k.k_true = k.k_nominal;
  return k;
}

RobotConfiguration Pose(double j2, double j4) {
  RobotConfiguration c;
  c.head << 0.0, 0.5;
  c.arm << 0.4, j2, -0.3, j4, 0.2, 1.7, 0.1;
  return c;
}

TEST(Twin, NoInjectedErrorsTrueEqualsNominal) {
  Twin twin(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    RobotConfiguration c = Pose(0.0, 0.0);
    c.arm = RandomArmConfiguration(twin.nominal(), rng);
    c.torso_yaw = 0.1 * k;
    const HeldPose h = twin.Hold(c, rng);
    ASSERT_TRUE(h.equilibrium_converged);
    EXPECT_LT(h.tcp_error_world.e_t, 1e-6);
    EXPECT_LT(h.tcp_error_world.e_theta, 1e-6);
    EXPECT_LT(h.tcp_error_sensor.e_t, 1e-6);
    // With K_true = K_nom the links sit exactly at the commanded angles, under real load.
    EXPECT_LT((h.truth.arm - c.arm).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(h.torques.cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(Twin, EquilibriumSatisfiesEq46WithTrueStiffness) {
  JointStiffness k = EqualStiffness();
  k.k_true = 0.7 * k.k_nominal;
  Twin twin(test::TwinMjcf(), Nominal(), {}, k, {});
  std::mt19937 rng(2);
  const HeldPose h = twin.Hold(Pose(1.0, 1.2), rng);
  ASSERT_TRUE(h.equilibrium_converged);
  // theta = delta + tau / K_true, with tau the gravity load at theta.
  const ArmVector residual = h.truth.arm - (h.motor_angles + h.torques.cwiseQuotient(k.k_true));
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((twin.GravityTorques() - h.torques).cwiseAbs().maxCoeff(), 1e-9);
  // The nominal estimate (Eq. 4.6 with K_nom, no sensor noise) is the commanded angle.
  EXPECT_LT((h.nominal_estimate.arm - h.commanded.arm).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Twin, GravityTorqueMatchesSubtreeMoment) {
  // Independent oracle for MuJoCo's qfrc_bias: the gravity moment of the distal subtree
  // about each joint axis, from masses and centres of mass.
  Twin twin(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  std::mt19937 rng(3);
  twin.Hold(Pose(0.9, 1.0), rng);
  const mjModel* m = twin.model();
  const mjData* d = twin.data();
  const ArmVector tau = twin.GravityTorques();
  const Eigen::Vector3d g(0, 0, -9.81);
  for (int i = 0; i < kArmDof; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, ("arm" + std::to_string(i + 1)).c_str());
    const int b = m->jnt_bodyid[j];
    const Eigen::Vector3d com(d->subtree_com + 3 * b), anchor(d->xanchor + 3 * j),
        axis(d->xaxis + 3 * j);
    const double expected = (com - anchor).cross(m->body_subtreemass[b] * g).dot(axis);
    EXPECT_NEAR(tau[i], expected, 1e-9) << "joint " << i + 1;
  }
}

TEST(Twin, JointOffsetMatchesJacobianPrediction) {
  const RobotKinematics nominal = Nominal();
  for (int joint = 0; joint < kArmDof; ++joint) {
    KinematicErrors e;
    e.joint_offsets[joint] = 0.3 * M_PI / 180.0;
    Twin twin(test::TwinMjcf(), nominal, e, EqualStiffness(), {});
    std::mt19937 rng(4);
    const RobotConfiguration c = Pose(0.8, 1.1);
    const HeldPose h = twin.Hold(c, rng);
    // First order: the true TCP moves by J dtheta (arm-base frame, so rotate to world).
    const Vector6d predicted = ArmTcpJacobian(nominal, c.arm) * e.joint_offsets;
    const Eigen::Matrix3d R = ComputeFrames(nominal, c).T_world_armbase.linear();
    const Vector6d actual = PoseDifference(h.T_world_tcp_fk, h.T_world_tcp_true);
    const Eigen::Vector3d dp = R * predicted.head<3>(), dw = R * predicted.tail<3>();
    EXPECT_NEAR((actual.head<3>() - dp).norm() / dp.norm(), 0.0, 0.05) << "joint " << joint + 1;
    EXPECT_NEAR((actual.tail<3>() - dw).norm() / dw.norm(), 0.0, 0.05) << "joint " << joint + 1;
    EXPECT_GT(h.tcp_error_world.e_t + 0.1 * h.tcp_error_world.e_theta, 1e-5);
  }
}

TEST(Twin, StiffnessMismatchErrorGrowsWithLoadAsPredicted) {
  const RobotKinematics nominal = Nominal();
  JointStiffness k = EqualStiffness();
  k.k_true = 0.8 * k.k_nominal;  // joints 25 % more compliant than believed
  Twin twin(test::TwinMjcf(), nominal, {}, k, {});
  std::mt19937 rng(5);
  // A stretched arm (large gravity load) and a folded one (small load).
  double previous_error = 0.0, previous_load = 0.0;
  for (const RobotConfiguration& c : {Pose(0.3, 2.0), Pose(1.2, 1.0), Pose(1.5, 0.2)}) {
    const HeldPose h = twin.Hold(c, rng);
    const ArmVector deflection =
        h.torques.cwiseProduct(k.k_true.cwiseInverse() - k.k_nominal.cwiseInverse());
    const Vector6d predicted = ArmTcpJacobian(nominal, c.arm) * deflection;
    const double load = h.torques.norm();
    std::printf("load %.1f Nm: TCP error %.3f mm, predicted %.3f mm\n", load,
                h.tcp_error_world.e_t * 1e3, predicted.head<3>().norm() * 1e3);
    EXPECT_NEAR(h.tcp_error_world.e_t, predicted.head<3>().norm(),
                0.05 * predicted.head<3>().norm());
    EXPECT_NEAR(h.tcp_error_world.e_theta, predicted.tail<3>().norm(),
                0.05 * predicted.tail<3>().norm());
    if (previous_load > 0.0) {
      EXPECT_GT(load, previous_load);
      EXPECT_GT(h.tcp_error_world.e_t, previous_error);
    }
    previous_load = load;
    previous_error = h.tcp_error_world.e_t;
  }
}

TEST(Twin, MujocoTruthMatchesAnalyticTrueKinematics) {
  // Offsets, link length, docking and extrinsic errors written into MuJoCo must give the
  // same frames as the perturbed DH model (rigid part of the truth).
  KinematicErrors e;
  e.joint_offsets << 0.002, -0.001, 0.003, 0.001, -0.002, 0.001, 0.0005;
  e.d_errors << 0.0, 0.0, 0.001, 0.0, -0.0008, 0.0, 0.0;
  e.a_errors << 0.0, 0.0005, 0.0, -0.0004, 0.0, 0.0003, 0.0;
  e.docking = PoseFromXyzRpy({0.001, -0.0005, 0.0008}, {0.001, -0.002, 0.0015});
  e.extrinsics = PoseFromXyzRpy({0.0005, 0.0002, -0.0003}, {0.0008, 0.0005, -0.001});
  Twin twin(test::TwinMjcf(), Nominal(), e, EqualStiffness(), {});
  std::mt19937 rng(6);
  for (int k = 0; k < 10; ++k) {
    RobotConfiguration c = Pose(0.5, 1.0);
    c.arm = RandomArmConfiguration(twin.nominal(), rng);
    c.torso_yaw = -1.0 + 0.2 * k;
    const HeldPose h = twin.Hold(c, rng);
    const RobotFrames f = ComputeFrames(twin.true_kinematics(), h.truth);
    EXPECT_LT(ComputePoseError(f.T_world_tcp, h.T_world_tcp_true).e_t, 1e-9);
    EXPECT_LT(ComputePoseError(f.T_world_tcp, h.T_world_tcp_true).e_theta, 1e-9);
    EXPECT_LT(ComputePoseError(f.T_world_sensor, h.T_world_sensor_true).e_t, 1e-9);
    EXPECT_LT(ComputePoseError(f.T_world_sensor, h.T_world_sensor_true).e_theta, 1e-9);
    EXPECT_GT(h.tcp_error_world.e_t, 1e-4);  // the errors are visible at the TCP
  }
}

TEST(Twin, LateralComplianceDeflectsInverselyWithStiffness) {
  const RobotKinematics nominal = Nominal();
  const RobotConfiguration c = Pose(1.0, 1.0);
  std::vector<double> errors;
  for (double k_lat : {2.0e5, 1.0e5}) {
    JointStiffness k = EqualStiffness();
    k.k_lateral = ArmVector::Constant(k_lat);
    Twin twin(test::TwinMjcf(), nominal, {}, k, {});
    std::mt19937 rng(7);
    const HeldPose h = twin.Hold(c, rng);
    ASSERT_TRUE(h.equilibrium_converged);
    errors.push_back(h.tcp_error_world.e_t);
    // Joint angles are untouched: this error is invisible to the joint sensors.
    EXPECT_LT((h.truth.arm - c.arm).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_GT(errors[0], 1e-5);
  EXPECT_NEAR(errors[1] / errors[0], 2.0, 0.05);
}

TEST(Twin, SensorNoiseIsSeeded) {
  SensorNoiseConfig noise;
  noise.motor_angle_sigma = 1e-4;
  noise.torque_sigma = 0.1;
  Twin twin(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), noise);
  std::mt19937 a(9), b(9), c(10);
  const HeldPose ha = twin.Hold(Pose(0.8, 1.0), a);
  const HeldPose hb = twin.Hold(Pose(0.8, 1.0), b);
  const HeldPose hc = twin.Hold(Pose(0.8, 1.0), c);
  EXPECT_EQ(ha.measured_torques, hb.measured_torques);
  EXPECT_NE(ha.measured_torques, hc.measured_torques);
  EXPECT_GT(ha.tcp_error_world.e_t, 0.0);
}

TEST(Twin, PayloadAddsThePointMassMomentAtTheTcp) {
  // A payload of m kg at the TCP adds -m g dz_tcp/dq_i to joint i's gravity torque (the
  // virtual work of the weight), with dz_tcp/dq by central differences of the TCP height;
  // 0 kg restores the hand exactly.
  Twin twin(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  std::mt19937 rng(4);
  const RobotConfiguration q = Pose(0.9, 1.0);
  const ArmVector tau0 = twin.Hold(q, rng).torques;
  twin.SetPayload(3.0);
  EXPECT_DOUBLE_EQ(twin.payload(), 3.0);
  const ArmVector tau3 = twin.Hold(q, rng).torques;
  const int site = mj_name2id(twin.model(), mjOBJ_SITE, "tcp");
  auto height = [&](int i, double h) {
    RobotConfiguration p = q;
    p.arm[i] += h;
    twin.Hold(p, rng);  // equal true and nominal stiffness: the link angles are p's
    return twin.data()->site_xpos[3 * site + 2];
  };
  for (int i = 0; i < kArmDof; ++i) {
    const double dz = (height(i, 1e-6) - height(i, -1e-6)) / 2e-6;
    EXPECT_NEAR(tau3[i] - tau0[i], -3.0 * 9.81 * dz, 1e-6) << "joint " << i + 1;
  }
  EXPECT_GT(std::abs(tau3[1] - tau0[1]), 1.0);  // the shoulder carries it
  // Held 10 cm along the TCP's z (a tool beyond the fingers): the same at that point.
  const Eigen::Vector3d offset(0.0, 0.0, 0.1);
  twin.SetPayload(2.0, offset);
  const ArmVector tau2 = twin.Hold(q, rng).torques;
  auto offset_height = [&](int i, double h) {
    RobotConfiguration p = q;
    p.arm[i] += h;
    twin.Hold(p, rng);
    const mjData* d = twin.data();
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->site_xmat + 9 * site);
    return d->site_xpos[3 * site + 2] + (R * offset).z();
  };
  for (int i = 0; i < kArmDof; ++i) {
    const double dz = (offset_height(i, 1e-6) - offset_height(i, -1e-6)) / 2e-6;
    EXPECT_NEAR(tau2[i] - tau0[i], -2.0 * 9.81 * dz, 1e-6) << "joint " << i + 1 << ", offset";
  }
  twin.SetPayload(0.0);
  const ArmVector again = twin.Hold(q, rng).torques;
  for (int i = 0; i < kArmDof; ++i) EXPECT_EQ(again[i], tau0[i]) << "joint " << i + 1;
  EXPECT_THROW(twin.SetPayload(-1.0), std::invalid_argument);
  EXPECT_THROW(twin.SetPayload(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(twin.SetPayload(1.0, Eigen::Vector3d(0, NAN, 0)), std::invalid_argument);
}

TEST(Twin, InputContracts) {
  Twin twin(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  std::mt19937 rng(1);
  RobotConfiguration c = Pose(0.5, 1.0);
  c.arm[1] = 3.0;  // beyond joint 2's 120 deg
  EXPECT_THROW(twin.Hold(c, rng), std::invalid_argument);
  c = Pose(0.5, 1.0);
  c.arm[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(twin.Hold(c, rng), std::invalid_argument);
  JointStiffness bad = EqualStiffness();
  bad.k_true[3] = 0.0;
  EXPECT_THROW(Twin(test::TwinMjcf(), Nominal(), {}, bad, {}), std::invalid_argument);
  EXPECT_THROW(Twin("/nonexistent.xml", Nominal(), {}, EqualStiffness(), {}), std::runtime_error);
}

// Within an MjcfCacheScope the twin's model is compiled once and copied: the copies are the
// compiled model bit for bit, each its own (a twin's writes stay in it), and a missing file
// still fails (it is not cached).
TEST(Twin, CachedModelsAreCopiesOfTheCompiledOne) {
  const MjModelPtr fresh = LoadMjcf(test::TwinMjcf());
  MjModelPtr a, b;
  {
    const MjcfCacheScope scope;
    a = LoadMjcf(test::TwinMjcf());
    b = LoadMjcf(test::TwinMjcf());
    EXPECT_THROW(LoadMjcf("/nonexistent.xml"), std::runtime_error);
  }
  ASSERT_NE(a.get(), b.get());
  ASSERT_EQ(a->nbuffer, fresh->nbuffer);
  EXPECT_EQ(std::memcmp(a->tex_rgb, fresh->tex_rgb, fresh->ntexdata), 0);
  EXPECT_EQ(std::memcmp(a->body_pos, fresh->body_pos, sizeof(mjtNum) * 3 * fresh->nbody), 0);
  EXPECT_EQ(std::memcmp(a->geom_size, fresh->geom_size, sizeof(mjtNum) * 3 * fresh->ngeom), 0);
  a->body_pos[3] += 0.01;
  EXPECT_EQ(b->body_pos[3], fresh->body_pos[3]);
  // Twins made inside a scope hold the same state as twins made outside one.
  std::mt19937 rng1(4), rng2(4);
  Twin plain(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  const MjcfCacheScope scope;
  Twin first(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  Twin cached(test::TwinMjcf(), Nominal(), {}, EqualStiffness(), {});
  const HeldPose h1 = plain.Hold(Pose(0.5, 1.0), rng1);
  const HeldPose h2 = cached.Hold(Pose(0.5, 1.0), rng2);
  EXPECT_TRUE(h1.T_sensor_tcp_true.isApprox(h2.T_sensor_tcp_true, 0.0));
}

}  // namespace
}  // namespace twinbench
