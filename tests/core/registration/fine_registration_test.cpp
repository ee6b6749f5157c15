#include "core/registration/fine_registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/math/draws.hpp"
#include "core/math/pose.hpp"
#include "core/perception/hand_cloud.hpp"
#include "core/registration/kdtree.hpp"
#include "core/registration/pipeline.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Three draws in a fixed order (the order of function arguments is unspecified).
Eigen::Vector3d Gaussian3(std::normal_distribution<double>& n, std::mt19937& rng) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v(k) = n(rng);
  return v;
}

Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Gaussian3(n, rng).normalized();
}

// A rotation by `angle` about `axis` through `centre`, followed by `translation`:
// T = Tr(t) * Tr(c) * R * Tr(-c), so "10 deg / 2 cm" is what the cloud feels.
Eigen::Isometry3d MotionAbout(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
                              double angle, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = centre + translation - T.linear() * centre;
  return T;
}

// `angle` about a random axis through `centre`, then `distance` along a random direction.
Eigen::Isometry3d RandomMotion(std::mt19937& rng, const Eigen::Vector3d& centre, double angle,
                               double distance) {
  const Eigen::Vector3d axis = RandomUnit(rng);
  const Eigen::Vector3d direction = RandomUnit(rng);
  return MotionAbout(centre, axis, angle, distance * direction);
}

Eigen::Vector3d Centroid(const PointCloud& cloud) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) c += p.cast<double>();
  return c / static_cast<double>(cloud.size());
}

// Voxel-grid downsampling (centroid per occupied voxel), deterministic order.
PointCloud VoxelDownsample(const PointCloud& cloud, double leaf) {
  std::map<std::array<long, 3>, std::pair<Eigen::Vector3d, int>> cells;
  for (const auto& p : cloud.points) {
    const std::array<long, 3> key = {std::lround(std::floor(p.x() / leaf)),
                                     std::lround(std::floor(p.y() / leaf)),
                                     std::lround(std::floor(p.z() / leaf))};
    auto& cell = cells[key];
    if (cell.second == 0) cell.first.setZero();
    cell.first += p.cast<double>();
    ++cell.second;
  }
  PointCloud out;
  out.points.reserve(cells.size());
  for (const auto& [key, cell] : cells)
    out.points.push_back((cell.first / cell.second).cast<float>());
  return out;
}

// source = T_source_target * target (+ Gaussian noise of sigma per coordinate).
PointCloud MovedCopy(const PointCloud& target, const Eigen::Isometry3d& T_source_target,
                     double sigma, std::mt19937& rng) {
  PointCloud source;
  source.points.reserve(target.size());
  std::normal_distribution<double> n(0.0, sigma > 0.0 ? sigma : 1.0);
  for (const auto& q : target.points) {
    Eigen::Vector3d s = T_source_target * q.cast<double>();
    if (sigma > 0.0) s += Gaussian3(n, rng);
    source.points.push_back(s.cast<float>());
  }
  return source;
}

// A smooth, non-symmetric bumpy patch (20 x 20 cm) at 0.45 m, randomly sampled.
PointCloud SmoothSurface(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    const double z = 0.45 + 0.03 * std::exp(-((x - 0.03) * (x - 0.03) + y * y) / 0.002) -
                     0.02 * std::exp(-((x + 0.04) * (x + 0.04) + (y - 0.05) * (y - 0.05)) / 0.001) +
                     0.2 * x * x + 0.05 * x * y;
    cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  }
  return cloud;
}

// Three faces of a 10 cm box meeting at a corner, sampled on a jittered 2 mm grid.
PointCloud BoxCorner(std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  PointCloud cloud;
  for (int face = 0; face < 3; ++face) {
    for (int a = 0; a < 50; ++a) {
      for (int b = 0; b < 50; ++b) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p((face + 1) % 3) = 0.001 + 0.002 * a + jitter(rng);
        p((face + 2) % 3) = 0.001 + 0.002 * b + jitter(rng);
        cloud.points.push_back((p + Eigen::Vector3d(-0.05, -0.05, 0.4)).cast<float>());
      }
    }
  }
  return cloud;
}

FineRegistrationSettings Settings(FineResidual r, int threads = 1) {
  FineRegistrationSettings s;
  s.residual = r;
  s.num_threads = threads;
  return s;
}

// The rendered hand (exact depth) at about 20k points.
const PointCloud& HandTarget() {
  static const PointCloud cloud =
      VoxelDownsample(test::RenderDefaultHand(0, true).hand_cloud_sensor, 0.0012);
  return cloud;
}

