#include "core/math/pose.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/math/draws.hpp"

namespace twinbench {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double z = n(rng), y = n(rng), x = n(rng), w = n(rng);  // gcc's order of the arguments
  Eigen::Quaterniond q(w, x, y, z);
  return q.normalized().toRotationMatrix();
}

TEST(PoseError, KnownTranslationAndRotation) {
  const Eigen::Isometry3d T_fk = PoseFromXyzRpy({0.3, -0.1, 0.5}, {0.2, -0.4, 1.0});
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.translation() = Eigen::Vector3d(0.003, -0.004, 0.0);  // 5 mm
  delta.linear() =
      Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 2).normalized()).toRotationMatrix();
  // T_fk = T_est * dT  =>  T_est = T_fk * dT^-1.
  const Eigen::Isometry3d T_est = T_fk * delta.inverse();
  const PoseError e = ComputePoseError(T_est, T_fk);
  EXPECT_NEAR(e.e_t, 0.005, 1e-12);
  EXPECT_NEAR(e.e_theta, 0.01, 1e-12);
  EXPECT_NEAR(e.axis.dot(Eigen::Vector3d(1, 2, 2).normalized()), 1.0, 1e-9);
}

TEST(PoseError, IdenticalPosesGiveZero) {
  const Eigen::Isometry3d T = PoseFromXyzRpy({1, 2, 3}, {0.1, 0.2, 0.3});
  const PoseError e = ComputePoseError(T, T);
  EXPECT_LT(e.e_t, 1e-15);
  EXPECT_LT(e.e_theta, 1e-7);
}

TEST(RotationAngle, AccurateNearZeroAndPi) {
  for (double angle : {1e-9, 1e-5, 0.3, 3.0, M_PI - 1e-6}) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    EXPECT_NEAR(RotationAngle(R), angle, 1e-12 + 1e-9 * angle) << angle;
  }
}

TEST(RotationExpLog, RoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d w = DrawVector3([&] { return double(u(rng)); });
    EXPECT_LT((RotationLog(RotationExp(w)) - w).norm(), 1e-12);
  }
}

TEST(AverageRotations, SymmetricPerturbationsAverageToCentre) {
  // Rotations +/- a about three axes around a centre average exactly to the centre.
  std::mt19937 rng(11);
  const Eigen::Matrix3d centre = RandomRotation(rng);
  std::vector<Eigen::Matrix3d> set;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      set.push_back(centre * RotationExp(sign * 0.2 * Eigen::Vector3d::Unit(axis)));
    }
  }
  EXPECT_LT((AverageRotations(set) - centre).norm(), 1e-12);
}

TEST(AverageRotations, MatchesChordalMinimiserOnRandomCloud) {
  // The SVD projection minimises sum ||R_i - R||_F^2 (Eq. 4.14): no nearby rotation is better.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.1);
  const Eigen::Matrix3d centre = RandomRotation(rng);
  std::vector<Eigen::Matrix3d> set;
  for (int i = 0; i < 20; ++i) set.push_back(centre * RotationExp({n(rng), n(rng), n(rng)}));
  const Eigen::Matrix3d mean = AverageRotations(set);
  auto cost = [&](const Eigen::Matrix3d& R) {
    double c = 0;
    for (const auto& Ri : set) c += (Ri - R).squaredNorm();
    return c;
  };
  EXPECT_NEAR(mean.determinant(), 1.0, 1e-12);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Matrix3d probe = mean * RotationExp({n(rng) * 0.01, n(rng) * 0.01, n(rng) * 0.01});
    EXPECT_GE(cost(probe), cost(mean));
  }
}

TEST(AverageRotations, InputContracts) {
  EXPECT_THROW(AverageRotations({}), std::invalid_argument);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ProjectToSO3(bad), std::invalid_argument);
}

TEST(Rpy, RoundTrip) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d rpy = DrawVector3([&] { return double(u(rng)); });
    const Eigen::Isometry3d T = PoseFromXyzRpy(Eigen::Vector3d::Zero(), rpy);
    EXPECT_LT((RpyFromRotation(T.linear()) - rpy).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace twinbench
