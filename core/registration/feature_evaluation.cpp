#include "core/registration/feature_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/perception/filters.hpp"
#include "core/registration/coarse_matching.hpp"
#include "core/registration/coarse_random.hpp"
#include "core/registration/coarse_sampling.hpp"
#include "core/registration/coarse_stopwatch.hpp"
#include "core/registration/descriptors.hpp"
#include "core/registration/kdtree.hpp"
#include "core/registration/sift_keypoints.hpp"

namespace twinbench {

namespace {

void Check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("EvaluateFeature: " + what);
}

void CheckSettings(const FeatureEvaluationSettings& s) {
  const auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  Check(finite_nonneg(s.leaf_size),
        "settings.leaf_size is " + std::to_string(s.leaf_size) + ", expected >= 0 m");
  Check(std::isfinite(s.feature_radius) && s.feature_radius > 0.0,
        "settings.feature_radius is " + std::to_string(s.feature_radius) + ", expected > 0 m");
  Check(finite_nonneg(s.normal_radius),
        "settings.normal_radius is " + std::to_string(s.normal_radius) + ", expected >= 0 m");
  Check(finite_nonneg(s.noise_sigma),
        "settings.noise_sigma is " + std::to_string(s.noise_sigma) + ", expected >= 0 m");
  Check(finite_nonneg(s.keypoint_spacing),
        "settings.keypoint_spacing is " + std::to_string(s.keypoint_spacing) + ", expected >= 0 m");
  Check(std::isfinite(s.max_threshold) && s.max_threshold > 0.0,
        "settings.max_threshold is " + std::to_string(s.max_threshold) + ", expected > 0 m");
  Check(s.num_thresholds >= 2,
        "settings.num_thresholds is " + std::to_string(s.num_thresholds) + ", expected >= 2");
  Check(s.num_threads >= 1,
        "settings.num_threads is " + std::to_string(s.num_threads) + ", expected >= 1");
  Check(s.viewpoint.allFinite(), "settings.viewpoint is not finite");
  if (s.feature == EvaluatedFeature::kSift) {
    Check(std::isfinite(s.sift.min_scale) && s.sift.min_scale > 0.0,
          "settings.sift.min_scale is " + std::to_string(s.sift.min_scale) + ", expected > 0 m");
    Check(s.sift.octaves >= 1 && s.sift.scales_per_octave >= 1,
          "settings.sift.octaves / scales_per_octave must be >= 1");
    Check(
        std::isfinite(s.sift.min_contrast) && s.sift.min_contrast >= 0.0,
        "settings.sift.min_contrast is " + std::to_string(s.sift.min_contrast) + ", expected >= 0");
  }
}

Descriptor DescriptorOf(EvaluatedFeature f) {
  return f == EvaluatedFeature::kFpfh   ? Descriptor::kFpfh
         : f == EvaluatedFeature::kShot ? Descriptor::kShot
                                        : Descriptor::kCshot;
}

// The points of `cloud` with a finite normal (PCA toward `viewpoint`), and their indices.
struct Surface {
  PointCloud cloud;
  std::vector<int> original_index;
};
Surface NormalSurface(PointCloud cloud, double radius, const Eigen::Vector3f& viewpoint,
                      int threads) {
  cloud.normals = EstimateNormals(cloud, radius, viewpoint, threads);
  Surface s;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.normals[i].allFinite()) s.original_index.push_back(static_cast<int>(i));
  }
  s.cloud = Subset(cloud, s.original_index);
  return s;
}

// Steps 3-5 for SIFT: keypoints in both clouds, each original keypoint's distance to the
// nearest moved one (after the motion).
void MatchSift(const PointCloud& original, const PointCloud& moved, const Eigen::Isometry3f& Tf,
               const FeatureEvaluationSettings& settings, Stopwatch& clock,
               FeatureEvaluationResult& result) {
  std::vector<Eigen::Vector3f> keys_original, keys_moved;
#pragma omp parallel sections num_threads(std::min(settings.num_threads, 2))
  {
#pragma omp section
    keys_original = SiftKeypoints(original, settings.sift);
#pragma omp section
    keys_moved = SiftKeypoints(moved, settings.sift);
  }
  result.times.push_back({"sift keypoints", clock.Lap()});
  result.num_evaluated = keys_original.size();
  result.num_described = keys_moved.size();
  std::vector<double>& distances = result.match_distances;
  distances.assign(keys_original.size(), std::numeric_limits<double>::infinity());
  if (!keys_moved.empty()) {
    const KdTree tree(keys_moved);
    for (std::size_t i = 0; i < keys_original.size(); ++i) {
      const Neighbor nb = tree.Nearest(Tf * keys_original[i]);
      distances[i] = std::sqrt(static_cast<double>(nb.sq_distance));
    }
  }
  result.times.push_back({"matching", clock.Lap()});
}