// ---------------------------------------------------------------------------------------
// kd-tree against brute force.

TEST(KdTree, MatchesBruteForce) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::vector<Eigen::Vector3f> pts(3000);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const KdTree tree(pts);
  std::vector<Neighbor> knn, radius;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3f query = DrawVector3([&] { return double(u(rng)); }).cast<float>();
    std::vector<Neighbor> all;
    for (int i = 0; i < static_cast<int>(pts.size()); ++i)
      all.push_back({i, (pts[i] - query).squaredNorm()});
    std::sort(all.begin(), all.end(),
              [](const Neighbor& a, const Neighbor& b) { return a.sq_distance < b.sq_distance; });

    EXPECT_EQ(tree.Nearest(query).index, all[0].index);
    EXPECT_EQ(tree.Nearest(query, 1.0f).index, all[0].index);
    const float limit = std::sqrt(all[0].sq_distance) * 0.99f;
    EXPECT_EQ(tree.Nearest(query, limit).index, -1);  // nothing closer than the limit

    tree.KNearest(query, 20, knn);
    ASSERT_EQ(knn.size(), 20u);
    for (int k = 0; k < 20; ++k) EXPECT_EQ(knn[k].index, all[k].index);
    // Bounded: only those within the distance, still in order.
    const float bound = 0.5f * (std::sqrt(all[7].sq_distance) + std::sqrt(all[8].sq_distance));
    tree.KNearest(query, 20, knn, bound);
    ASSERT_EQ(knn.size(), 8u);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(knn[k].index, all[k].index);

    tree.Radius(query, 0.02f, radius);
    std::size_t expected = 0;
    while (expected < all.size() && all[expected].sq_distance <= 0.02f * 0.02f) ++expected;
    ASSERT_EQ(radius.size(), expected);
    for (std::size_t k = 0; k < expected; ++k) EXPECT_EQ(radius[k].index, all[k].index);
  }
}

