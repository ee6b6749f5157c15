#pragma once
// An estimated depth image against the renderer's true depth, binned by true depth, beside
// the stereo depth resolution dz = z^2 / (b f) * dd (Eq. 2.7, Table 2.1).

#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

namespace twinbench {

struct DepthEvaluationSettings {
  /// Bin edges in true depth (m), increasing: bin i holds [edges[i], edges[i+1]).
  std::vector<double> bin_edges = {0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70};
  double disparity_accuracy = 0.5;  ///< px, dd of Eq. 2.7 (the thesis's SGM figure)
};

/// Statistics of |z_est - z_true| (m) over the valid pixels of one bin (or of all).
struct DepthErrorStats {
  double z_min = 0.0, z_max = 0.0;  ///< m, the bin's true-depth range
  std::size_t pixels = 0;           ///< mask pixels with a true depth in the bin
  std::size_t valid = 0;            ///< of those, with an estimate (> 0 and finite)
  double invalid_fraction = 0.0;    ///< 1 - valid / pixels (0 when pixels = 0)
  double mean_signed = 0.0;         ///< m, mean of z_est - z_true (bias)
  double mean_abs = 0.0;            ///< m
  double median_abs = 0.0;          ///< m
  double rms = 0.0;                 ///< m
  double p95_abs = 0.0;             ///< m, 95th percentile of |error|
  double predicted = 0.0;           ///< m, Eq. 2.7 at the bin's centre depth
};

struct DepthEvaluation {
  std::vector<DepthErrorStats> bins;
  DepthErrorStats all;  ///< every mask pixel with a true depth inside the bin edges
};

/// Compares `depth_est` with `depth_true` (both CV_32FC1, metres; <= 0 or non-finite means
/// no value) at the pixels where `mask` (CV_8UC1) is non-zero and the true depth lies in
/// the bins. `focal_px` and `baseline` (m) give Eq. 2.7's prediction. Throws
/// std::invalid_argument on wrong types or sizes, non-increasing edges, or f, b <= 0.
DepthEvaluation EvaluateDepth(const cv::Mat& depth_est, const cv::Mat& depth_true,
                              const cv::Mat& mask, double focal_px, double baseline,
                              const DepthEvaluationSettings& settings = {});

/// Eq. 2.7: dz = z^2 / (b f) * dd (m).
double StereoDepthResolution(double z, double focal_px, double baseline,
                             double disparity_accuracy = 0.5);

}  // namespace twinbench
