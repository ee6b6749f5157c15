// The identification math on synthetic data with known answers: exact measurements are
// recovered to 1e-9, confounded parameters are reported as not identifiable, and noisy
// measurements give estimates within a few standard errors.
#include "core/identification/kinematic_identification.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/math/pose.hpp"
#include "tests/core/identification/synthetic_arm.hpp"

namespace twinbench {
namespace {

using test::kDeg;
using test::NominalStiffness;
using test::Samples;
using test::TestRobot;
using test::Truth;

const IdentifiedParameter& Find(const IdentificationResult& r, const std::string& name) {
  for (const auto& p : r.parameters) {
    if (ParameterName(p.id) == name) return p;
  }
  throw std::runtime_error("no parameter " + name);
}

TEST(KinematicIdentification, RecoversOffsetsAndStiffnessFromExactData) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = Truth();
  truth.errors.docking = truth.errors.extrinsics = Eigen::Isometry3d::Identity();
  const auto samples = Samples(kin, truth, 30, 0.0, 0.0, 1);
  IdentificationSettings o;
  o.huber_sigmas = 0.0;
  const IdentificationResult r = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  EXPECT_EQ(r.chosen, 14);
  EXPECT_EQ(r.rank, 14);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.rms_t_before, 1e-3);
  EXPECT_LT(r.rms_t_after, 1e-12);
  for (int i = 0; i < kArmDof; ++i) {
    EXPECT_NEAR(r.estimate.errors.joint_offsets[i], truth.errors.joint_offsets[i], 1e-9)
        << "joint " << i + 1;
    EXPECT_NEAR(r.estimate.compliance[i] / truth.compliance[i], 1.0, 1e-9) << "joint " << i + 1;
    const IdentifiedParameter& k = Find(r, "stiffness_" + std::to_string(i + 1));
    EXPECT_NEAR(k.value, 1.0 / truth.compliance[i], 1e-9 / truth.compliance[i]);
  }
  EXPECT_NEAR(Find(r, "joint_offset_4").value, 1.0, 1e-7);  // reported in degrees
}

TEST(KinematicIdentification, RecoversDockingAndExtrinsicsWhenTheHeadMoves) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = NominalParameters(NominalStiffness());
  truth.errors.docking = Truth().errors.docking;
  truth.errors.extrinsics = Truth().errors.extrinsics;
  const auto samples = Samples(kin, truth, 30, 0.0, 0.0, 2);
  IdentificationSettings o;
  o.choice = {ParameterGroup::kDocking, ParameterGroup::kExtrinsics};
  const IdentificationResult r = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  EXPECT_EQ(r.rank, 12);
  EXPECT_LT(PoseResidual(r.estimate.errors.docking, truth.errors.docking).norm(), 1e-9);
  EXPECT_LT(PoseResidual(r.estimate.errors.extrinsics, truth.errors.extrinsics).norm(), 1e-9);
}

TEST(KinematicIdentification, ReportsConfoundedParametersAsNotIdentifiable) {
  // Joint 1's offset turns about the arm base's z, as the docking's z rotation does; with a
  // fixed head, docking and extrinsics are one rigid transform.
  const RobotKinematics kin = TestRobot();
  const KinematicParameters truth = Truth();
  std::vector<IdentificationSample> samples = Samples(kin, truth, 30, 0.0, 0.0, 3);
  for (auto& s : samples) {
    s.head = Eigen::Vector2d(0.1, 0.2);
    s.T_sensor_tcp = PredictSensorTcp(kin, truth, s);
  }
  IdentificationSettings o;
  o.choice.Set(ParameterGroup::kDocking, true);
  o.choice.Set(ParameterGroup::kExtrinsics, true);
  const IdentificationResult r = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  EXPECT_EQ(r.chosen, 26);
  EXPECT_EQ(ChosenParameterCount(o.choice), 26);
  EXPECT_EQ(r.rank, 26 - 7) << "6 for docking = extrinsics, 1 for joint 1 = docking z";
  int not_identifiable = 0;
  for (const auto& p : r.parameters) {
    not_identifiable += p.identifiable ? 0 : 1;
    if (!p.identifiable) {
      EXPECT_EQ(p.standard_error, 0.0) << ParameterName(p.id);
    }
  }
  EXPECT_EQ(not_identifiable, 7);
  // Of a confounded set the earlier group stays: joint 1's offset is estimated, the
  // docking's z rotation is reported as seen through it.
  EXPECT_TRUE(Find(r, "joint_offset_1").identifiable);
  const IdentifiedParameter& rz = Find(r, "docking_rz");
  EXPECT_FALSE(rz.identifiable);
  EXPECT_NE(std::find(rz.coupled_with.begin(), rz.coupled_with.end(),
                      ParameterId{ParameterGroup::kJointOffsets, 0}),
            rz.coupled_with.end());
  EXPECT_FALSE(Find(r, "extrinsics_tx").identifiable);
  // What is identifiable still explains the data exactly.
  EXPECT_LT(r.rms_t_after, 1e-9);
  EXPECT_LT(r.rms_rot_after, 1e-9);
}