TEST(KdTree, RejectsNonFinitePoints) {
  std::vector<Eigen::Vector3f> pts(5, Eigen::Vector3f::Zero());
  pts[3].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(KdTree{pts}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Exact synthetic data: every residual recovers the known motion to 1e-6, with the default
// loop (warm-up, Anderson acceleration) and with plain Alg. 1. The box corner is for the
// residuals that use normals: on its flat, evenly sampled faces point-to-point ICP has
// fixed points 1 cm off (nearest neighbours pull in-plane offsets nowhere), a property of
// Alg. 1, not of this code.

TEST(FineRegistration, ExactDataRecoversKnownMotion) {
  std::mt19937 rng(7);
  const std::vector<std::pair<std::string, PointCloud>> shapes = {
      {"smooth surface", SmoothSurface(6000, rng)}, {"box corner", BoxCorner(rng)}};
  for (const auto& [shape, target] : shapes) {
    const Eigen::Vector3d c = Centroid(target);
    for (int trial = 0; trial < 4; ++trial) {
      // Both directions: +/- 5 deg about a random axis, +/- 1 cm along a random direction.
      const double sign = trial % 2 == 0 ? 1.0 : -1.0;
      const Eigen::Isometry3d T_true = RandomMotion(rng, c, sign * 5.0 * kDeg, sign * 0.01);
      const PointCloud source = MovedCopy(target, T_true.inverse(), 0.0, rng);
      for (FineResidual r : kFineResiduals) {
        if (shape == "box corner" && r == FineResidual::kPointToPoint) continue;
        for (bool plain : {false, true}) {
          FineRegistrationSettings s = Settings(r);
          if (plain) s.anderson_depth = s.warm_up_points = 0;
          const RegistrationResult res =
              RegisterFine(source, target, Eigen::Isometry3d::Identity(), s);
          SCOPED_TRACE(shape + ", " + std::string(FineResidualName(r)) + (plain ? " plain" : "") +
                       ", trial " + std::to_string(trial));
          ASSERT_TRUE(res.converged) << res.message;
          const PoseError e = ComputePoseError(res.T_target_source, T_true);
          EXPECT_LT(e.e_theta, 1e-6);
          EXPECT_LT(e.e_t, 1e-6);
          EXPECT_LT(res.fitness, 1e-12);
          EXPECT_EQ(res.num_inliers, source.size());
          EXPECT_LT(res.inlier_rmse, 1e-6);
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// The rendered hand: 10 deg about a random axis through the centroid and 2 cm, 0.5 mm noise;
// the target is prepared once per residual and reused (as for the hand model); one thread
// (the same answer as two, see below, and kinder to a parallel ctest). The
// translation error is that of the sensor origin, 0.45 m away, so it includes the lever arm
// of the rotation error.

TEST(FineRegistration, RenderedHandRecoversTenDegreesTwoCentimetres) {
  const PointCloud& target = HandTarget();
  ASSERT_GT(target.size(), 15000u);
  const Eigen::Vector3d c = Centroid(target);
  constexpr int kTrials = 10;
  for (FineResidual r : kFineResiduals) {
    const FineRegistrationTarget prepared(target, Settings(r));
    int successes = 0;
    double worst_deg = 0.0, worst_mm = 0.0;
    for (int trial = 0; trial < kTrials; ++trial) {
      std::mt19937 rng(100 + trial);
      const Eigen::Isometry3d T_source_target = RandomMotion(rng, c, 10.0 * kDeg, 0.02);
      const PointCloud source = MovedCopy(target, T_source_target, 0.0005, rng);
      const RegistrationResult res =
          RegisterFine(source, prepared, Eigen::Isometry3d::Identity(), Settings(r));
      const PoseError e = ComputePoseError(res.T_target_source, T_source_target.inverse());
      const bool ok = res.converged && e.e_theta < 0.2 * kDeg && e.e_t < 0.0005;
      EXPECT_TRUE(ok) << std::string(FineResidualName(r)) << " trial " << trial << ": "
                      << e.e_theta / kDeg << " deg, " << e.e_t * 1e3 << " mm, " << res.iterations
                      << " iterations, " << res.message;
      successes += ok;
      worst_deg = std::max(worst_deg, e.e_theta / kDeg);
      worst_mm = std::max(worst_mm, e.e_t * 1e3);
    }
    std::cout << std::string(FineResidualName(r)) << ": " << successes << "/" << kTrials
              << " within 0.2 deg / 0.5 mm"
              << " (worst " << worst_deg << " deg, " << worst_mm << " mm; " << target.size()
              << " points)\n";
  }
}

// The stereo's background band at the hand's silhouette: points on one side of the hand
// that lie beside its surface, 3-6 mm off. The single pass (d_max 1 m) is pulled toward
// them; the refinement pass (pairs within 2 mm) drops them.
TEST(FineRegistration, RefinementPassDropsABandBesideTheSurface) {
  const PointCloud& target = HandTarget();
  const Eigen::Vector3d c = Centroid(target);
  std::mt19937 rng(7);
  const Eigen::Isometry3d T_source_target = RandomMotion(rng, c, 2.0 * kDeg, 0.005);
  PointCloud source = MovedCopy(target, T_source_target, 0.0003, rng);
  // 15 % extra points: copies of the left-most fifth of the hand, shifted 3-6 mm left.
  std::vector<float> xs;
  for (const auto& p : target.points) xs.push_back(p.x());
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 5, xs.end());
  const float left = xs[xs.size() / 5];
  std::uniform_real_distribution<double> off(0.003, 0.006);
  for (std::size_t i = 0; i < target.size(); i += 1) {
    if (target.points[i].x() > left || source.size() > target.size() * 1.15) continue;
    const Eigen::Vector3d q = target.points[i].cast<double>() - Eigen::Vector3d(off(rng), 0, 0);
    source.points.push_back((T_source_target * q).cast<float>());
  }
  RegistrationPipelineSettings settings;
  settings.fine = Settings(FineResidual::kGeneralized);
  const FineRegistrationTarget prepared(target, settings.fine);
  const RegistrationResult single = RegisterWithMethod(RegistrationMethod::kFkIcp, source, prepared,
                                                       Eigen::Isometry3d::Identity(), settings);
  settings.fine.refine_distance = 0.002;
  const RegistrationResult refined = RegisterWithMethod(
      RegistrationMethod::kFkIcp, source, prepared, Eigen::Isometry3d::Identity(), settings);
  const PoseError e1 = ComputePoseError(single.T_target_source, T_source_target.inverse());
  const PoseError e2 = ComputePoseError(refined.T_target_source, T_source_target.inverse());
  std::cout << "band beside the hand: single pass " << e1.e_t * 1e3 << " mm / " << e1.e_theta / kDeg
            << " deg, refined " << e2.e_t * 1e3 << " mm / " << e2.e_theta / kDeg << " deg\n";
  // GICP's covariances already resist the band (0.18 mm, 0.05 deg); the refinement halves
  // what is left.
  EXPECT_GT(e1.e_t, 0.15e-3);
  EXPECT_LT(e2.e_t, 0.5 * e1.e_t);
  EXPECT_LT(e2.e_theta, 0.5 * e1.e_theta);
  EXPECT_GT(refined.iterations, single.iterations);
  // The Cauchy loss (gicp_robust_scale) weighs the band's pairs down in the single pass too.
  settings.fine.refine_distance = 0.0;
  settings.fine.gicp_robust_scale = 0.0003;
  const RegistrationResult robust = RegisterWithMethod(RegistrationMethod::kFkIcp, source, prepared,
                                                       Eigen::Isometry3d::Identity(), settings);
  const PoseError e3 = ComputePoseError(robust.T_target_source, T_source_target.inverse());
  std::cout << "  robust single pass (k 0.3 mm) " << e3.e_t * 1e3 << " mm / " << e3.e_theta / kDeg
            << " deg\n";
  ASSERT_TRUE(robust.converged) << robust.message;
  EXPECT_LT(e3.e_t, 0.5 * e1.e_t);
  EXPECT_LT(e3.e_theta, 0.5 * e1.e_theta);
}

// A refinement pass that finds nothing to pair (refine_distance 1 um against 0.3 mm of noise)
// leaves the first pass's result, finished to the tolerances and polished like a single pass,
// and the message says why.
// The stereo hand cloud's neighbour lists (from its outlier removal) spare the covariances'
// search and change nothing: the same registration, bit for bit, with and without them.
TEST(FineRegistration, SourceNeighborsGiveTheSameResult) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  Eigen::Isometry3d T_fk = h.T_sensor_tcp;
  T_fk.translation() += Eigen::Vector3d(0.002, -0.0015, 0.0016);
  const HandCloudResult hand =
      ExtractHandCloud(h.left_rgb, h.right_rgb, h.camera, h.baseline, T_fk);
  ASSERT_EQ(hand.neighbors.size(), hand.cloud.size());
  FineRegistrationSettings s = Settings(FineResidual::kGeneralized, 2);
  s.refine_distance = 0.002;
  s.gicp_robust_scale = 0.0003;
  const FineRegistrationTarget prepared(HandTarget(), s);
  // The target is in the sensor frame: start 2 mm off the identity.
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = Eigen::Vector3d(0.001, -0.001, 0.0015);
  const RegistrationResult a = RegisterFineAndRefine(hand.cloud, prepared, start, s);
  const RegistrationResult b =
      RegisterFineAndRefine(hand.cloud, prepared, start, s, &hand.neighbors);
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.fitness, b.fitness);
  EXPECT_LT(a.T_target_source.translation().norm(), 0.5e-3);  // the same hand, stereo vs exact
  // Through the method pipeline too, and an empty list is no list.
  RegistrationPipelineSettings p;
  p.fine = s;
  const RegistrationResult c = RegisterWithMethod(RegistrationMethod::kFkIcp, hand.cloud, prepared,
                                                  start, p, &hand.neighbors);
  EXPECT_TRUE(c.T_target_source.matrix() == a.T_target_source.matrix());
  const CloudNeighbors none;
  EXPECT_TRUE(
      RegisterFineAndRefine(hand.cloud, prepared, start, s, &none).T_target_source.matrix() ==
      a.T_target_source.matrix());
  // Lists of another cloud are an error.
  const CloudNeighbors other = SubsetNeighbors(hand.neighbors, {0, 1, 2});
  EXPECT_THROW(RegisterFineAndRefine(hand.cloud, prepared, start, s, &other),
               std::invalid_argument);
}

TEST(FineRegistration, AFailedRefinementPassFinishesTheFirstPass) {
  const PointCloud& target = HandTarget();
  std::mt19937 rng(11);
  const Eigen::Isometry3d T_source_target = RandomMotion(rng, Centroid(target), 2.0 * kDeg, 0.003);
  const PointCloud source = MovedCopy(target, T_source_target, 0.0003, rng);
  FineRegistrationSettings settings = Settings(FineResidual::kGeneralized);
  const FineRegistrationTarget prepared(target, settings);
  const RegistrationResult single =
      RegisterFineAndRefine(source, prepared, Eigen::Isometry3d::Identity(), settings);
  settings.refine_distance = 1e-6;
  const RegistrationResult failed =
      RegisterFineAndRefine(source, prepared, Eigen::Isometry3d::Identity(), settings);
  ASSERT_TRUE(failed.converged) << failed.message;
  EXPECT_NE(failed.message.find("refinement pass"), std::string::npos) << failed.message;
  EXPECT_GT(failed.iterations, 0);
  EXPECT_GT(failed.fitness, 0.0);
  const PoseError e_single = ComputePoseError(single.T_target_source, T_source_target.inverse());
  const PoseError e_failed = ComputePoseError(failed.T_target_source, T_source_target.inverse());
  std::cout << "refinement failed: " << e_failed.e_t * 1e3 << " mm / " << e_failed.e_theta / kDeg
            << " deg, single pass " << e_single.e_t * 1e3 << " mm / " << e_single.e_theta / kDeg
            << " deg; " << failed.message << "\n";
  // The same cost at the same tolerances: the end points agree to the polish's rounds.
  const PoseError apart = ComputePoseError(failed.T_target_source, single.T_target_source);
  EXPECT_LT(apart.e_t, 5e-6);
  EXPECT_LT(apart.e_theta, 2e-5);
}

// GICP's end point is where the gradient of its cost (Eq. 3.6-3.7, the weights held fixed)
// vanishes. Evaluated here the textbook way, independent of the loop's closed forms: brute-
// force nearest neighbours, W = (C_Q + R C_P R^T)^-1 by a general 3x3 inverse, gradient
// sum J^T W r and Gauss-Newton matrix sum J^T W J with J = [-[l]x, I]; with the Cauchy loss
// (gicp_robust_scale) each pair weighted by the loss's derivative 1 / (1 + m^2 / c^2). Noisy
// data, so that the cost's minimum is not zero.
TEST(FineRegistration, GicpEndsWhereTheGradientOfItsCostVanishes) {
  std::mt19937 rng(11);
  const PointCloud target = SmoothSurface(3000, rng);
  const Eigen::Vector3d c = Centroid(target);
  const Eigen::Isometry3d T_source_target = RandomMotion(rng, c, 3.0 * kDeg, 0.004);
  const PointCloud source = MovedCopy(target, T_source_target, 0.0004, rng);
  const FineRegistrationSettings s = Settings(FineResidual::kGeneralized);

  auto normals = [&](const PointCloud& cloud) {
    const KdTree tree(cloud.points);
    std::vector<Eigen::Vector3d> out;
    std::vector<Neighbor> nb;
    for (const auto& p : cloud.points) {
      tree.KNearest(p, s.covariance_neighbors, nb);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& n : nb) mean += cloud.points[n.index].cast<double>();
      mean /= static_cast<double>(nb.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& n : nb) {
        const Eigen::Vector3d d = cloud.points[n.index].cast<double>() - mean;
        cov += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      out.push_back(eig.eigenvectors().col(0));
    }
    return out;
  };
  const std::vector<Eigen::Vector3d> nq = normals(target), np = normals(source);
  // The gradient in the loop's increment (rotation about the moved source's centroid, then
  // translation), at T.
  auto gradient = [&](const Eigen::Isometry3d& T, double c2) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : source.points) centre += T * p.cast<double>();
    centre /= static_cast<double>(source.size());
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d p = T * source.points[i].cast<double>();
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < target.size(); ++j) {
        const double d = (target.points[j].cast<double>() - p).squaredNorm();
        if (d < best_d) best_d = d, best = static_cast<int>(j);
      }
      const Eigen::Vector3d u = nq[best], v = T.linear() * np[i];
      const Eigen::Matrix3d C_q =
          Eigen::Matrix3d::Identity() - (1.0 - s.gicp_epsilon) * u * u.transpose();
      const Eigen::Matrix3d C_p =
          Eigen::Matrix3d::Identity() - (1.0 - s.gicp_epsilon) * v * v.transpose();
      const Eigen::Vector3d r = p - target.points[best].cast<double>();
      Eigen::Matrix3d W = (C_q + C_p).inverse();
      if (c2 > 0.0) W /= 1.0 + r.dot(W * r) / c2;
      const Eigen::Vector3d l = p - centre;
      Eigen::Matrix3d S;  // [l]x
      S << 0.0, -l.z(), l.y(), l.z(), 0.0, -l.x(), -l.y(), l.x(), 0.0;
      Eigen::Matrix<double, 3, 6> J;
      J << -S, Eigen::Matrix3d::Identity();
      g += J.transpose() * W * r;
      H += J.transpose() * W * J;
    }
    return std::make_pair(g, Eigen::Matrix<double, 6, 1>(H.ldlt().solve(g)));
  };
  // The Newton step from the end point to the cost's stationary point: within the loop's
  // own tolerances (1e-7 m, 1e-7 rad). A loop that ends where a damped step stopped leaves it
  // at ~1e-6 m and 2e-5 rad here.
  for (double k : {0.0, 0.0003}) {
    FineRegistrationSettings f = s;
    f.gicp_robust_scale = k;
    const RegistrationResult res = RegisterFine(source, target, Eigen::Isometry3d::Identity(), f);
    ASSERT_TRUE(res.converged) << res.message;
    const auto [g, newton] = gradient(res.T_target_source, k * k / (2.0 * f.gicp_epsilon));
    std::cout << "GICP end point, robust scale " << k * 1e3 << " mm: gradient " << g.norm()
              << ", Newton step " << newton.head<3>().norm() << " rad, " << newton.tail<3>().norm()
              << " m\n";
    EXPECT_LT(newton.head<3>().norm(), s.rotation_tolerance) << "robust scale " << k;
    EXPECT_LT(newton.tail<3>().norm(), s.translation_tolerance) << "robust scale " << k;
  }
}

