#include "core/calibration/center_of_rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/math/draws.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Known truth: the joint frame in the tracker frame and the target in the joint frame.
const Eigen::Isometry3d kTArtJoint = PoseFromXyzRpy({0.9, -0.3, 1.4}, {0.2, 0.4, -1.1});
const Eigen::Isometry3d kTJointTarget = PoseFromXyzRpy({0.05, 0.09, -0.03}, {-0.6, 0.3, 0.8});

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }

// Target poses T_art_joint [Q, 0] T_joint_target for joint rotations Q, built here
// independently of the library's simulator.
std::vector<Eigen::Isometry3d> Poses(const std::vector<Eigen::Matrix3d>& Q,
                                     const Eigen::Isometry3d& T_joint_target = kTJointTarget) {
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& R : Q) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    poses.push_back(kTArtJoint * T * T_joint_target);
  }
  return poses;
}

std::vector<Eigen::Matrix3d> Grid(int nz, int nx, double z0, double z1, double x0, double x1) {
  std::vector<Eigen::Matrix3d> Q;
  for (int i = 0; i < nz; ++i) {
    for (int j = 0; j < nx; ++j) {
      Q.push_back(Rz(z0 + (z1 - z0) * i / std::max(1, nz - 1)) *
                  Rx(x0 + (x1 - x0) * j / std::max(1, nx - 1)));
    }
  }
  return Q;
}

std::vector<Eigen::Isometry3d> AddNoise(std::vector<Eigen::Isometry3d> poses, double sigma_t,
                                        double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& T : poses) {
    T.translation() += sigma_t * DrawVector3([&] { return double(n(rng)); });
    T.linear() = T.linear() * RotationExp(sigma_r * DrawVector3([&] { return double(n(rng)); }));
  }
  return poses;
}

// Mean CoR error of the hot spot over seeded noisy trials.
double MeanHotSpotError(int nz, int nx, double sigma_t, double sigma_r, int trials = 60) {
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::mt19937 rng(1000 + t);
    const auto poses = AddNoise(Poses(Grid(nz, nx, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg)),
                                sigma_t, sigma_r, rng);
    sum += (EstimateCenterHotSpot(poses).p_art_cor - kTArtJoint.translation()).norm();
  }
  return sum / trials;
}

TEST(HotSpot, ExactDataRecoversCorInBothFrames) {
  const auto poses = Poses(Grid(3, 3, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg));
  const Eigen::Vector3d p_target_cor = kTJointTarget.inverse().translation();
  for (HotSpotSolver solver : {HotSpotSolver::kSvdPseudoInverse, HotSpotSolver::kLeastSquares}) {
    HotSpotSettings s;
    s.solver = solver;
    const HotSpotResult r = EstimateCenterHotSpot(poses, s);
    EXPECT_LT((r.p_art_cor - kTArtJoint.translation()).norm(), 1e-12);
    EXPECT_LT((r.p_target_cor - p_target_cor).norm(), 1e-12);
    EXPECT_LT(r.rmse, 1e-12);
    EXPECT_EQ(r.rank, 6);
    EXPECT_EQ(r.num_measurements, 9);
    EXPECT_LT(r.condition_number, 10.0);
  }
}

TEST(HotSpot, ThreePosesAboutTwoAxesSuffice) {
  const auto poses = Poses({Eigen::Matrix3d::Identity(), Rz(0.5), Rx(0.5)});
  const HotSpotResult r = EstimateCenterHotSpot(poses);
  EXPECT_LT((r.p_art_cor - kTArtJoint.translation()).norm(), 1e-12);
}

TEST(HotSpot, HseAndHsaAgreeOnNoisyData) {
  std::mt19937 rng(5);
  const auto poses = AddNoise(Poses(Grid(4, 4, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg)),
                              0.0025, 2 * kDeg, rng);
  HotSpotSettings hse, hsa;
  hse.solver = HotSpotSolver::kSvdPseudoInverse;
  hsa.solver = HotSpotSolver::kLeastSquares;
  const HotSpotResult a = EstimateCenterHotSpot(poses, hse);
  const HotSpotResult b = EstimateCenterHotSpot(poses, hsa);
  EXPECT_LT((a.p_art_cor - b.p_art_cor).norm(), 1e-12);
  EXPECT_LT((a.p_target_cor - b.p_target_cor).norm(), 1e-12);
  EXPECT_GT(a.rmse, 1e-4);  // the noise shows in the residual
}

TEST(HotSpot, PositionsOnOneGreatCircleAreFineWhenRotationsSpanTwoAxes) {
  // The target sits on the joint's x axis: rotations about x do not move it, so all positions
  // lie on the great circle about z, yet the orientations determine the CoR.
  const Eigen::Isometry3d T_joint_target = PoseFromXyzRpy({0.1, 0.0, 0.0}, {0.3, -0.2, 0.1});
  const auto poses =
      Poses(Grid(4, 4, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg), T_joint_target);
  const HotSpotResult r = EstimateCenterHotSpot(poses);
  EXPECT_LT((r.p_art_cor - kTArtJoint.translation()).norm(), 1e-12);
  // The sphere fit, which sees positions only, cannot: the centre is free along the normal.
  std::vector<Eigen::Vector3d> positions;
  for (const auto& T : poses) positions.push_back(T.translation());
  EXPECT_THROW(FitSphere(positions), std::invalid_argument);
}