TEST(KinematicIdentification, NoisyDataGivesEstimatesWithinTheirStandardErrors) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = Truth();
  truth.errors.docking = truth.errors.extrinsics = Eigen::Isometry3d::Identity();
  const auto samples = Samples(kin, truth, 60, 0.3e-3, 0.1 * kDeg, 4);
  IdentificationSettings o;
  o.sigma_t = 0.3e-3;
  o.sigma_rot = 0.1 * kDeg;
  const IdentificationResult r = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  ASSERT_EQ(r.rank, 14);
  int within = 0;
  for (int i = 0; i < kArmDof; ++i) {
    const IdentifiedParameter& p = Find(r, "joint_offset_" + std::to_string(i + 1));
    EXPECT_GT(p.standard_error, 0.0);
    EXPECT_LT(p.standard_error, 0.1);  // deg
    within += std::abs(p.value - truth.errors.joint_offsets[i] / kDeg) <= 3 * p.standard_error;
  }
  EXPECT_GE(within, 6);
  EXPECT_LT(r.rms_t_after, 0.6e-3);
}

// A registration's error is strongly anisotropic in the TCP frame (along the hand's long
// axis several times its error across it); estimating the noise covariance from the fit and
// whitening by it (feasible GLS) finds the sigmas and estimates better than fixed sigmas.
TEST(KinematicIdentification, EstimatedNoiseFindsTheSigmasAndImprovesTheEstimates) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = Truth();
  truth.errors.docking = truth.errors.extrinsics = Eigen::Isometry3d::Identity();
  Vector6d sigma;
  sigma << 0.05e-3, 0.2e-3, 0.6e-3, 0.2 * kDeg, 0.05 * kDeg, 0.1 * kDeg;
  double error_fixed = 0.0, error_estimated = 0.0;
  for (unsigned seed = 10; seed < 15; ++seed) {
    std::vector<IdentificationSample> samples = Samples(kin, truth, 60, 0.0, 0.0, seed);
    std::mt19937 rng(100 + seed);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& s : samples) {
      Vector6d e;
      for (int k = 0; k < 6; ++k) e[k] = sigma[k] * g(rng);
      Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
      noise.translation() = e.head<3>();
      noise.linear() = RotationExp(e.tail<3>());
      s.T_sensor_tcp = s.T_sensor_tcp * noise;
    }
    IdentificationSettings o;
    o.sigma_t = 0.3e-3;
    o.sigma_rot = 0.1 * kDeg;
    const IdentificationResult fixed = IdentifyKinematics(kin, NominalStiffness(), samples, o);
    o.estimate_noise = true;
    const IdentificationResult est = IdentifyKinematics(kin, NominalStiffness(), samples, o);
    EXPECT_EQ(fixed.noise_iterations, 0);
    EXPECT_GE(est.noise_iterations, 1);
    EXPECT_TRUE(est.noise_full);  // 60 poses
    ASSERT_EQ(est.rank, 14);
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(std::sqrt(est.noise_covariance(k, k)) / sigma[k], 1.0, 0.3)
          << "axis " << k << ", seed " << seed;
    }
    int within = 0;
    for (int i = 0; i < kArmDof; ++i) {
      const double truth_deg = truth.errors.joint_offsets[i] / kDeg;
      const IdentifiedParameter& p = Find(est, "joint_offset_" + std::to_string(i + 1));
      within += std::abs(p.value - truth_deg) <= 3 * p.standard_error;
      error_estimated += std::pow(p.value - truth_deg, 2);
      error_fixed += std::pow(Find(fixed, ParameterName(p.id)).value - truth_deg, 2);
    }
    EXPECT_GE(within, 6) << "seed " << seed;
  }
  // Too few poses to estimate a covariance: the sigmas stay.
  {
    const auto few = Samples(kin, truth, 10, 0.3e-3, 0.1 * kDeg, 20);
    IdentificationSettings o;
    o.estimate_noise = true;
    const IdentificationResult r = IdentifyKinematics(kin, NominalStiffness(), few, o);
    EXPECT_EQ(r.noise_iterations, 0);
    EXPECT_FALSE(r.noise_full);
  }
  EXPECT_LT(error_estimated, 0.5 * error_fixed)
      << "RMS offset error " << std::sqrt(error_estimated / 35) << " vs "
      << std::sqrt(error_fixed / 35) << " deg";
}