// ---------------------------------------------------------------------------------------
// 1 and 2 threads: identical results, bit for bit.

TEST(FineRegistration, OneAndTwoThreadsGiveIdenticalResults) {
  const PointCloud& target = HandTarget();
  std::mt19937 rng(5);
  const Eigen::Isometry3d T_source_target = RandomMotion(rng, Centroid(target), 10.0 * kDeg, 0.02);
  const PointCloud source = MovedCopy(target, T_source_target, 0.0005, rng);
  for (FineResidual r : kFineResiduals) {
    const RegistrationResult a =
        RegisterFine(source, target, Eigen::Isometry3d::Identity(), Settings(r, 1));
    const RegistrationResult b =
        RegisterFine(source, target, Eigen::Isometry3d::Identity(), Settings(r, 2));
    SCOPED_TRACE(std::string(FineResidualName(r)));
    EXPECT_TRUE(a.converged) << a.message;
    EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix())
        << a.T_target_source.matrix() << "\nvs\n"
        << b.T_target_source.matrix();
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.fitness, b.fitness);
    EXPECT_EQ(a.inlier_rmse, b.inlier_rmse);
    EXPECT_EQ(a.num_inliers, b.num_inliers);
  }
}

// One prepared target used by several threads at once (poses registered in parallel), with
// its normals computed on first need: same answers as one after the other.
TEST(FineRegistration, PreparedTargetIsSharedAcrossThreads) {
  std::mt19937 rng(8);
  const PointCloud target = SmoothSurface(4000, rng);
  std::vector<PointCloud> sources;
  for (int k = 0; k < 4; ++k)
    sources.push_back(
        MovedCopy(target, RandomMotion(rng, Centroid(target), 3 * kDeg, 0.005), 0.0002, rng));
  const FineRegistrationTarget shared(target, Settings(FineResidual::kPointToPoint));
  std::vector<RegistrationResult> parallel(sources.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < sources.size(); ++k) {
    threads.emplace_back([&, k] {
      parallel[k] = RegisterFine(sources[k], shared, Eigen::Isometry3d::Identity(),
                                 Settings(FineResidual::kGeneralized));
    });
  }
  for (auto& t : threads) t.join();
  const FineRegistrationTarget fresh(target, Settings(FineResidual::kGeneralized));
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const RegistrationResult serial = RegisterFine(sources[k], fresh, Eigen::Isometry3d::Identity(),
                                                   Settings(FineResidual::kGeneralized));
    EXPECT_TRUE(serial.converged) << serial.message;
    EXPECT_TRUE(parallel[k].T_target_source.matrix() == serial.T_target_source.matrix()) << k;
  }
}

