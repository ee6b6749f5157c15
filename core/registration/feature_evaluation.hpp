#pragma once
// The feature evaluation framework of Sec. 3.1 (PCL's "benchmarking feature descriptor
// algorithms", extended to SHOT / CSHOT, noise and SIFT as the thesis did), as a library:
//   1. the cloud, voxelized at leaf_size (Fig. 3.4-3.7 left: 0-2.5 mm);
//   2. a clone moved by a known rigid motion T and voxelized on its own grid (so at a leaf
//      > 0 it samples the surface at other points), plus seeded zero-mean Gaussian noise
//      (Sec. 3.1.4: SIFT 1-4 mm, descriptors 5-20 % of the search radius);
//   3. features of both (normals by PCA, each cloud's toward its own viewpoint);
//   4. per original point its nearest neighbour in feature space among the clone's points;
//   5. a match is correct when the matched clone point lies within the correspondence
//      threshold of the moved original point, |q_match - T p| <= threshold.
// Matching percentage = correct matches / points evaluated, as a function of the
// threshold (Fig. 3.4-3.8). A point without a finite descriptor counts as a miss.
//
// SIFT keypoints have no descriptor in 3D (Sec. 3.1.1), so for SIFT the match of an
// original keypoint k is the clone's keypoint nearest to T k in space (the
// point-to-point correspondence that ICP on the keypoints uses): the curve is the
// keypoints' repeatability, the share of keypoints found again within the threshold.
//
// The CLI verb and plotting live in tools/; this is the computation only.

#include <Eigen/Geometry>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/coarse_registration.hpp"
#include "core/registration/registration_result.hpp"

namespace twinbench {

enum class EvaluatedFeature { kFpfh, kShot, kCshot, kSift };

struct FeatureEvaluationSettings {
  EvaluatedFeature feature = EvaluatedFeature::kFpfh;
  double leaf_size = 0.0;        ///< m, voxel grid first; 0 = the cloud as given
  double feature_radius = 0.02;  ///< m, descriptor support (Fig. 3.4-3.7 right: 1-5 cm)
  double normal_radius = 0.0;    ///< m; 0 = half the feature radius (Sec. 3.1.2's rule)
  double noise_sigma = 0.0;      ///< m, per coordinate, on the moved clone only
  /// m; > 0 evaluates one original point per cube of this edge only (a uniform subsample,
  /// for speed); the clone is always described at every point. 0 = every point (thesis).
  double keypoint_spacing = 0.0;
  double max_threshold = 0.05;  ///< m, the curve runs from 0 to here
  int num_thresholds = 51;      ///< samples of the curve, evenly spaced, >= 2
  SiftSettings sift;            ///< kSift only (its num_threads is ignored)
  /// Where the cloud was seen from, in its own frame (normals point toward it; the clone's
  /// viewpoint is T * viewpoint). Descriptors only.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  unsigned seed = 1;  ///< the noise stream
  int num_threads = 1;
};

struct MatchingRate {
  double threshold_m;  ///< correspondence threshold (m)
  double percent;      ///< correct matches / points evaluated * 100
};

struct FeatureEvaluationResult {
  std::vector<MatchingRate> curve;  ///< ascending thresholds
  /// Points evaluated: original points (descriptors) or original keypoints (SIFT).
  std::size_t num_evaluated = 0;
  /// Of those, with a finite descriptor (descriptors) / keypoints of the clone (SIFT).
  std::size_t num_described = 0;
  /// Distance |q_match - T p| (m) per evaluated point; +inf for a point without a match.
  std::vector<double> match_distances;
  std::vector<StageTime> times;  ///< "normals", "descriptors" or "sift keypoints", "matching"
};

/// Runs steps 1-5 on `cloud` (with colours for CSHOT and SIFT) moved by
/// `T_moved_original`. Throws std::invalid_argument on a malformed or empty cloud, missing
/// colours, non-finite T or settings out of range. Deterministic for a seed and the same
/// for any thread count.
FeatureEvaluationResult EvaluateFeature(const PointCloud& cloud,
                                        const Eigen::Isometry3d& T_moved_original,
                                        const FeatureEvaluationSettings& settings);

}  // namespace twinbench
