#include "core/calibration/axis_of_rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/math/draws.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kCor(1.1, 0.2, 0.9);
const Eigen::Vector3d kAxis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
const Eigen::Vector3d kOffset(0.06, 0.08, 0.05);  // target relative to the CoR at angle 0

// Target positions turned by angles (in the given order) about kAxis through kCor.
std::vector<Eigen::Vector3d> Circle(double first, double last, int count) {
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < count; ++k) {
    const double a = first + (last - first) * k / (count - 1);
    p.push_back(kCor + Eigen::AngleAxisd(a, kAxis) * kOffset);
  }
  return p;
}

std::vector<Eigen::Vector3d> AddNoise(std::vector<Eigen::Vector3d> p, double sigma,
                                      std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& v : p) v += DrawVector3([&] { return double(n(rng)); });
  return p;
}

double AngleTo(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double MeanAngleError(int count, double sigma, int trials = 40) {
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::mt19937 rng(300 + t);
    AxisFitSettings s;
    s.seed = 11 + t;
    sum += AngleTo(
        FitAxisOfRotation(AddNoise(Circle(-45 * kDeg, 135 * kDeg, count), sigma, rng), kCor, s)
            .axis,
        kAxis);
  }
  return sum / trials;
}

TEST(AxisOfRotation, ExactCircleRecoversAxisCentreAndRadius) {
  const auto p = Circle(-45 * kDeg, 135 * kDeg, 19);
  const AxisFitResult r = FitAxisOfRotation(p, kCor);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(AngleTo(r.axis, kAxis), 1e-9);
  const double tau = kOffset.dot(kAxis);  // the circle's plane is off the CoR
  EXPECT_NEAR(r.tau, tau, 1e-9);
  EXPECT_LT((r.p_art_circle_centre - (kCor + tau * kAxis)).norm(), 1e-9);
  EXPECT_NEAR(r.radius, (kOffset - tau * kAxis).norm(), 1e-9);
  EXPECT_NEAR(r.swept_angle, 180 * kDeg, 1e-9);
  EXPECT_LT(r.planar_rms, 1e-9);
  EXPECT_LT(r.radial_rms, 1e-9);
  EXPECT_EQ(r.num_inliers, 10);
  ASSERT_EQ(r.start_axes.size(), 10u);
  for (double a : r.start_angles) EXPECT_LT(a, 1e-8);
}

TEST(AxisOfRotation, ThreePointsSuffice) {
  const AxisFitResult r = FitAxisOfRotation(Circle(0.0, 60 * kDeg, 3), kCor);
  EXPECT_LT(AngleTo(r.axis, kAxis), 1e-9);
}

TEST(AxisOfRotation, SignFollowsTheCommandedDirection) {
  auto p = Circle(-45 * kDeg, 135 * kDeg, 10);
  EXPECT_LT(AngleTo(FitAxisOfRotation(p, kCor).axis, kAxis), 1e-9);
  std::reverse(p.begin(), p.end());
  const AxisFitResult r = FitAxisOfRotation(p, kCor);
  EXPECT_LT(AngleTo(r.axis, -kAxis), 1e-9);
  EXPECT_GT(r.swept_angle, 0.0);
}

TEST(AxisOfRotation, AgreesWithThePlaneNormalOracleOnExactData) {
  // Independent oracle: on exact data the axis is the normal of the points' plane, the
  // eigenvector of the smallest eigenvalue of their scatter.
  const auto p = Circle(10 * kDeg, 100 * kDeg, 6);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : p) c += v;
  c /= p.size();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& v : p) S += (v - c) * (v - c).transpose();
  const Eigen::Vector3d normal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(0);
  const Eigen::Vector3d axis = FitAxisOfRotation(p, kCor).axis;
  EXPECT_LT(std::min(AngleTo(axis, normal), AngleTo(axis, -normal)), 1e-9);
}

TEST(AxisOfRotation, ErrorShrinksWithMeasurementsAndGrowsWithNoise) {
  const double e6 = MeanAngleError(6, 0.0025);
  const double e19 = MeanAngleError(19, 0.0025);
  const double e60 = MeanAngleError(60, 0.0025);
  EXPECT_LT(e19, 0.8 * e6);
  EXPECT_LT(e60, 0.8 * e19);
  EXPECT_GT(MeanAngleError(10, 0.005), 2.0 * MeanAngleError(10, 0.001));
}

TEST(AxisOfRotation, SameSeedSameResult) {
  std::mt19937 rng(4);
  const auto p = AddNoise(Circle(-45 * kDeg, 80 * kDeg, 10), 0.0025, rng);
  AxisFitSettings s;
  s.seed = 99;
  const AxisFitResult a = FitAxisOfRotation(p, kCor, s);
  const AxisFitResult b = FitAxisOfRotation(p, kCor, s);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.iterations, b.iterations);
  s.seed = 100;
  const AxisFitResult c = FitAxisOfRotation(p, kCor, s);
  EXPECT_NE(a.iterations, c.iterations);
  EXPECT_LT(AngleTo(a.axis, c.axis), 1e-6);  // the same minimum from other starts
}

TEST(AxisOfRotation, DegenerateInputThrows) {
  const auto p = Circle(-45 * kDeg, 135 * kDeg, 10);
  EXPECT_THROW(FitAxisOfRotation({p[0], p[5]}, kCor), std::invalid_argument);  // < 3
  auto nan = p;
  nan[3].z() = std::nan("");
  EXPECT_THROW(FitAxisOfRotation(nan, kCor), std::invalid_argument);
  EXPECT_THROW(FitAxisOfRotation(p, Eigen::Vector3d(0, std::nan(""), 0)), std::invalid_argument);
  EXPECT_THROW(FitAxisOfRotation(std::vector<Eigen::Vector3d>(6, p[0]), kCor),
               std::invalid_argument);
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 6; ++k) line.push_back(kCor + Eigen::Vector3d(0.1, 0.01 * k, 0.0));
  try {
    FitAxisOfRotation(line, kCor);
    ADD_FAILURE() << "collinear points accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
  // Small range of motion: a 5 deg arc is rejected, 20 deg accepted.
  EXPECT_THROW(FitAxisOfRotation(Circle(0.0, 5 * kDeg, 6), kCor), std::invalid_argument);
  EXPECT_NO_THROW(FitAxisOfRotation(Circle(0.0, 20 * kDeg, 6), kCor));
  AxisFitSettings bad;
  bad.num_starts = 0;
  EXPECT_THROW(FitAxisOfRotation(p, kCor, bad), std::invalid_argument);
}

TEST(AxisOfRotation, DirectionHelpers) {
  EXPECT_LT((RotateAbout(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), M_PI / 2) -
             Eigen::Vector3d::UnitY())
                .norm(),
            1e-15);
  EXPECT_LT((AverageDirections({Eigen::Vector3d(1, 0.1, 0), Eigen::Vector3d(1, -0.1, 0)}) -
             Eigen::Vector3d::UnitX())
                .norm(),
            1e-15);
  EXPECT_THROW(AverageDirections({}), std::invalid_argument);
  EXPECT_THROW(AverageDirections({Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX()}),
               std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