// ---------------------------------------------------------------------------------------
// Result bookkeeping.

TEST(FineRegistration, FitnessMatchesBruteForce) {
  std::mt19937 rng(3);
  const PointCloud target = SmoothSurface(2000, rng);
  PointCloud source = MovedCopy(
      target, MotionAbout(Centroid(target), RandomUnit(rng), 0.05, Eigen::Vector3d(0.004, 0, 0)),
      0.001, rng);
  source.points.resize(500);
  const FineRegistrationSettings s = Settings(FineResidual::kPointToPoint);
  const FineRegistrationTarget prepared(target, s);
  const Eigen::Isometry3d T = MotionAbout(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.01,
                                          Eigen::Vector3d(0.001, 0.002, 0));
  for (double max_distance : {0.002, 0.005, 1.0}) {
    double sum = 0.0;
    int count = 0;
    for (const auto& sp : source.points) {
      const Eigen::Vector3d p = T * sp.cast<double>();
      double best = std::numeric_limits<double>::infinity();
      for (const auto& q : target.points)
        best = std::min(best, (p - q.cast<double>()).squaredNorm());
      if (best <= max_distance * max_distance) {
        sum += best;
        ++count;
      }
    }
    ASSERT_GT(count, 0);
    EXPECT_NEAR(FitnessScore(source, prepared, T, max_distance), sum / count, 1e-6 * sum / count)
        << max_distance;
  }
  const RegistrationResult res = RegisterFine(source, prepared, T, s);
  EXPECT_EQ(res.fitness, FitnessScore(source, prepared, res.T_target_source, 1.0));
}

