// Fitness rejection, success rate and error bounds on known data.
#include "core/verification/error_bounds.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace twinbench {
namespace {

TEST(RejectByFitness, RejectsPoorFitsAboveTheConsensusAndKeepsBetterOnes) {
  // Good registrations near 1e-6 m^2, one better, two shifted, one failed.
  const std::vector<double> f = {1.0e-6,  1.1e-6,  0.9e-6,
                                 1.05e-6, 0.95e-6, 0.2e-6,
                                 9e-6,    20e-6,   std::numeric_limits<double>::infinity()};
  const FitnessRejection r = RejectByFitness(f);
  const std::vector<bool> expected = {true, true, true, true, true, true, false, false, false};
  EXPECT_EQ(r.kept, expected);
  EXPECT_EQ(r.rejected, 3);
  EXPECT_GT(r.threshold, 1.1e-6);
  EXPECT_LT(r.threshold, 9e-6);
  EXPECT_DOUBLE_EQ(SuccessRate(9, r.rejected), 100.0 * 6 / 9);
}

TEST(RejectByFitness, AllAlikeKeepsAllAndNoneFiniteRejectsAll) {
  EXPECT_EQ(RejectByFitness({2e-6, 2e-6, 2e-6}).rejected, 0);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(RejectByFitness({inf, inf}).rejected, 2);
  EXPECT_DOUBLE_EQ(SuccessRate(0, 0), 0.0);
  FitnessRejectionSettings bad;
  bad.band_sigmas = 0.0;
  EXPECT_THROW(RejectByFitness({1.0}, bad), std::invalid_argument);
}

TEST(KeepByPointCount, RejectsCloudsWellBelowTheMedian) {
  // Median 10000: the floor at 0.25 is 2500.
  const std::vector<double> counts = {9000, 10000, 11000, 110, 2500, 2499, 12000, 10500, 10200};
  const std::vector<bool> kept = KeepByPointCount(counts, 0.25);
  EXPECT_EQ(kept, (std::vector<bool>{true, true, true, false, true, false, true, true, true}));
  EXPECT_EQ(KeepByPointCount(counts, 0.0), std::vector<bool>(counts.size(), true));
  EXPECT_THROW(KeepByPointCount(counts, 1.5), std::invalid_argument);
}

TEST(BoundsOf, IsEq71WithTheTableStatistics) {
  std::vector<PoseError> e(4);
  e[0].e_t = 0.001, e[0].e_theta = 0.01;
  e[1].e_t = 0.003, e[1].e_theta = 0.02;
  e[2].e_t = 0.002, e[2].e_theta = 0.03;
  e[3].e_t = 0.050, e[3].e_theta = 0.50;  // rejected below
  const ErrorBounds all = BoundsOf(e);
  EXPECT_EQ(all.count, 4);
  EXPECT_DOUBLE_EQ(all.max_e_t, 0.050);
  const ErrorBounds kept = BoundsOf(e, {true, true, true, false});
  EXPECT_EQ(kept.count, 3);
  EXPECT_DOUBLE_EQ(kept.max_e_t, 0.003);
  EXPECT_DOUBLE_EQ(kept.max_e_theta, 0.03);
  EXPECT_NEAR(kept.mean_e_t, 0.002, 1e-15);
  EXPECT_NEAR(kept.std_e_t, 0.001, 1e-15);
  EXPECT_THROW(BoundsOf(e, {true}), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
