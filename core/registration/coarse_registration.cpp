#include "core/registration/coarse_registration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/perception/filters.hpp"
#include "core/registration/coarse_matching.hpp"
#include "core/registration/coarse_sac_ia.hpp"
#include "core/registration/coarse_sampling.hpp"
#include "core/registration/coarse_stopwatch.hpp"
#include "core/registration/descriptors.hpp"
#include "core/registration/fine_registration.hpp"
#include "core/registration/kdtree.hpp"
#include "core/registration/sift_keypoints.hpp"

namespace twinbench {

namespace {

[[noreturn]] void Invalid(const std::string& what) { throw std::invalid_argument(what); }

void CheckPositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    Invalid(std::string("RegisterCoarse: settings.") + name + " is " + std::to_string(value) +
            ", expected a finite value > 0");
  }
}
void CheckNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    Invalid(std::string("RegisterCoarse: settings.") + name + " is " + std::to_string(value) +
            ", expected a finite value >= 0");
  }
}
void CheckAtLeast(int value, int min, const char* name) {
  if (value < min) {
    Invalid(std::string("RegisterCoarse: settings.") + name + " is " + std::to_string(value) +
            ", expected >= " + std::to_string(min));
  }
}

void CheckSettings(const CoarseRegistrationSettings& s) {
  CheckPositive(s.normal_radius, "normal_radius");
  CheckPositive(s.feature_radius, "feature_radius");
  CheckAtLeast(s.sac_samples, 3, "sac_samples");
  CheckNonNegative(s.min_sample_distance, "min_sample_distance");
  CheckAtLeast(s.correspondence_randomness, 1, "correspondence_randomness");
  CheckAtLeast(s.max_iterations, 1, "max_iterations");
  CheckPositive(s.max_correspondence_distance, "max_correspondence_distance");
  CheckAtLeast(s.num_threads, 1, "num_threads");
  CheckNonNegative(s.voxel_leaf, "voxel_leaf");
  CheckNonNegative(s.keypoint_spacing, "keypoint_spacing");
  if (!s.source_viewpoint.allFinite() || !s.target_viewpoint.allFinite()) {
    Invalid("RegisterCoarse: settings.source_viewpoint / target_viewpoint must be finite");
  }
}

void CheckInputCloud(const PointCloud& cloud, const char* what,
                     const CoarseRegistrationSettings& s) {
  CheckCloud(cloud, what);
  if (cloud.size() < static_cast<std::size_t>(s.sac_samples)) {
    Invalid(std::string(what) + " has " + std::to_string(cloud.size()) +
            " points, expected at least sac_samples = " + std::to_string(s.sac_samples));
  }
  if (s.descriptor == Descriptor::kCshot && !cloud.has_colors()) {
    Invalid(std::string(what) + " has no colours, which CSHOT describes (Eq. 3.4)");
  }
}

// Fitness of RegistrationResult: mean squared distance over the source points whose
// nearest target point lies within `max_distance`, and the RMS of those distances.
void ScoreFinal(const std::vector<Eigen::Vector3f>& source_points, const KdTree& target,
                const Eigen::Isometry3d& T, double max_distance, int num_threads,
                RegistrationResult& r) {
  // Distances in parallel, summed in order: the same fitness for any thread count.
  const Eigen::Isometry3f Tf = T.cast<float>();
  const auto d_max = static_cast<float>(max_distance);
  const auto size = static_cast<long>(source_points.size());
  std::vector<float> sq(source_points.size());
#pragma omp parallel for num_threads(num_threads) schedule(static)
  for (long i = 0; i < size; ++i) {
    sq[i] = target.Nearest(Tf * source_points[i], d_max).sq_distance;
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (float d2 : sq) {
    if (std::isfinite(d2)) {
      sum += d2;
      ++n;
    }
  }
  r.num_inliers = n;
  if (n > 0) {
    r.fitness = sum / static_cast<double>(n);
    r.inlier_rmse = std::sqrt(r.fitness);
  }
}

}  // namespace

