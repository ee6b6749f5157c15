#pragma once
// From per-pose error tuples to the error bounds path planning needs (Sec. 6.5, Ch. 7):
// fitness-score outlier rejection, the success rate (Eq. 6.17), e_b = <max |e_t|, max
// e_theta> over the kept poses (Eq. 7.1) with mean and standard deviation (Tables 6.3-6.8).

#include <vector>

#include "core/math/pose.hpp"

namespace twinbench {

struct FitnessRejectionSettings {
  /// Inlier band of the consensus, in log10 of the score: +/- this many robust sigmas
  /// (1.4826 MAD) of all log scores. Scores are compared by ratio: a good fit's score varies
  /// with depth and with the share of non-hand points several-fold, a failed one is off by
  /// orders of magnitude.
  double band_sigmas = 3.0;
  /// Floor of the band (log10 units): 0.1 = scores within 26 % count as one consensus even
  /// when all poses fit alike (MAD ~ 0).
  double min_band = 0.1;
};

struct FitnessRejection {
  std::vector<bool> kept;  ///< per pose
  double center = 0.0;     ///< the consensus's fitness (m^2)
  double band = 0.0;       ///< its half-width, log10 units
  double threshold = 0.0;  ///< poses above this fitness are rejected (m^2)
  int rejected = 0;
};

/// RANSAC on the fitness scores (Sec. 6.5), exhaustively in 1-D on log10 of the scores:
/// every score is tried as the consensus centre, its inliers are the scores within the band,
/// the largest set wins (ties: lower centre). A pose is rejected when its score lies above
/// the band of the winning centre (a poorer fit than the consensus); better fits are kept.
/// Non-finite or non-positive scores (failed registrations) are rejected. Throws
/// std::invalid_argument on settings <= 0.
FitnessRejection RejectByFitness(const std::vector<double>& fitness,
                                 const FitnessRejectionSettings& settings = {});

/// Beside the thesis's rejection: keeps a pose only when its hand cloud has at least
/// `min_fraction` of the median point count. A hand mostly outside the view or hidden
/// leaves a few points that fit anywhere, so a low fitness score does not vouch for it.
/// Throws std::invalid_argument unless 0 <= min_fraction <= 1.
std::vector<bool> KeepByPointCount(const std::vector<double>& counts, double min_fraction);

/// Eq. 6.17: (N_t - R_t) / N_t * 100; 0 for no poses.
double SuccessRate(int total, int rejected);

struct ErrorBounds {
  int count = 0;
  double max_e_t = 0.0, mean_e_t = 0.0, std_e_t = 0.0;              ///< m
  double max_e_theta = 0.0, mean_e_theta = 0.0, std_e_theta = 0.0;  ///< rad
};

/// Eq. 7.1 and the table statistics over the errors with kept[i] (all when kept is empty).
/// Throws std::invalid_argument when kept's size differs from the errors'.
ErrorBounds BoundsOf(const std::vector<PoseError>& errors, const std::vector<bool>& kept = {});

}  // namespace twinbench
