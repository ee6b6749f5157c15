// Pose design on synthetic data: the sensitivity is the prediction's derivative, the design
// beats the first candidates where the loads differ, its predicted standard errors are
// those of repeated noisy identifications at the designed poses, and what no candidate
// loads stays out of the criterion.
#include "core/identification/pose_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/math/draws.hpp"
#include "tests/core/identification/synthetic_arm.hpp"

namespace twinbench {
namespace {

using namespace test;  // the synthetic arm

int IndexOf(const PoseDesign& d, const std::string& name) {
  for (std::size_t k = 0; k < d.parameters.size(); ++k) {
    if (ParameterName(d.parameters[k]) == name) return static_cast<int>(k);
  }
  throw std::runtime_error("no parameter " + name);
}

TEST(PoseDesign, SensitivityIsTheDerivativeOfThePredictedPose) {
  const RobotKinematics kin = TestRobot();
  const ArmVector k = NominalStiffness();
  const KinematicParameters p0 = NominalParameters(k);
  IdentificationSample s = Samples(kin, p0, 1, 0.0, 0.0, 3)[0];
  IdentificationChoice choice;  // offsets and compliance
  Matrix6d W = Matrix6d::Identity();
  W.diagonal() << 1e4, 2e4, 3e4, 1e3, 2e3, 3e3;
  const Eigen::MatrixXd J = NominalSensitivity(kin, k, {s}, choice, W);
  ASSERT_EQ(J.rows(), 6);
  ASSERT_EQ(J.cols(), 14);
  auto residual = [&](const KinematicParameters& p) {
    return Vector6d(W * PoseResidual(PredictSensorTcp(kin, p, s), s.T_sensor_tcp));
  };
  // joint_offset_3 per deg, by central differences of 1 mdeg.
  KinematicParameters pp = p0, pm = p0;
  pp.errors.joint_offsets[2] += 1e-3 * kDeg;
  pm.errors.joint_offsets[2] -= 1e-3 * kDeg;
  const Vector6d d_offset = (residual(pp) - residual(pm)) / 2e-3;
  EXPECT_LT((J.col(2) - d_offset).norm(), 1e-4 * d_offset.norm());
  // stiffness_5 per percent of its nominal: K = K_nominal (1 + x / 100).
  pp = pm = p0;
  pp.compliance[4] = 1.0 / (k[4] * (1.0 + 1e-5));
  pm.compliance[4] = 1.0 / (k[4] * (1.0 - 1e-5));
  const Vector6d d_stiffness = (residual(pp) - residual(pm)) / 2e-3;
  EXPECT_GT(d_stiffness.norm(), 0.0);
  EXPECT_LT((J.col(7 + 4) - d_stiffness).norm(), 1e-4 * d_stiffness.norm());
}

// Candidates of which only one in five carries load (four times the synthetic torques, the
// others a tenth): random (the first ones) sees the
// compliance poorly, the design picks the loaded ones.
std::vector<IdentificationSample> Candidates(const RobotKinematics& kin, int n) {
  std::vector<IdentificationSample> c =
      Samples(kin, NominalParameters(NominalStiffness()), n, 0.0, 0.0, 11);
  for (int i = 0; i < n; ++i) {
    c[i].torques *= i % 5 == 4 ? 4.0 : 0.1;
    c[i].torques[6] = 0.0;  // joint 7 never loaded
  }
  return c;
}

PoseDesignSettings Settings() {
  PoseDesignSettings o;  // offsets and compliance
  o.sigma << 0.1e-3, 0.1e-3, 0.1e-3, 0.05 * kDeg, 0.05 * kDeg, 0.05 * kDeg;
  o.tolerance.assign(7, 0.02);                  // deg
  o.tolerance.insert(o.tolerance.end(), 7, 5);  // percent
  return o;
}

TEST(PoseDesign, ChoosesTheLoadedPosesAndLeavesOutWhatNoneLoads) {
  const RobotKinematics kin = TestRobot();
  const auto candidates = Candidates(kin, 200);
  const PoseDesign d = DesignPoses(kin, NominalStiffness(), candidates, 30, Settings());
  ASSERT_EQ(d.chosen.size(), 30u);
  ASSERT_EQ(d.parameters.size(), 14u);
  int loaded = 0;
  for (int i : d.chosen) loaded += i % 5 == 4;
  EXPECT_GE(loaded, 20);  // of the 40 loaded candidates; the first 30 hold 6
  EXPECT_LT(d.criterion_design, 0.5 * d.criterion_first);
  const int k5 = IndexOf(d, "stiffness_5"), k7 = IndexOf(d, "stiffness_7");
  EXPECT_LT(d.se_design[k5], 0.6 * d.se_first[k5]);
  EXPECT_LE(d.se_all[k5], d.se_design[k5]);
  EXPECT_TRUE(d.in_criterion[k5]);
  // Joint 7 carries no torque anywhere: its stiffness only has the weak prior.
  EXPECT_FALSE(d.in_criterion[k7]);
  EXPECT_GT(d.se_all[k7], 100.0);
  // Without tolerances every parameter weighs alike.
  PoseDesignSettings plain = Settings();
  plain.tolerance.clear();
  EXPECT_EQ(DesignPoses(kin, NominalStiffness(), candidates, 30, plain).chosen.size(), 30u);
}

TEST(PoseDesign, PredictedStandardErrorsAreTheScatterOfRepeatedIdentifications) {
  const RobotKinematics kin = TestRobot();
  const ArmVector k = NominalStiffness();
  const auto candidates = Candidates(kin, 120);
  PoseDesignSettings o = Settings();
  const PoseDesign d = DesignPoses(kin, k, candidates, 30, o);
  // Measurements at the designed poses with the assumed noise, identified again and again
  // with the same (fixed, isotropic) sigmas and no robust loss.
  IdentificationSettings id;
  id.sigma_t = 0.1e-3;
  id.sigma_rot = 0.05 * kDeg;
  id.huber_sigmas = 0.0;
  id.min_sensitivity = 0.0;
  const KinematicParameters p0 = NominalParameters(k);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const int trials = 60;
  const int o2 = IndexOf(d, "joint_offset_2"), k5 = IndexOf(d, "stiffness_5");
  double ss_offset = 0.0, ss_stiffness = 0.0;
  int used = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<IdentificationSample> samples;
    for (int i : d.chosen) {
      IdentificationSample s = candidates[i];
      Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
      noise.translation() = DrawVector3([&] { return double(g(rng)); }) * 0.1e-3;
      const Eigen::Vector3d w = DrawVector3([&] { return double(g(rng)); }) * 0.05 * kDeg;
      noise.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
      s.T_sensor_tcp = PredictSensorTcp(kin, p0, s) * noise;
      samples.push_back(s);
    }
    const IdentificationResult r = IdentifyKinematics(kin, k, samples, id);
    const auto& po = r.parameters[o2];
    const auto& pk = r.parameters[k5];
    ASSERT_EQ(ParameterName(po.id), "joint_offset_2");
    ASSERT_EQ(ParameterName(pk.id), "stiffness_5");
    if (!po.identifiable || !pk.identifiable) continue;
    ++used;
    ss_offset += po.value * po.value;
    const double percent = 100.0 * (pk.value - k[4]) / k[4];
    ss_stiffness += percent * percent;
  }
  ASSERT_GE(used, trials - 2);
  // 60 trials estimate a standard deviation to about 10 %.
  EXPECT_NEAR(std::sqrt(ss_offset / used) / d.se_design[o2], 1.0, 0.3);
  EXPECT_NEAR(std::sqrt(ss_stiffness / used) / d.se_design[k5], 1.0, 0.3);
}

TEST(PoseDesign, InputContracts) {
  const RobotKinematics kin = TestRobot();
  const auto candidates = Candidates(kin, 20);
  const ArmVector k = NominalStiffness();
  EXPECT_THROW(DesignPoses(kin, k, candidates, 0, Settings()), std::invalid_argument);
  EXPECT_THROW(DesignPoses(kin, k, candidates, 21, Settings()), std::invalid_argument);
  PoseDesignSettings o = Settings();
  o.tolerance.pop_back();
  EXPECT_THROW(DesignPoses(kin, k, candidates, 5, o), std::invalid_argument);
  o = Settings();
  o.tolerance[3] = -1.0;
  EXPECT_THROW(DesignPoses(kin, k, candidates, 5, o), std::invalid_argument);
  o = Settings();
  o.sigma[2] = 0.0;
  EXPECT_THROW(DesignPoses(kin, k, candidates, 5, o), std::invalid_argument);
  o = Settings();
  o.choice = IdentificationChoice::None();
  o.tolerance.clear();
  EXPECT_THROW(DesignPoses(kin, k, candidates, 5, o), std::invalid_argument);
  EXPECT_THROW(NominalSensitivity(kin, ArmVector::Zero(), {candidates[0]}, Settings().choice,
                                  Matrix6d::Identity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
