#include "core/calibration/sphere_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/math/draws.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kCentre(0.8, -0.35, 1.25);
const Eigen::Matrix3d kR0 =
    (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())).toRotationMatrix();
const Eigen::Vector3d kOffset(0.04, 0.10, -0.02);  // target in the joint frame, |o| = 0.110 m

// Target positions m + R0 Rz(z) Rx(x) o over a grid of joint angles (a spherical cap).
std::vector<Eigen::Vector3d> Cap(int nz, int nx, double z0, double z1, double x0, double x1,
                                 const Eigen::Vector3d& centre = kCentre) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < nz; ++i) {
    for (int j = 0; j < nx; ++j) {
      const double z = z0 + (z1 - z0) * i / std::max(1, nz - 1);
      const double x = x0 + (x1 - x0) * j / std::max(1, nx - 1);
      p.push_back(centre + kR0 * Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(x, Eigen::Vector3d::UnitX()) * kOffset);
    }
  }
  return p;
}

std::vector<Eigen::Vector3d> HandCap(int nz, int nx) {
  return Cap(nz, nx, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg);
}

std::vector<Eigen::Vector3d> AddNoise(std::vector<Eigen::Vector3d> p, double sigma,
                                      std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& v : p) v += DrawVector3([&] { return double(n(rng)); });
  return p;
}

double MeanError(int nz, int nx, double sigma, SphereFitSolver solver, int trials = 60) {
  SphereFitSettings s;
  s.solver = solver;
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::mt19937 rng(200 + t);
    s.seed = 7 + t;
    sum += (FitSphere(AddNoise(HandCap(nz, nx), sigma, rng), s).p_art_cor - kCentre).norm();
  }
  return sum / trials;
}

// Pratt's cost u^T S u / n and constraint b^2 + c^2 + d^2 - 4ae of a sphere (m, r), both in the
// fit's normalised coordinates (centroid, rms scale) -- an independent re-derivation.
struct PrattCost {
  double cost, constraint;
};
PrattCost EvaluatePratt(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& m, double r,
                        double a) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : p) c += v;
  c /= p.size();
  double s2 = 0.0;
  for (const auto& v : p) s2 += (v - c).squaredNorm();
  const double s = std::sqrt(s2 / p.size());
  const Eigen::Vector3d mn = (m - c) / s;
  const double rn = r / s;
  // a(|q|^2 - 2 m.q + |m|^2 - r^2) = 0  =>  u = a (1, -2m, |m|^2 - r^2).
  const Eigen::Vector3d bcd = -2.0 * a * mn;
  const double e = a * (mn.squaredNorm() - rn * rn);
  double cost = 0.0;
  for (const auto& v : p) {
    const Eigen::Vector3d q = (v - c) / s;
    const double d = a * q.squaredNorm() + bcd.dot(q) + e;
    cost += d * d;
  }
  return {cost / p.size(), bcd.squaredNorm() - 4.0 * a * e};
}

TEST(SphereFit, ExactCapRecoversCentreAndRadius) {
  for (SphereFitSolver solver : {SphereFitSolver::kGeneralizedEigen, SphereFitSolver::kCobyla}) {
    SphereFitSettings s;
    s.solver = solver;
    const SphereFitResult r = FitSphere(HandCap(3, 3), s);
    EXPECT_TRUE(r.converged);
    EXPECT_LT((r.p_art_cor - kCentre).norm(), 1e-9) << static_cast<int>(solver);
    EXPECT_NEAR(r.radius, kOffset.norm(), 1e-9);
    EXPECT_LT(r.rmse, 1e-9);
    EXPECT_EQ(r.num_measurements, 9);
    EXPECT_GT(r.thickness_ratio, 0.1);
  }
}

TEST(SphereFit, FourNonCoplanarPointsDefineTheSphere) {
  const std::vector<Eigen::Vector3d> p = {
      kCentre + Eigen::Vector3d(0.1, 0, 0), kCentre + Eigen::Vector3d(0, 0.1, 0),
      kCentre + Eigen::Vector3d(0, 0, 0.1), kCentre + Eigen::Vector3d(-0.06, -0.08, 0)};
  const SphereFitResult r = FitSphere(p);
  EXPECT_LT((r.p_art_cor - kCentre).norm(), 1e-12);
  EXPECT_NEAR(r.radius, 0.1, 1e-12);
}

TEST(SphereFit, FarFromTheTrackerOriginStaysExact) {
  // Centring and scaling inside the fit: a 1 km offset costs no accuracy.
  const Eigen::Vector3d far(1000.0, -2000.0, 500.0);
  const auto p = Cap(3, 3, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg, far);
  EXPECT_LT((FitSphere(p).p_art_cor - far).norm(), 1e-9);
}

