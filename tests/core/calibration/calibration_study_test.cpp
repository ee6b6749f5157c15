#include "core/calibration/calibration_study.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/calibration/measurement_checks.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Study, EvenlySpacedAngles) {
  const auto a = EvenlySpacedAngles(-45 * kDeg, 135 * kDeg, 9);
  ASSERT_EQ(a.size(), 9u);
  EXPECT_DOUBLE_EQ(a.front(), -45 * kDeg);
  EXPECT_DOUBLE_EQ(a.back(), 135 * kDeg);
  EXPECT_NEAR(a[1] - a[0], 22.5 * kDeg, 1e-15);
  EXPECT_EQ(EvenlySpacedAngles(0.3, 1.0, 1).size(), 1u);
  EXPECT_THROW(EvenlySpacedAngles(0.0, 1.0, 0), std::invalid_argument);
}

TEST(Study, SimulatedGridFollowsTheModelAndTheNoise) {
  const SphereJointTruth truth;
  const auto z = EvenlySpacedAngles(-45 * kDeg, 135 * kDeg, 9);
  const auto x = EvenlySpacedAngles(-45 * kDeg, 80 * kDeg, 7);
  std::mt19937 rng(1);
  const SphereJointGrid exact =
      SimulateSphereJointGrid(truth, z, x, InnerAxis::kX, TrackerNoise{0.0, 0.0}, rng);
  ASSERT_EQ(exact.T_art_target.size(), 63u);
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 7; ++j) {
      Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();
      Q.linear() = (Eigen::AngleAxisd(z[i], Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(x[j], Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
      const Eigen::Isometry3d T = truth.T_art_joint * Q * truth.T_joint_target;
      EXPECT_LT((exact.T_art_target[i * 7 + j].matrix() - T.matrix()).norm(), 1e-14);
    }
  }
  // Noise: per-axis sigma_t on positions, sigma_r per axis on the rotation vector.
  const TrackerNoise noise{0.0025, 2 * kDeg};
  double sum_t = 0.0, sum_r = 0.0;
  int count = 0;
  for (int rep = 0; rep < 40; ++rep) {
    const SphereJointGrid g = SimulateSphereJointGrid(truth, z, x, InnerAxis::kX, noise, rng);
    for (std::size_t k = 0; k < g.T_art_target.size(); ++k) {
      sum_t +=
          (g.T_art_target[k].translation() - exact.T_art_target[k].translation()).squaredNorm();
      const double a =
          RotationAngle(exact.T_art_target[k].linear().transpose() * g.T_art_target[k].linear());
      sum_r += a * a;
      ++count;
    }
  }
  EXPECT_NEAR(std::sqrt(sum_t / (3 * count)), noise.sigma_t, 0.05 * noise.sigma_t);
  EXPECT_NEAR(std::sqrt(sum_r / (3 * count)), noise.sigma_r, 0.05 * noise.sigma_r);
}

TEST(Study, CorCellWithoutNoiseIsExactAndWithNoiseDeterministic) {
  CorStudySettings s;
  s.noise = TrackerNoise{0.0, 0.0};
  s.num_trials = 5;
  for (CorMethod m : {CorMethod::kHotSpotSvd, CorMethod::kHotSpotLeastSquares,
                      CorMethod::kSphereFitEigen, CorMethod::kSphereFitCobyla}) {
    s.estimator.method = m;
    const CorStudyResult r = RunCorStudy(s);
    EXPECT_EQ(r.cor_error.count, 5) << CorMethodName(m);
    EXPECT_LT(r.cor_error.max, 1e-9) << CorMethodName(m);
  }
  s.noise = TrackerNoise{};
  s.num_trials = 20;
  s.estimator.method = CorMethod::kSphereFitCobyla;
  const CorStudyResult a = RunCorStudy(s);
  const CorStudyResult b = RunCorStudy(s);
  EXPECT_EQ(a.errors, b.errors);  // same seed, same result, bit for bit
  s.seed = 2;
  EXPECT_NE(RunCorStudy(s).errors, a.errors);
}

TEST(Study, CorErrorTrendsAsTheThesisDescribes) {
  CorStudySettings s;
  s.num_trials = 60;
  auto mean = [&](CorMethod m, int nz, int nx, double st, double sr) {
    s.estimator.method = m;
    s.num_z = nz;
    s.num_inner = nx;
    s.noise = TrackerNoise{st, sr};
    return RunCorStudy(s).cor_error.mean;
  };
  // More measurements, smaller error; more noise, larger error.
  EXPECT_LT(mean(CorMethod::kSphereFitEigen, 9, 7, 0.0025, 0.0),
            0.7 * mean(CorMethod::kSphereFitEigen, 3, 3, 0.0025, 0.0));
  EXPECT_GT(mean(CorMethod::kSphereFitEigen, 4, 4, 0.005, 0.0),
            2.0 * mean(CorMethod::kSphereFitEigen, 4, 4, 0.001, 0.0));
  // SFE uses positions only: rotational noise leaves it unchanged (the same position draws);
  // the hot spot grows with it.
  EXPECT_DOUBLE_EQ(mean(CorMethod::kSphereFitEigen, 4, 4, 0.0025, 5 * kDeg),
                   mean(CorMethod::kSphereFitEigen, 4, 4, 0.0025, 0.0));
  EXPECT_GT(mean(CorMethod::kHotSpotSvd, 4, 4, 0.0025, 5 * kDeg),
            1.3 * mean(CorMethod::kHotSpotSvd, 4, 4, 0.0025, 0.0));
}

TEST(Study, SfeReachesTheCramerRaoBound) {
  // Independent oracle for the study's noise model: with per-axis Gaussian noise sigma, only the
  // radial component enters a sphere fit; the Fisher information of (m, r) for residuals
  // |v_k - m| - r is sum g_k g_k^T / sigma^2, g_k = -(unit (v_k - m), 1). An efficient
  // estimator's rms CoR error is sqrt(trace of the m block of its inverse).
  CorStudySettings s;
  s.num_z = 6;
  s.num_inner = 6;
  s.noise = TrackerNoise{0.0025, 0.0};
  s.num_trials = 300;
  std::mt19937 rng(1);
  const SphereJointGrid g =
      SimulateSphereJointGrid(s.truth, EvenlySpacedAngles(s.range.z_min, s.range.z_max, 6),
                              EvenlySpacedAngles(s.range.inner_min, s.range.inner_max, 6),
                              InnerAxis::kX, TrackerNoise{0.0, 0.0}, rng);
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  for (const auto& p : Positions(g.T_art_target)) {
    Eigen::Vector4d gk;
    gk << -(p - s.truth.T_art_joint.translation()).normalized(), -1.0;
    J += gk * gk.transpose() / (s.noise.sigma_t * s.noise.sigma_t);
  }
  const double crlb = std::sqrt(J.inverse().topLeftCorner<3, 3>().trace());
  const CorStudyResult r = RunCorStudy(s);
  EXPECT_GT(r.cor_error.rms, 0.85 * crlb);  // no estimator beats the bound (up to sampling)
  EXPECT_LT(r.cor_error.rms, 1.15 * crlb);  // SFE is (nearly) efficient
}

TEST(Study, AxisCellExactAndNoisy) {
  AxisStudySettings s;
  s.num_trials = 5;
  s.noise = TrackerNoise{0.0, 0.0};
  for (StudyAxis axis : {StudyAxis::kZ, StudyAxis::kInner}) {
    s.axis = axis;
    const AxisStudyResult r = RunAxisStudy(s);
    EXPECT_LT(r.angle_error.max, 1e-9);
    EXPECT_EQ(r.counts.num_failed, 0);
  }
  s.num_trials = 40;
  s.axis = StudyAxis::kZ;
  s.noise = TrackerNoise{0.001, 0.0};
  const double low = RunAxisStudy(s).angle_error.mean;
  s.noise = TrackerNoise{0.005, 0.0};
  const double high = RunAxisStudy(s).angle_error.mean;
  EXPECT_GT(high, 2.0 * low);
  s.num_measurements = 6;
  const double few = RunAxisStudy(s).angle_error.mean;
  EXPECT_GT(few, high);
}

TEST(Study, FrameCellExactAndDeterministic) {
  FrameStudySettings s;
  s.num_trials = 3;
  s.noise = TrackerNoise{0.0, 0.0};
  const FrameStudyResult exact = RunFrameStudy(s);
  EXPECT_LT(exact.translation.max, 1e-9);
  EXPECT_LT(exact.rotation.max, 1e-9);
  EXPECT_LT(exact.mounting_translation.max, 1e-9);
  EXPECT_LT(exact.mounting_rotation.max, 1e-9);
  EXPECT_LT(exact.aor_inner.max, 1e-9);
  s.noise = TrackerNoise{};
  s.num_trials = 10;
  const FrameStudyResult a = RunFrameStudy(s);
  const FrameStudyResult b = RunFrameStudy(s);
  EXPECT_EQ(a.rotation.mean, b.rotation.mean);
  EXPECT_EQ(a.mounting_translation.max, b.mounting_translation.max);
  EXPECT_EQ(a.counts.num_failed, 0);
  EXPECT_GT(a.rotation.mean, 0.0);
  EXPECT_LE(a.rotation.bias, a.rotation.mean + 1e-15);
}

TEST(Study, BadSettingsThrow) {
  CorStudySettings cor;
  cor.num_trials = 0;
  EXPECT_THROW(RunCorStudy(cor), std::invalid_argument);
  cor = CorStudySettings{};
  cor.noise.sigma_t = -1.0;
  EXPECT_THROW(RunCorStudy(cor), std::invalid_argument);
  cor = CorStudySettings{};
  cor.num_z = 9;
  cor.num_inner = 1;  // a hinge pattern: coplanar, rejected before any trial
  EXPECT_THROW(RunCorStudy(cor), std::invalid_argument);
  AxisStudySettings axis;
  axis.num_measurements = 2;
  EXPECT_THROW(RunAxisStudy(axis), std::invalid_argument);
  FrameStudySettings frame;
  frame.num_inner = 2;
  EXPECT_THROW(RunFrameStudy(frame), std::invalid_argument);
  frame = FrameStudySettings{};
  frame.range.z_max = frame.range.z_min;
  EXPECT_THROW(RunFrameStudy(frame), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