TEST(FineRegistration, ReportsStageTimesAndComputesMissingNormals) {
  std::mt19937 rng(9);
  const PointCloud target = SmoothSurface(3000, rng);
  const PointCloud source = MovedCopy(
      target, MotionAbout(Centroid(target), RandomUnit(rng), 2 * kDeg, {0.002, 0, 0}), 0.0, rng);
  auto stages = [](const RegistrationResult& r) {
    std::vector<std::string> names;
    for (const auto& t : r.times) names.push_back(t.stage);
    return names;
  };
  using V = std::vector<std::string>;
  // Convenience overload: the target is prepared inside.
  EXPECT_EQ(stages(RegisterFine(source, target, Eigen::Isometry3d::Identity(),
                                Settings(FineResidual::kPointToPoint))),
            (V{"prepare-target", "icp"}));
  EXPECT_EQ(stages(RegisterFine(source, target, Eigen::Isometry3d::Identity(),
                                Settings(FineResidual::kGeneralized))),
            (V{"prepare-target", "covariances", "icp"}));
  // A target prepared for point-to-point gets its normals on first need, once.
  const FineRegistrationTarget prepared(target, Settings(FineResidual::kPointToPoint));
  const RegistrationResult first = RegisterFine(source, prepared, Eigen::Isometry3d::Identity(),
                                                Settings(FineResidual::kPointToPlane));
  EXPECT_TRUE(first.converged) << first.message;
  EXPECT_EQ(stages(first), (V{"normals", "icp"}));
  EXPECT_EQ(stages(RegisterFine(source, prepared, Eigen::Isometry3d::Identity(),
                                Settings(FineResidual::kPointToPlane))),
            (V{"icp"}));
  EXPECT_GT(first.total_ms(), 0.0);
}

