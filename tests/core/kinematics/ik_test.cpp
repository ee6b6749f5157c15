#include "core/kinematics/ik.hpp"

#include <gtest/gtest.h>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

RobotKinematics TestArm() {
  RobotKinematics kin;
  kin.arm_dh = JustinRightArmDh();
  kin.T_flange_tcp = PoseFromXyzRpy({-0.016, 0.0, 0.125}, {0, 0, 0});
  const double deg = M_PI / 180.0;
  kin.arm_lower << -170 * deg, -120 * deg, -170 * deg, -120 * deg, -170 * deg, -30 * deg,
      -170 * deg;
  kin.arm_upper << 170 * deg, 120 * deg, 170 * deg, 120 * deg, 170 * deg, 210 * deg, 170 * deg;
  return kin;
}

TEST(ArmJacobian, MatchesFiniteDifferences) {
  const RobotKinematics kin = TestArm();
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const ArmVector q = RandomArmConfiguration(kin, rng);
    const ArmJacobian J = ArmTcpJacobian(kin, q);
    const double h = 1e-7;
    for (int i = 0; i < kArmDof; ++i) {
      ArmVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Vector6d fd = PoseDifference(ArmTcpFk(kin, qm), ArmTcpFk(kin, qp)) / (2 * h);
      EXPECT_LT((fd - J.col(i)).norm(), 1e-6) << "joint " << i + 1;
    }
  }
}

// The IK's chain (one pass, cos / sin of alpha kept) gives ArmTcpFk's pose and
// ArmTcpJacobian's Jacobian bit for bit, also with the DH table's alphas off their nominal.
TEST(ArmChain, GivesTheFkAndTheJacobianBitForBit) {
  RobotKinematics kin = TestArm();
  kin.arm_dh[3].alpha += 1e-3;
  kin.arm_dh[5].d += 2e-3;
  std::mt19937 rng(7);
  const ArmChain chain(kin);
  for (int trial = 0; trial < 200; ++trial) {
    const ArmVector q = RandomArmConfiguration(kin, rng);
    Eigen::Isometry3d T;
    const ArmJacobian J = chain.FkAndJacobian(q, T);
    EXPECT_EQ(T.matrix(), ArmTcpFk(kin, q).matrix());
    EXPECT_EQ(J, ArmTcpJacobian(kin, q));
  }
}

TEST(ArmIk, Solves500SeededReachablePoses) {
  const RobotKinematics kin = TestArm();
  std::mt19937 rng(500);
  int solved = 0;
  double worst_p = 0, worst_r = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Isometry3d target = ArmTcpFk(kin, RandomArmConfiguration(kin, rng));
    const IkResult r = SolveArmIk(kin, target, rng);
    if (!r.converged) continue;
    const PoseError e = ComputePoseError(ArmTcpFk(kin, r.q), target);
    worst_p = std::max(worst_p, e.e_t);
    worst_r = std::max(worst_r, e.e_theta);
    EXPECT_TRUE(WithinArmLimits(kin, r.q));
    ++solved;
  }
  std::printf("IK: %d / 500 solved, worst %.3g m %.3g rad\n", solved, worst_p, worst_r);
  EXPECT_EQ(solved, 500);
  EXPECT_LT(worst_p, 1e-6);
  EXPECT_LT(worst_r, 1e-5);
}

TEST(ArmIk, FindsDistinctConfigurationsForOnePose) {
  // Fig. 1.3: the same TCP pose reached with different configurations (null space).
  const RobotKinematics kin = TestArm();
  ArmVector q0;
  q0 << 0.3, 0.8, -0.4, 1.4, 0.2, 1.6, 0.3;
  const Eigen::Isometry3d target = ArmTcpFk(kin, q0);
  std::vector<ArmVector> found;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    const IkResult r = SolveArmIk(kin, target, rng);
    ASSERT_TRUE(r.converged) << "seed " << seed;
    bool distinct = true;
    for (const auto& f : found) distinct = distinct && (f - r.q).norm() > 0.2;
    if (distinct) found.push_back(r.q);
  }
  EXPECT_GE(found.size(), 3u);
}

TEST(ArmIk, SameSeedSameSolution) {
  const RobotKinematics kin = TestArm();
  std::mt19937 a(77), b(77);
  ArmVector q0;
  q0 << -0.5, 0.6, 0.4, 1.0, -0.3, 1.2, 0.5;
  const Eigen::Isometry3d target = ArmTcpFk(kin, q0);
  EXPECT_EQ(SolveArmIk(kin, target, a).q, SolveArmIk(kin, target, b).q);
}

TEST(ArmIk, UnreachablePoseIsReportedNotThrown) {
  const RobotKinematics kin = TestArm();
  std::mt19937 rng(3);
  IkSettings s;
  s.max_starts = 5;
  const IkResult r = SolveArmIk(kin, PoseFromXyzRpy({2.0, 0, 0}, {0, 0, 0}), rng, s);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error, 0.5);
}

TEST(ArmIk, NonFiniteTargetThrows) {
  const RobotKinematics kin = TestArm();
  std::mt19937 rng(3);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SolveArmIk(kin, bad, rng), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
