#pragma once
// Coarse registration (Sec. 3.1): local descriptors matched by SAC-IA, one path with the
// descriptor as a parameter (FPFH, SHOT, CSHOT), and SIFT keypoints on intensity followed
// by ICP on the keypoints (Sec. 3.1.1). Every method accepts an optional pre-guess (the
// thesis's H_fk): the source is moved by it first and the method estimates what is left.

#include <Eigen/Geometry>
#include <optional>

#include "core/perception/point_cloud.hpp"
#include "core/registration/registration_result.hpp"

namespace twinbench {

enum class Descriptor { kFpfh, kShot, kCshot };

struct CoarseRegistrationSettings {
  Descriptor descriptor = Descriptor::kFpfh;
  double normal_radius = 0.01;  ///< m; at least half the feature radius (Sec. 3.1.2)
  /// Descriptor support radius (m): FPFH 2 cm, SHOT / CSHOT 3 cm (Sec. 3.1.2-3.1.3).
  double feature_radius = 0.02;
  int sac_samples = 3;                       ///< points per SAC-IA hypothesis
  double min_sample_distance = 0.01;         ///< m, between the sampled source points
  int correspondence_randomness = 10;        ///< pick one of the k nearest descriptors
  int max_iterations = 500;                  ///< SAC-IA hypotheses
  double max_correspondence_distance = 1.0;  ///< m, for scoring hypotheses
  unsigned seed = 1;
  int num_threads = 1;
};

struct SiftSettings {
  double min_scale = 0.002;  ///< m (about the cloud's point spacing)
  int octaves = 4;           ///< Table 3.1 / Lowe
  int scales_per_octave = 5;
  double min_contrast = 5.0;                  ///< intensity units 0-255 (Sec. 3.1.1)
  double max_correspondence_distance = 0.05;  ///< m, ICP between keypoint sets
  int max_iterations = 100;
  int num_threads = 1;
};

RegistrationResult RegisterCoarse(const PointCloud& source, const PointCloud& target,
                                  const std::optional<Eigen::Isometry3d>& pre_guess,
                                  const CoarseRegistrationSettings& settings);

RegistrationResult RegisterSift(const PointCloud& source, const PointCloud& target,
                                const std::optional<Eigen::Isometry3d>& pre_guess,
                                const SiftSettings& settings);

}  // namespace twinbench