TEST(SphereFit, SfeIsTheConstrainedMinimumOfPrattsCost) {
  std::mt19937 rng(3);
  const auto p = AddNoise(HandCap(4, 4), 0.0025, rng);
  const SphereFitResult sfe = FitSphere(p);
  // a from Pratt's constraint for this sphere: 4 a^2 r^2 = 1 (the thesis's Eq. 5.15 drops the 4).
  double s2 = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : p) c += v;
  c /= p.size();
  for (const auto& v : p) s2 += (v - c).squaredNorm();
  const double a = 1.0 / (2.0 * sfe.radius / std::sqrt(s2 / p.size()));
  const PrattCost best = EvaluatePratt(p, sfe.p_art_cor, sfe.radius, a);
  EXPECT_NEAR(best.constraint, 1.0, 1e-9);
  EXPECT_NEAR(best.cost, sfe.algebraic_cost, 1e-12);
  // No feasible sphere nearby (brute force over perturbed centres and radii) costs less.
  std::normal_distribution<double> n(0.0, 0.002);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d m = sfe.p_art_cor + DrawVector3([&] { return double(n(rng)); });
    const double r = sfe.radius + n(rng);
    const double ak = 1.0 / (2.0 * r / std::sqrt(s2 / p.size()));
    EXPECT_GE(EvaluatePratt(p, m, r, ak).cost, sfe.algebraic_cost - 1e-15);
  }
  // SFA reaches the same minimum.
  SphereFitSettings s;
  s.solver = SphereFitSolver::kCobyla;
  const SphereFitResult sfa = FitSphere(p, s);
  EXPECT_LT((sfa.p_art_cor - sfe.p_art_cor).norm(), 1e-7);
  EXPECT_GE(sfa.algebraic_cost, sfe.algebraic_cost - 1e-15);
}

TEST(SphereFit, ErrorShrinksWithMeasurementsAndGrowsWithNoise) {
  for (SphereFitSolver solver : {SphereFitSolver::kGeneralizedEigen, SphereFitSolver::kCobyla}) {
    const double e9 = MeanError(3, 3, 0.0025, solver);
    const double e63 = MeanError(9, 7, 0.0025, solver);
    EXPECT_LT(e63, 0.7 * e9) << static_cast<int>(solver);
    EXPECT_GT(MeanError(4, 4, 0.005, solver), 2.0 * MeanError(4, 4, 0.001, solver));
  }
}

TEST(SphereFit, CobylaIsDeterministicPerSeed) {
  std::mt19937 rng(9);
  const auto p = AddNoise(HandCap(4, 4), 0.0025, rng);
  SphereFitSettings s;
  s.solver = SphereFitSolver::kCobyla;
  s.seed = 42;
  const SphereFitResult a = FitSphere(p, s);
  const SphereFitResult b = FitSphere(p, s);
  EXPECT_EQ(a.p_art_cor, b.p_art_cor);  // bit for bit
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_GT(a.iterations, s.num_starts);
  s.seed = 43;
  const SphereFitResult c = FitSphere(p, s);
  EXPECT_NE(a.iterations, c.iterations);                // other starts ...
  EXPECT_LT((a.p_art_cor - c.p_art_cor).norm(), 1e-7);  // ... same minimum
}

TEST(SphereFit, DegenerateInputThrows) {
  const auto cap = HandCap(3, 3);
  EXPECT_THROW(FitSphere({cap[0], cap[1], cap[2]}), std::invalid_argument);  // < 4
  auto nan = cap;
  nan[4].y() = std::nan("");
  EXPECT_THROW(FitSphere(nan), std::invalid_argument);
  EXPECT_THROW(FitSphere(std::vector<Eigen::Vector3d>(9, kCentre)), std::invalid_argument);
  // One great circle (rotation about z only, the target in the joint's xy plane) and one
  // small circle: both coplanar, the centre is free along the normal.
  const Eigen::Vector3d planar_offset(0.1, 0.05, 0.0);
  std::vector<Eigen::Vector3d> great, small;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(k * 0.5, Eigen::Vector3d::UnitZ()).matrix();
    great.push_back(kCentre + kR0 * Rz * planar_offset);
    small.push_back(kCentre + kR0 * Rz * kOffset);
  }
  for (const auto* p : {&great, &small}) {
    try {
      FitSphere(*p);
      ADD_FAILURE() << "coplanar points accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("coplanar"), std::string::npos) << e.what();
    }
  }
  // Small range of motion: +/-2 deg about both axes is rejected, +/-10 deg accepted.
  EXPECT_THROW(FitSphere(Cap(3, 3, -2 * kDeg, 2 * kDeg, -2 * kDeg, 2 * kDeg)),
               std::invalid_argument);
  EXPECT_NO_THROW(FitSphere(Cap(3, 3, -10 * kDeg, 10 * kDeg, -10 * kDeg, 10 * kDeg)));
  // Bad settings.
  SphereFitSettings bad;
  bad.solver = SphereFitSolver::kCobyla;
  bad.num_starts = 0;
  EXPECT_THROW(FitSphere(cap, bad), std::invalid_argument);
  bad = SphereFitSettings{};
  bad.min_thickness_ratio = -1.0;
  EXPECT_THROW(FitSphere(cap, bad), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
