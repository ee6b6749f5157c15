// A hinge's axis and circle centre from a target's poses, on synthetic data with a known
// answer: exact without noise, within the noise's reach with it, and bad input refused.
#include "core/calibration/hinge.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/math/draws.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A target mounted at T_link_target on a link turning about `axis` through `centre`.
std::vector<Eigen::Isometry3d> Sweep(const Eigen::Vector3d& axis, const Eigen::Vector3d& centre,
                                     const Eigen::Isometry3d& T_link_target,
                                     const std::vector<double>& angles, double sigma_t,
                                     double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Isometry3d> out;
  for (double a : angles) {
    const Eigen::Isometry3d joint =
        Eigen::Translation3d(centre) * Eigen::AngleAxisd(a, axis.normalized());
    Eigen::Isometry3d T = joint * T_link_target;
    const Eigen::Vector3d w = DrawVector3([&] { return n(rng); });
    T.linear() = (Eigen::AngleAxisd(sigma_r * w.norm(), w.normalized()) * T.linear()).eval();
    T.translation() += sigma_t * DrawVector3([&] { return n(rng); });
    out.push_back(T);
  }
  return out;
}

TEST(Hinge, RecoversTheAxisAndTheCircleCentre) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.3, 0.93).normalized();
  const Eigen::Vector3d centre(0.4, -0.1, 1.3);
  const Eigen::Isometry3d mount =
      Eigen::Translation3d(0.08, 0.02, 0.05) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY());
  std::vector<double> angles;
  for (int k = 0; k < 13; ++k) angles.push_back((-60.0 + 10.0 * k) * kDeg);
  std::shuffle(angles.begin(), angles.end(), std::mt19937(3));  // in any order
  std::mt19937 rng(1);
  const HingeResult exact = FitHinge(Sweep(axis, centre, mount, angles, 0, 0, rng), angles);
  EXPECT_LT((exact.axis - axis).norm(), 1e-9);
  EXPECT_EQ(exact.rank, 2);
  // The centre is on the axis, level with the targets.
  const Eigen::Vector3d d = exact.p_art_centre - centre;
  EXPECT_LT((d - d.dot(axis) * axis).norm(), 1e-9);
  // The radius: the mounting's distance from the axis.
  const Eigen::Vector3d p0 = (Eigen::Translation3d(centre) * mount).translation() - centre;
  EXPECT_NEAR(exact.radius, (p0 - p0.dot(axis) * axis).norm(), 1e-9);
  EXPECT_LT(exact.radial_rms, 1e-9);
  EXPECT_LT(exact.planar_rms, 1e-9);
  EXPECT_LT(exact.angle_rms, 1e-9);
  EXPECT_NEAR(exact.swept, 120 * kDeg, 1e-12);
  // With the tracker's noise (0.1 mm, 0.05 deg): the axis within 0.1 deg, the centre's
  // offset from the axis within 0.5 mm.
  const HingeResult noisy =
      FitHinge(Sweep(axis, centre, mount, angles, 1e-4, 0.05 * kDeg, rng), angles);
  EXPECT_LT(std::acos(noisy.axis.dot(axis)) / kDeg, 0.1);
  const Eigen::Vector3d dn = noisy.p_art_centre - centre;
  EXPECT_LT((dn - dn.dot(axis) * axis).norm(), 0.5e-3);
  EXPECT_LT(noisy.radial_rms, 0.3e-3);
  EXPECT_GT(noisy.axis_spread, 0.0);
  // The commanded angles the other way round: the axis flips.
  std::vector<double> negated = angles;
  for (double& a : negated) a = -a;
  EXPECT_LT((FitHinge(Sweep(axis, centre, mount, angles, 0, 0, rng), negated).axis + axis).norm(),
            1e-9);
}

TEST(Hinge, BadInputIsRefused) {
  std::mt19937 rng(2);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const auto poses =
      Sweep(z, Eigen::Vector3d::Zero(), Eigen::Isometry3d(Eigen::Translation3d(0.1, 0, 0)),
            {0.0, 0.05, 0.1}, 0, 0, rng);
  EXPECT_THROW(FitHinge({poses[0], poses[1]}, {0.0, 0.05}), std::invalid_argument);
  EXPECT_THROW(FitHinge(poses, {0.0, 0.05}), std::invalid_argument);
  try {
    FitHinge(poses, {0.0, 0.05, 0.1});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 10 deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace twinbench
