#pragma once
// Coarse registration (Sec. 3.1): local descriptors matched by SAC-IA, one path with the
// descriptor as a parameter (FPFH, SHOT, CSHOT), and SIFT keypoints on intensity followed
// by ICP on the keypoints (Sec. 3.1.1). Every method accepts an optional pre-guess (the
// thesis's H_fk): the source is moved by it first and the method estimates what is left.

#include <Eigen/Geometry>
#include <optional>

#include "core/math/field_range.hpp"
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
  /// m; both clouds are voxelized first (centroids), as the thesis downsampled to 1-2 mm
  /// leaves before describing (Sec. 3.1.2). 0 = use the clouds as given.
  double voxel_leaf = 0.002;
  /// m; descriptors are computed at one point per cube of this edge of the voxelized
  /// cloud (a uniform subsample; the support is still every voxelized point within
  /// feature_radius), which also are the points SAC-IA samples and scores. 0 = every point.
  double keypoint_spacing = 0.005;
  /// Where each cloud was seen from, in that cloud's own frame (m): computed normals are
  /// flipped toward it. The origin is the sensor for a cloud in the sensor frame; a model
  /// in another frame (e.g. the TCP's) needs its sensor position here, or its own normals.
  /// The source's normals are computed and oriented before the pre-guess moves it.
  Eigen::Vector3d source_viewpoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_viewpoint = Eigen::Vector3d::Zero();

  /// The scenario keys (registration.fpfh / shot / cshot.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Number("normal_radius_m", normal_radius, OpenClosed(0, 0.2));
    f.Number("feature_radius_m", feature_radius, OpenClosed(0, 0.2));
    f.Int("sac_samples", sac_samples, 3, 10);
    f.Number("min_sample_distance_m", min_sample_distance, Closed(0, 0.5));
    f.Int("correspondence_randomness", correspondence_randomness, 1, 100);
    f.Int("max_iterations", max_iterations, 1, 1000000);
    f.Number("max_correspondence_distance_m", max_correspondence_distance, OpenClosed(0, 10));
    f.Number("voxel_leaf_m", voxel_leaf, ZeroOr(Closed(1e-4, 0.05)));
    f.Number("keypoint_spacing_m", keypoint_spacing, ZeroOr(Closed(1e-4, 0.1)));
  }
};

struct SiftSettings {
  double min_scale = 0.002;  ///< m (about the cloud's point spacing)
  int octaves = 4;           ///< Table 3.1 / Lowe
  int scales_per_octave = 5;
  double min_contrast = 5.0;                  ///< intensity units 0-255 (Sec. 3.1.1)
  double max_correspondence_distance = 0.05;  ///< m, ICP between keypoint sets
  int max_iterations = 100;
  int num_threads = 1;

  /// The scenario keys (registration.sift.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Number("min_scale_m", min_scale, OpenClosed(0, 0.1));
    f.Int("octaves", octaves, 1, 10);
    f.Int("scales_per_octave", scales_per_octave, 1, 20);
    f.Number("min_contrast", min_contrast, Closed(0, 255));
    f.Number("max_correspondence_distance_m", max_correspondence_distance, OpenClosed(0, 10));
    f.Int("max_iterations", max_iterations, 1, 100000);
  }
};

/// SAC-IA with FPFH / SHOT / CSHOT (Sec. 3.1.2-3.1.3). Steps: both clouds voxelized
/// (voxel_leaf); PCA normals where a cloud has none, flipped toward its viewpoint, in its
/// own frame; the source moved by the pre-guess; descriptors at the uniform keypoints
/// (keypoint_spacing) with the voxelized cloud as support; per source descriptor its
/// correspondence_randomness nearest target descriptors (exact, brute force); SAC-IA
/// (seeded, see coarse_sac_ia.hpp) scored by a truncated error over the source keypoints
/// (truncation = max_correspondence_distance); with a pre-guess, "no change" is a
/// hypothesis too, so the result never scores worse than the guess.
/// Result: T_target_source = T_sac_ia * pre_guess; fitness / inlier_rmse / num_inliers over
/// the voxelized source against the voxelized target within max_correspondence_distance;
/// iterations = hypotheses drawn; times "downsampling", "normals", "descriptors",
/// "matching", "sac-ia". converged = false (with a message) when too few points can be
/// described or no hypothesis has sac_samples inliers. Throws std::invalid_argument on a
/// malformed, empty or non-finite cloud, fewer points than sac_samples, CSHOT without
/// colours, a non-finite pre-guess or settings out of range. Deterministic for a seed, the
/// same for any num_threads.
RegistrationResult RegisterCoarse(const PointCloud& source, const PointCloud& target,
                                  const std::optional<Eigen::Isometry3d>& pre_guess,
                                  const CoarseRegistrationSettings& settings);

/// SIFT keypoints on intensity (Sec. 3.1.1; see sift_keypoints.hpp: PCL's 0-255 luma, so
/// min_contrast is in the thesis's units) of each cloud in its own frame, then
/// point-to-point ICP between the two keypoint sets (RegisterFine, SVD, from the pre-guess
/// or identity, max_correspondence_distance, max_iterations). Local: it needs a start in
/// ICP's basin, which the thesis's H_fk pre-guess gives. fitness / inlier_rmse /
/// num_inliers are ICP's over the keypoints; times "sift keypoints", "keypoint icp";
/// converged = false (with a message) with fewer than 3 keypoints in a cloud or when ICP
/// does not converge. Throws std::invalid_argument on an empty, malformed or colourless
/// cloud, a non-finite pre-guess or settings out of range. Deterministic.
RegistrationResult RegisterSift(const PointCloud& source, const PointCloud& target,
                                const std::optional<Eigen::Isometry3d>& pre_guess,
                                const SiftSettings& settings);

}  // namespace twinbench