TEST(HotSpot, ErrorShrinksWithMeasurementsAndGrowsWithNoise) {
  const double e9 = MeanHotSpotError(3, 3, 0.0025, 2 * kDeg);
  const double e63 = MeanHotSpotError(9, 7, 0.0025, 2 * kDeg);
  EXPECT_LT(e63, 0.7 * e9);
  // Rotational noise enters the hot spot (6-DOF) ...
  EXPECT_GT(MeanHotSpotError(4, 4, 0.0025, 5 * kDeg), 1.3 * MeanHotSpotError(4, 4, 0.0025, 0.0));
  // ... and so does translational noise.
  EXPECT_GT(MeanHotSpotError(4, 4, 0.005, 1 * kDeg), 1.5 * MeanHotSpotError(4, 4, 0.001, 1 * kDeg));
}

TEST(HotSpot, ConditionNumberMatchesTheDocumentedRangeOfMotionRule) {
  // kappa ~= 2 / theta_perp for a small +/-a motion about x and z (theta_perp = rms angle
  // about the weaker axes).
  for (double a : {1.0 * kDeg, 3.0 * kDeg}) {
    const auto poses = Poses(Grid(3, 3, -a, a, -a, a));
    HotSpotSettings s;
    s.max_condition_number = 1e6;
    const HotSpotResult r = EstimateCenterHotSpot(poses, s);
    // 3 x 3 grid of {-a, 0, a}: rms of each angle is a sqrt(2/3).
    const double theta_perp = a * std::sqrt(2.0 / 3.0);
    EXPECT_NEAR(r.condition_number * theta_perp / 2.0, 1.0, 0.1) << a;
  }
}

TEST(HotSpot, DegenerateInputThrows) {
  const auto grid = Poses(Grid(3, 3, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg));
  // Too few poses.
  EXPECT_THROW(EstimateCenterHotSpot({grid[0], grid[4]}), std::invalid_argument);
  try {
    EstimateCenterHotSpot({grid[0], grid[4]});
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos) << e.what();
  }
  // NaN.
  auto nan = grid;
  nan[2].translation().x() = std::nan("");
  EXPECT_THROW(EstimateCenterHotSpot(nan), std::invalid_argument);
  // Not a rotation.
  auto skew = grid;
  skew[1].linear()(0, 1) += 0.1;
  EXPECT_THROW(EstimateCenterHotSpot(skew), std::invalid_argument);
  // All identical: rank 3.
  const std::vector<Eigen::Isometry3d> same(5, grid[3]);
  try {
    EstimateCenterHotSpot(same);
    ADD_FAILURE() << "identical poses accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rank 3"), std::string::npos) << e.what();
  }
  // Rotation about a single axis (a hinge): rank 5.
  try {
    EstimateCenterHotSpot(Poses(Grid(9, 1, -45 * kDeg, 135 * kDeg, 0.0, 0.0)));
    ADD_FAILURE() << "hinge motion accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rank 5"), std::string::npos) << e.what();
  }
  // Small range of motion: +/-1 deg about the second axis.
  try {
    EstimateCenterHotSpot(Poses(Grid(3, 3, -45 * kDeg, 135 * kDeg, -1 * kDeg, 1 * kDeg)));
    ADD_FAILURE() << "small range of motion accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("condition number"), std::string::npos) << e.what();
  }
  // ... while +/-10 deg passes.
  EXPECT_NO_THROW(
      EstimateCenterHotSpot(Poses(Grid(3, 3, -45 * kDeg, 135 * kDeg, -10 * kDeg, 10 * kDeg))));
  // Bad settings.
  HotSpotSettings bad;
  bad.max_condition_number = 0.5;
  EXPECT_THROW(EstimateCenterHotSpot(grid, bad), std::invalid_argument);
}

TEST(CenterOfRotation, EveryMethodRecoversExactData) {
  const auto poses = Poses(Grid(3, 3, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg));
  for (CorMethod method : {CorMethod::kHotSpotSvd, CorMethod::kHotSpotLeastSquares,
                           CorMethod::kSphereFitEigen, CorMethod::kSphereFitCobyla}) {
    CenterOfRotationSettings s;
    s.method = method;
    const CenterOfRotationResult r = EstimateCenterOfRotation(poses, s);
    EXPECT_EQ(r.method, method);
    EXPECT_TRUE(r.converged) << CorMethodName(method);
    EXPECT_LT((r.p_art_cor - kTArtJoint.translation()).norm(), 1e-9) << CorMethodName(method);
  }
  EXPECT_STREQ(CorMethodName(CorMethod::kSphereFitCobyla), "SFA");
}

}  // namespace
}  // namespace twinbench