// A failed registration among good ones (10 mm / 5 deg off, where the rest scatter by
// 0.05-0.6 mm / 0.05-0.2 deg) must not inflate the estimated noise or the standard errors:
// the scatter and the scale are winsorized at the 99 % point (a Huber weight alone still let
// the outlier's share grow with its size: three sigmas off by more than 35 %, the
// standard errors 1.4-1.8x the clean ones).
TEST(KinematicIdentification, AnOutlierPoseDoesNotInflateTheEstimatedNoiseAndCanBeDropped) {
  const RobotKinematics kin = TestRobot();
  KinematicParameters truth = Truth();
  truth.errors.docking = truth.errors.extrinsics = Eigen::Isometry3d::Identity();
  Vector6d sigma;
  sigma << 0.05e-3, 0.2e-3, 0.6e-3, 0.2 * kDeg, 0.05 * kDeg, 0.1 * kDeg;
  std::vector<IdentificationSample> samples = Samples(kin, truth, 60, 0.0, 0.0, 12);
  std::mt19937 rng(112);
  std::normal_distribution<double> g(0.0, 1.0);
  auto perturb = [](IdentificationSample& s, const Vector6d& e) {
    Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
    noise.translation() = e.head<3>();
    noise.linear() = RotationExp(e.tail<3>());
    s.T_sensor_tcp = s.T_sensor_tcp * noise;
  };
  for (auto& s : samples) {
    Vector6d e;
    for (int k = 0; k < 6; ++k) e[k] = sigma[k] * g(rng);
    perturb(s, e);
  }
  IdentificationSettings o;
  o.sigma_t = 0.3e-3;
  o.sigma_rot = 0.1 * kDeg;
  o.estimate_noise = true;
  const IdentificationResult clean = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  Vector6d gross;
  gross << 6e-3, -8e-3, 0.0, 5.0 * kDeg, 0.0, -1.0 * kDeg;
  perturb(samples[17], gross);
  const IdentificationResult dirty = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(std::sqrt(dirty.noise_covariance(k, k)) / sigma[k], 1.0, 0.35) << "axis " << k;
  }
  for (int i = 0; i < 6; ++i) {
    const std::string name = "joint_offset_" + std::to_string(i + 1);
    const IdentifiedParameter& c = Find(clean, name);
    const IdentifiedParameter& d = Find(dirty, name);
    EXPECT_LT(d.standard_error, 1.5 * c.standard_error) << name;
    EXPECT_NEAR(d.value, truth.errors.joint_offsets[i] / kDeg, 4 * d.standard_error) << name;
  }
  EXPECT_TRUE(dirty.outliers.empty());  // dropping is off by default
  EXPECT_GT(dirty.residual_sigmas[17], 20.0);

  // Dropping gross outliers: the failed one goes, nothing else, and the fit is the clean
  // one's (the same 59 good poses plus nothing).
  o.outlier_sigmas = 8.0;
  const IdentificationResult dropped = IdentifyKinematics(kin, NominalStiffness(), samples, o);
  EXPECT_EQ(dropped.outliers, std::vector<int>{17});
  ASSERT_EQ(dropped.residual_sigmas.size(), samples.size());
  EXPECT_GT(dropped.residual_sigmas[17], 20.0);
  const IdentificationResult none = IdentifyKinematics(
      kin, NominalStiffness(),
      [&] {
        auto clean_samples = samples;
        clean_samples.erase(clean_samples.begin() + 17);
        return clean_samples;
      }(),
      o);
  EXPECT_TRUE(none.outliers.empty());
  for (int i = 0; i < 6; ++i) {
    const std::string name = "joint_offset_" + std::to_string(i + 1);
    EXPECT_NEAR(Find(dropped, name).value, Find(none, name).value, 1e-9) << name;
  }
  o.outlier_sigmas = -1.0;
  EXPECT_THROW(IdentifyKinematics(kin, NominalStiffness(), samples, o), std::invalid_argument);
}

TEST(KinematicIdentification, InputContracts) {
  const RobotKinematics kin = TestRobot();
  const auto samples = Samples(kin, Truth(), 3, 0.0, 0.0, 5);
  EXPECT_THROW(IdentifyKinematics(kin, NominalStiffness(), {}), std::invalid_argument);
  IdentificationSettings none;
  none.choice = IdentificationChoice::None();
  EXPECT_THROW(IdentifyKinematics(kin, NominalStiffness(), samples, none), std::invalid_argument);
  IdentificationSettings many;
  many.choice.Set(ParameterGroup::kLinkLengths, true);  // 28 parameters, 18 residuals
  EXPECT_THROW(IdentifyKinematics(kin, NominalStiffness(), samples, many), std::invalid_argument);
  EXPECT_THROW(IdentifyKinematics(kin, -NominalStiffness(), samples), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