// ---------------------------------------------------------------------------------------
// Input contracts and reported failures.

TEST(FineRegistration, RejectsBadInput) {
  std::mt19937 rng(1);
  const PointCloud good = SmoothSurface(100, rng);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const FineRegistrationSettings s = Settings(FineResidual::kPointToPoint);
  const FineRegistrationTarget prepared(good, s);

  PointCloud empty;
  PointCloud two;
  two.points = {good.points[0], good.points[1]};
  PointCloud with_nan = good;
  with_nan.points[17].z() = std::numeric_limits<float>::quiet_NaN();
  PointCloud bad_colors = good;
  bad_colors.colors.resize(3);

  auto expect_throw_mentioning = [](auto&& fn, const std::string& needle) {
    try {
      fn();
      ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  for (FineResidual r : kFineResiduals) {
    const FineRegistrationSettings sr = Settings(r);
    expect_throw_mentioning([&] { RegisterFine(empty, good, I, sr); },
                            "source: the cloud is empty");
    expect_throw_mentioning([&] { RegisterFine(good, empty, I, sr); },
                            "target: the cloud is empty");
    expect_throw_mentioning([&] { RegisterFine(two, good, I, sr); },
                            "2 points, expected at least 3");
    expect_throw_mentioning([&] { RegisterFine(good, two, I, sr); },
                            "2 points, expected at least 3");
    expect_throw_mentioning([&] { RegisterFine(with_nan, good, I, sr); }, "point 17 is not finite");
    expect_throw_mentioning([&] { RegisterFine(good, with_nan, I, sr); }, "point 17 is not finite");
    expect_throw_mentioning([&] { RegisterFine(with_nan, prepared, I, sr); }, "point 17");
    expect_throw_mentioning([&] { RegisterFine(bad_colors, good, I, sr); }, "colors");
  }
  Eigen::Isometry3d nan_guess = I;
  nan_guess(0, 3) = std::numeric_limits<double>::quiet_NaN();
  expect_throw_mentioning([&] { RegisterFine(good, prepared, nan_guess, s); },
                          "initial_T_target_source");
  expect_throw_mentioning([&] { FitnessScore(empty, prepared, I, 1.0); }, "empty");
  expect_throw_mentioning([&] { FitnessScore(good, prepared, I, 0.0); }, "max_distance");

  // Settings out of range name the field.
  auto with = [&](auto mutate) {
    FineRegistrationSettings b = s;
    mutate(b);
    return b;
  };
  const std::vector<std::pair<std::string, FineRegistrationSettings>> bad = {
      {"max_correspondence_distance", with([](auto& b) { b.max_correspondence_distance = 0.0; })},
      {"max_correspondence_distance",
       with([](auto& b) { b.max_correspondence_distance = std::nan(""); })},
      {"max_iterations", with([](auto& b) { b.max_iterations = 0; })},
      {"translation_tolerance", with([](auto& b) { b.translation_tolerance = -1.0; })},
      {"rotation_tolerance", with([](auto& b) { b.rotation_tolerance = -1.0; })},
      {"gicp_epsilon", with([](auto& b) { b.gicp_epsilon = 0.0; })},
      {"covariance_neighbors", with([](auto& b) { b.covariance_neighbors = 2; })},
      {"num_threads", with([](auto& b) { b.num_threads = 0; })},
      {"anderson_depth", with([](auto& b) { b.anderson_depth = -1; })},
      {"warm_up_points", with([](auto& b) { b.warm_up_points = -1; })},
  };
  for (const auto& entry : bad) {
    const auto& settings = entry.second;
    expect_throw_mentioning([&] { RegisterFine(good, prepared, I, settings); }, entry.first);
    expect_throw_mentioning([&] { FineRegistrationTarget(good, settings); }, entry.first);
  }
}

TEST(FineRegistration, ReportsNonConvergence) {
  std::mt19937 rng(4);
  const PointCloud target = SmoothSurface(3000, rng);
  const Eigen::Vector3d c = Centroid(target);
  const Eigen::Isometry3d T_true = MotionAbout(c, RandomUnit(rng), 10 * kDeg, {0.01, 0.01, 0});
  const PointCloud source = MovedCopy(target, T_true.inverse(), 0.0, rng);
  for (FineResidual r : kFineResiduals) {
    SCOPED_TRACE(std::string(FineResidualName(r)));
    // Out of iterations: reported, with the last estimate (not the initial guess).
    FineRegistrationSettings s = Settings(r);
    s.max_iterations = 2;
    const RegistrationResult short_run =
        RegisterFine(source, target, Eigen::Isometry3d::Identity(), s);
    EXPECT_FALSE(short_run.converged);
    EXPECT_EQ(short_run.iterations, 2);
    EXPECT_NE(short_run.message.find("max_iterations = 2"), std::string::npos) << short_run.message;
    EXPECT_FALSE(short_run.T_target_source.isApprox(Eigen::Isometry3d::Identity()));

    // No target point within d_max of any source point.
    Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
    far.translation() = Eigen::Vector3d(5.0, 0.0, 0.0);
    const RegistrationResult lost = RegisterFine(source, target, far, Settings(r));
    EXPECT_FALSE(lost.converged);
    EXPECT_NE(lost.message.find("no source point has a target point within"), std::string::npos)
        << lost.message;
    EXPECT_EQ(lost.num_inliers, 0u);
    EXPECT_TRUE(std::isinf(lost.fitness));

    // Coincident points fix no rotation: reported, with no NaN on the way.
    PointCloud coincident;
    coincident.points.assign(50, Eigen::Vector3f(0.1f, 0.0f, 0.4f));
    const RegistrationResult point =
        RegisterFine(coincident, coincident, Eigen::Isometry3d::Identity(), Settings(r));
    EXPECT_FALSE(point.converged);
    EXPECT_NE(point.message.find("do not constrain all 6 degrees of freedom"), std::string::npos)
        << point.message;
    EXPECT_TRUE(point.T_target_source.matrix().allFinite());

    // A single plane leaves three degrees of freedom free: point-to-plane says so.
    if (r == FineResidual::kPointToPlane) {
      PointCloud plane;
      for (int a = 0; a < 30; ++a)
        for (int b = 0; b < 30; ++b) plane.points.emplace_back(0.002f * a, 0.002f * b, 0.4f);
      const RegistrationResult flat =
          RegisterFine(plane, plane, Eigen::Isometry3d::Identity(), Settings(r));
      EXPECT_FALSE(flat.converged);
      EXPECT_NE(flat.message.find("do not constrain all 6 degrees of freedom"), std::string::npos)
          << flat.message;
    }
  }
}

}  // namespace
}  // namespace twinbench