// Steps 3-5 for a descriptor: normals, descriptors at the evaluated original points (all, or
// a uniform subsample) and at every moved point, each original point's distance to the
// moved point of its nearest descriptor (after the motion).
void MatchDescriptors(const PointCloud& original, const PointCloud& moved,
                      const Eigen::Isometry3f& Tf, const FeatureEvaluationSettings& settings,
                      Stopwatch& clock, FeatureEvaluationResult& result) {
  const int threads = settings.num_threads;
  const Descriptor descriptor = DescriptorOf(settings.feature);
  const double normal_radius =
      settings.normal_radius > 0.0 ? settings.normal_radius : 0.5 * settings.feature_radius;
  const Eigen::Vector3f viewpoint = settings.viewpoint.cast<float>();
  const Surface surface_original = NormalSurface(original, normal_radius, viewpoint, threads);
  const Surface surface_moved = NormalSurface(moved, normal_radius, Tf * viewpoint, threads);
  result.times.push_back({"normals", clock.Lap()});
  const std::vector<int> evaluated =
      UniformSampleIndices(original.points, settings.keypoint_spacing);
  std::vector<int> surface_of(original.size(), -1);
  for (std::size_t j = 0; j < surface_original.original_index.size(); ++j) {
    surface_of[surface_original.original_index[j]] = static_cast<int>(j);
  }
  std::vector<int> queries;
  for (int i : evaluated) {
    if (surface_of[i] >= 0) queries.push_back(surface_of[i]);
  }
  std::vector<int> all_moved(surface_moved.cloud.size());
  for (std::size_t j = 0; j < all_moved.size(); ++j) all_moved[j] = static_cast<int>(j);
  const DescribedPoints d_original =
      DescribeAt(surface_original.cloud, queries, descriptor, settings.feature_radius, threads);
  const DescribedPoints d_moved =
      DescribeAt(surface_moved.cloud, all_moved, descriptor, settings.feature_radius, threads);
  result.times.push_back({"descriptors", clock.Lap()});
  result.num_evaluated = evaluated.size();
  result.num_described = d_original.indices.size();
  std::vector<double>& distances = result.match_distances;
  distances.assign(evaluated.size(), std::numeric_limits<double>::infinity());
  std::vector<int> slot_of(original.size(), -1);
  for (std::size_t e = 0; e < evaluated.size(); ++e) slot_of[evaluated[e]] = static_cast<int>(e);
  if (!d_moved.indices.empty()) {
    const std::vector<int> nearest =
        KNearestDescriptors(d_original.descriptors, d_moved.descriptors, 1, threads);
    for (std::size_t q = 0; q < d_original.indices.size(); ++q) {
      const int i = surface_original.original_index[d_original.indices[q]];
      const int j = surface_moved.original_index[d_moved.indices[nearest[q]]];
      distances[slot_of[i]] = (moved.points[j] - Tf * original.points[i]).norm();
    }
  }
  result.times.push_back({"matching", clock.Lap()});
}

}  // namespace

FeatureEvaluationResult EvaluateFeature(const PointCloud& cloud,
                                        const Eigen::Isometry3d& T_moved_original,
                                        const FeatureEvaluationSettings& settings) {
  CheckSettings(settings);
  CheckCloud(cloud, "EvaluateFeature: cloud");
  Check(!cloud.empty(), "the cloud is empty");
  Check(T_moved_original.matrix().allFinite(), "the motion T_moved_original is not finite");
  const bool sift = settings.feature == EvaluatedFeature::kSift;
  Check(cloud.has_colors() || (settings.feature != EvaluatedFeature::kCshot && !sift),
        "the cloud has no colours, which CSHOT and SIFT need");
  FeatureEvaluationResult result;
  Stopwatch clock;

  // Steps 1-2: the original and its moved, noisy clone, each voxelized on its own grid (as
  // PCL's framework downsamples source and target apart): at a leaf > 0 the two clouds no
  // longer share points, only the surface.
  const auto voxelized = [&](PointCloud c) {
    c.normals.clear();
    c.pixels.clear();
    return settings.leaf_size > 0.0 ? VoxelGrid(c, VoxelGridSettings{settings.leaf_size}) : c;
  };
  const PointCloud original = voxelized(cloud);
  PointCloud moved = voxelized(Transformed(cloud, T_moved_original));
  if (settings.noise_sigma > 0.0) {
    std::mt19937 rng = StreamFor(settings.seed, 0);
    const auto sigma = static_cast<float>(settings.noise_sigma);
    for (auto& p : moved.points) {
      for (int a = 0; a < 3; ++a) p[a] += sigma * static_cast<float>(StandardNormal(rng));
    }
  }
  const Eigen::Isometry3f Tf = T_moved_original.cast<float>();
  if (sift) {
    MatchSift(original, moved, Tf, settings, clock, result);
  } else {
    MatchDescriptors(original, moved, Tf, settings, clock, result);
  }

  // Matching percentage vs correspondence threshold.
  const double n = static_cast<double>(std::max<std::size_t>(1, result.num_evaluated));
  for (int t = 0; t < settings.num_thresholds; ++t) {
    const double threshold = settings.max_threshold * t / (settings.num_thresholds - 1);
    std::size_t correct = 0;
    for (double d : result.match_distances) correct += d <= threshold;
    result.curve.push_back({threshold, result.num_evaluated == 0 ? 0.0 : 100.0 * correct / n});
  }
  return result;
}

}  // namespace twinbench