RegistrationResult RegisterCoarse(const PointCloud& source, const PointCloud& target,
                                  const std::optional<Eigen::Isometry3d>& pre_guess,
                                  const CoarseRegistrationSettings& settings) {
  CheckSettings(settings);
  CheckInputCloud(source, "RegisterCoarse: source", settings);
  CheckInputCloud(target, "RegisterCoarse: target", settings);
  if (pre_guess && !pre_guess->matrix().allFinite()) {
    Invalid("RegisterCoarse: the pre-guess is not finite");
  }
  const Eigen::Isometry3d T_guess = pre_guess.value_or(Eigen::Isometry3d::Identity());
  const int threads = settings.num_threads;
  RegistrationResult result;
  Stopwatch clock;

  // Voxel grid (Sec. 3.1.2: descriptors on 1-2 mm leaves).
  const auto voxelize = [&](const PointCloud& c) {
    return settings.voxel_leaf > 0.0 ? VoxelGrid(c, VoxelGridSettings{settings.voxel_leaf}) : c;
  };
  const PointCloud source_voxels = voxelize(source);
  const PointCloud target_voxels = voxelize(target);
  result.times.push_back({"downsampling", clock.Lap()});

  // PCA normals toward each cloud's viewpoint, in the cloud's own frame; then the source
  // is moved by the pre-guess (normals with it).
  const PointCloud source_moved =
      Transformed(WithNormals(source_voxels, settings.normal_radius,
                              settings.source_viewpoint.cast<float>(), threads),
                  T_guess);
  const PointCloud target_normals = WithNormals(target_voxels, settings.normal_radius,
                                                settings.target_viewpoint.cast<float>(), threads);
  result.times.push_back({"normals", clock.Lap()});

  // Descriptors at the uniform keypoints of both clouds.
  const std::vector<int> source_keys =
      UniformSampleIndices(source_moved.points, settings.keypoint_spacing);
  const std::vector<int> target_keys =
      UniformSampleIndices(target_normals.points, settings.keypoint_spacing);
  const DescribedPoints source_desc =
      DescribeAt(source_moved, source_keys, settings.descriptor, settings.feature_radius, threads);
  const DescribedPoints target_desc = DescribeAt(target_normals, target_keys, settings.descriptor,
                                                 settings.feature_radius, threads);
  result.times.push_back({"descriptors", clock.Lap()});

  const auto needed = static_cast<std::size_t>(settings.sac_samples);
  if (source_desc.indices.size() < needed || target_desc.indices.size() < needed) {
    result.message = "RegisterCoarse: too few described points (source " +
                     std::to_string(source_desc.indices.size()) + ", target " +
                     std::to_string(target_desc.indices.size()) + ", need " +
                     std::to_string(needed) + " each): clouds too sparse for feature_radius " +
                     std::to_string(settings.feature_radius) + " m";
    result.T_target_source = T_guess;
    return result;
  }

  // The k most similar target descriptors of every source descriptor (step 2).
  const std::vector<int> candidates =
      KNearestDescriptors(source_desc.descriptors, target_desc.descriptors,
                          settings.correspondence_randomness, threads);
  const int k = static_cast<int>(candidates.size() / source_desc.indices.size());
  result.times.push_back({"matching", clock.Lap()});

  // SAC-IA on the keypoints, scored on every source keypoint against all target voxels.
  std::vector<Eigen::Vector3f> source_points, target_points, score_points;
  for (int i : source_desc.indices) source_points.push_back(source_moved.points[i]);
  for (int i : target_desc.indices) target_points.push_back(target_normals.points[i]);
  for (int i : source_keys) score_points.push_back(source_moved.points[i]);
  const KdTree target_tree(target_normals.points);
  SacIaSettings sac;
  sac.samples = settings.sac_samples;
  sac.min_sample_distance = settings.min_sample_distance;
  sac.max_iterations = settings.max_iterations;
  sac.truncation = settings.max_correspondence_distance;
  sac.include_identity = pre_guess.has_value();
  sac.seed = settings.seed;
  sac.num_threads = threads;
  const SacIaResult best = SampleConsensusInitialAlignment(
      source_points, candidates, k, target_points, score_points, target_tree, sac);
  result.iterations = best.iterations;
  if (best.found) {
    result.T_target_source = best.T_target_source * T_guess;
    ScoreFinal(source_moved.points, target_tree, best.T_target_source,
               settings.max_correspondence_distance, threads, result);
  } else {
    result.T_target_source = T_guess;
  }
  result.times.push_back({"sac-ia", clock.Lap()});

  result.converged = best.found && best.num_inliers >= needed;
  if (!result.converged) {
    result.message = best.found ? "RegisterCoarse: the best SAC-IA hypothesis has " +
                                      std::to_string(best.num_inliers) +
                                      " scoring points within max_correspondence_distance"
                                : "RegisterCoarse: no SAC-IA hypothesis could be formed "
                                  "(every draw picked coinciding target points)";
  }
  return result;
}

