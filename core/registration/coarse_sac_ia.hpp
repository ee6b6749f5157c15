#pragma once
// Sample Consensus Initial Alignment (Sec. 3.1.2, after Rusu et al.), our own instead of
// pcl::SampleConsensusInitialAlignment (which draws from the global rand()). Hypothesis i
// draws from its own stream StreamFor(seed, i), hypotheses are scored independently and
// the best is the lowest error, ties to the lower i: the same result for any thread count.
// Private to twinbench_core.

#include <Eigen/Geometry>
#include <vector>

#include "core/registration/kdtree.hpp"

namespace twinbench {

struct SacIaSettings {
  int samples = 3;                    ///< points per hypothesis (step 1)
  double min_sample_distance = 0.01;  ///< m, between the sampled source points (step 1)
  int max_iterations = 500;           ///< hypotheses
  double truncation = 1.0;            ///< m, the error metric's truncation distance (step 3)
  bool include_identity = false;      ///< also score T = I (a pre-guess the source sits at)
  unsigned seed = 1;
  int num_threads = 1;
};

struct SacIaResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool found = false;           ///< some hypothesis was scored
  double error = 0.0;           ///< truncated error of the best hypothesis (see below)
  std::size_t num_inliers = 0;  ///< scoring points within `truncation` under the best
  int iterations = 0;           ///< hypotheses drawn
};

/// The SAC-IA loop. `source_points`: the source keypoints (with descriptors), already in
/// the target's frame up to the unknown motion. `candidates`: row-major, per source
/// keypoint its `k` nearest target keypoints in descriptor space (indices into
/// `target_points`). Each hypothesis: (1) `samples` distinct source keypoints with pairwise
/// distances >= min_sample_distance (halved, as PCL does, after 3 n failed draws in a
/// row); (2) for each one of its k candidates, uniformly; (3) the rigid motion of the
/// pairs (Umeyama / SVD, no scale) and its error: sum over `score_points` of
/// min(d^2 / truncation^2, 1), d = distance of the moved point to its nearest neighbour in
/// `target_tree` (PCL's TruncatedError, written in distance units). Hypotheses whose
/// target picks coincide are skipped (their motion is undetermined).
/// The caller guarantees source_points.size() >= samples and k >= 1.
SacIaResult SampleConsensusInitialAlignment(const std::vector<Eigen::Vector3f>& source_points,
                                            const std::vector<int>& candidates, int k,
                                            const std::vector<Eigen::Vector3f>& target_points,
                                            const std::vector<Eigen::Vector3f>& score_points,
                                            const KdTree& target_tree,
                                            const SacIaSettings& settings);

}  // namespace twinbench
