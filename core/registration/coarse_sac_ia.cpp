#include "core/registration/coarse_sac_ia.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "core/registration/coarse_random.hpp"

namespace twinbench {

namespace {

struct Hypothesis {
  double error = std::numeric_limits<double>::infinity();
  int iteration = -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  bool Better(double e, int i) const { return e < error || (e == error && i < iteration); }
};

// Step 1: `n` distinct indices into `points` with pairwise distances >= d_min.
void SelectSamples(const std::vector<Eigen::Vector3f>& points, int n, double d_min,
                   std::mt19937& rng, std::vector<int>& out) {
  out.clear();
  const auto size = static_cast<std::uint32_t>(points.size());
  float d_min_sq = static_cast<float>(d_min * d_min);
  std::size_t failures = 0;
  while (static_cast<int>(out.size()) < n) {
    const int i = static_cast<int>(UniformIndex(rng, size));
    bool ok = true;
    for (int j : out) {
      if (j == i || (points[i] - points[j]).squaredNorm() < d_min_sq) {
        ok = false;
        break;
      }
    }
    if (ok) {
      out.push_back(i);
      failures = 0;
    } else if (++failures >= 3 * points.size()) {
      d_min_sq *= 0.25f;  // d_min halved
      failures = 0;
    }
  }
}

// Step 3's error of T, abandoned (returning +inf) once it exceeds `bound`.
double TruncatedError(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3f>& score_points,
                      const KdTree& tree, double truncation, double bound,
                      std::size_t* num_inliers) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  const auto t = static_cast<float>(truncation);
  const double inv_t2 = 1.0 / (truncation * truncation);
  double error = 0.0;
  std::size_t inliers = 0;
  for (const auto& p : score_points) {
    const Neighbor nb = tree.Nearest(Tf * p, t);
    if (nb.index >= 0) {
      error += std::min(1.0, static_cast<double>(nb.sq_distance) * inv_t2);
      ++inliers;
    } else {
      error += 1.0;
    }
    if (error > bound) return std::numeric_limits<double>::infinity();
  }
  if (num_inliers != nullptr) *num_inliers = inliers;
  return error;
}

}  // namespace

SacIaResult SampleConsensusInitialAlignment(const std::vector<Eigen::Vector3f>& source_points,
                                            const std::vector<int>& candidates, int k,
                                            const std::vector<Eigen::Vector3f>& target_points,
                                            const std::vector<Eigen::Vector3f>& score_points,
                                            const KdTree& target_tree,
                                            const SacIaSettings& settings) {
  SacIaResult result;
  const int n = settings.samples;
  const int first = settings.include_identity ? -1 : 0;
  Hypothesis best;

#pragma omp parallel num_threads(settings.num_threads)
  {
    Hypothesis local;
    std::vector<int> samples, picks(n);
    Eigen::Matrix3Xd src(3, n), dst(3, n);
#pragma omp for schedule(dynamic, 4) nowait
    for (int it = first; it < settings.max_iterations; ++it) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      if (it >= 0) {
        std::mt19937 rng = StreamFor(settings.seed, static_cast<std::uint64_t>(it));
        SelectSamples(source_points, n, settings.min_sample_distance, rng, samples);
        // Step 2: one of the k most similar target descriptors per sample.
        bool distinct = true;
        for (int s = 0; s < n; ++s) {
          picks[s] = candidates[static_cast<std::size_t>(samples[s]) * k +
                                UniformIndex(rng, static_cast<std::uint32_t>(k))];
          for (int r = 0; r < s; ++r) distinct = distinct && picks[r] != picks[s];
        }
        if (!distinct) continue;
        // Step 3: the rigid motion of the pairs.
        for (int s = 0; s < n; ++s) {
          src.col(s) = source_points[samples[s]].cast<double>();
          dst.col(s) = target_points[picks[s]].cast<double>();
        }
        T.matrix() = Eigen::umeyama(src, dst, false);
        if (!T.matrix().allFinite()) continue;
      }
      const double e =
          TruncatedError(T, score_points, target_tree, settings.truncation, local.error, nullptr);
      if (local.Better(e, it)) local = {e, it, T};
    }
#pragma omp critical(twinbench_sac_ia)
    {
      if (best.Better(local.error, local.iteration)) best = local;
    }
  }

  result.iterations = settings.max_iterations;
  if (!std::isfinite(best.error)) return result;  // no hypothesis scored
  result.found = true;
  result.T_target_source = best.T;
  result.error = TruncatedError(best.T, score_points, target_tree, settings.truncation,
                                std::numeric_limits<double>::infinity(), &result.num_inliers);
  return result;
}

}  // namespace twinbench