RegistrationResult RegisterSift(const PointCloud& source, const PointCloud& target,
                                const std::optional<Eigen::Isometry3d>& pre_guess,
                                const SiftSettings& settings) {
  const auto check = [](bool ok, const std::string& what) {
    if (!ok) Invalid("RegisterSift: " + what);
  };
  check(std::isfinite(settings.min_scale) && settings.min_scale > 0.0,
        "settings.min_scale is " + std::to_string(settings.min_scale) + ", expected > 0 m");
  check(settings.octaves >= 1,
        "settings.octaves is " + std::to_string(settings.octaves) + ", expected >= 1");
  check(settings.scales_per_octave >= 1, "settings.scales_per_octave is " +
                                             std::to_string(settings.scales_per_octave) +
                                             ", expected >= 1");
  check(std::isfinite(settings.min_contrast) && settings.min_contrast >= 0.0,
        "settings.min_contrast is " + std::to_string(settings.min_contrast) + ", expected >= 0");
  check(std::isfinite(settings.max_correspondence_distance) &&
            settings.max_correspondence_distance > 0.0,
        "settings.max_correspondence_distance is " +
            std::to_string(settings.max_correspondence_distance) + ", expected > 0 m");
  check(
      settings.max_iterations >= 1,
      "settings.max_iterations is " + std::to_string(settings.max_iterations) + ", expected >= 1");
  check(settings.num_threads >= 1,
        "settings.num_threads is " + std::to_string(settings.num_threads) + ", expected >= 1");
  for (const auto& [cloud, what] :
       {std::pair<const PointCloud*, const char*>{&source, "source"}, {&target, "target"}}) {
    CheckCloud(*cloud, (std::string("RegisterSift: ") + what).c_str());
    check(!cloud->empty(), std::string(what) + " is empty");
    check(cloud->has_colors(),
          std::string(what) + " has no colours, which SIFT's intensity comes from");
  }
  check(!pre_guess || pre_guess->matrix().allFinite(), "the pre-guess is not finite");
  const Eigen::Isometry3d T_guess = pre_guess.value_or(Eigen::Isometry3d::Identity());
  RegistrationResult result;
  Stopwatch clock;

  // Keypoints of each cloud in its own frame (PCL's SIFT is single-threaded: one cloud
  // per thread).
  PointCloud source_keys, target_keys;
#pragma omp parallel sections num_threads(std::min(settings.num_threads, 2))
  {
#pragma omp section
    source_keys.points = SiftKeypoints(source, settings);
#pragma omp section
    target_keys.points = SiftKeypoints(target, settings);
  }
  result.times.push_back({"sift keypoints", clock.Lap()});
  if (source_keys.size() < 3 || target_keys.size() < 3) {
    result.T_target_source = T_guess;
    result.message = "RegisterSift: too few SIFT keypoints (source " +
                     std::to_string(source_keys.size()) + ", target " +
                     std::to_string(target_keys.size()) + ", need 3 each) at min_contrast " +
                     std::to_string(settings.min_contrast);
    return result;
  }

  // Point-to-point ICP (SVD) between the keypoint sets from the pre-guess (Sec. 3.1.1).
  FineRegistrationSettings icp;
  icp.residual = FineResidual::kPointToPoint;
  icp.max_correspondence_distance = settings.max_correspondence_distance;
  icp.max_iterations = settings.max_iterations;
  icp.num_threads = settings.num_threads;
  RegistrationResult fine = RegisterFine(source_keys, target_keys, T_guess, icp);
  result.times.push_back({"keypoint icp", clock.Lap()});
  result.T_target_source = fine.T_target_source;
  result.converged = fine.converged;
  result.iterations = fine.iterations;
  result.fitness = fine.fitness;
  result.inlier_rmse = fine.inlier_rmse;
  result.num_inliers = fine.num_inliers;
  if (!fine.converged) result.message = "RegisterSift: keypoint ICP: " + fine.message;
  return result;
}

}  // namespace twinbench
