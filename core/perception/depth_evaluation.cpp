#include "core/perception/depth_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace twinbench {

namespace {

[[noreturn]] void Invalid(const std::string& what) {
  throw std::invalid_argument("EvaluateDepth: " + what);
}

bool HasValue(float z) { return std::isfinite(z) && z > 0.0f; }

// Statistics of one bin from its errors (m); `errors` is reordered.
DepthErrorStats Summarize(std::vector<double>& errors, std::size_t pixels, double z_min,
                          double z_max, double predicted) {
  DepthErrorStats s;
  s.z_min = z_min;
  s.z_max = z_max;
  s.pixels = pixels;
  s.valid = errors.size();
  s.predicted = predicted;
  s.invalid_fraction = pixels > 0 ? 1.0 - static_cast<double>(s.valid) / pixels : 0.0;
  if (errors.empty()) return s;
  double sum = 0.0, sum_abs = 0.0, sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_abs += std::abs(e);
    sum_sq += e * e;
  }
  const double n = static_cast<double>(errors.size());
  s.mean_signed = sum / n;
  s.mean_abs = sum_abs / n;
  s.rms = std::sqrt(sum_sq / n);
  for (double& e : errors) e = std::abs(e);
  auto quantile = [&](double q) {
    const std::size_t k = std::min(errors.size() - 1, static_cast<std::size_t>(q * (n - 1) + 0.5));
    std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(k), errors.end());
    return errors[k];
  };
  s.median_abs = quantile(0.5);
  s.p95_abs = quantile(0.95);
  return s;
}

}  // namespace

double StereoDepthResolution(double z, double focal_px, double baseline,
                             double disparity_accuracy) {
  return z * z / (baseline * focal_px) * disparity_accuracy;  // Eq. 2.7
}

DepthEvaluation EvaluateDepth(const cv::Mat& depth_est, const cv::Mat& depth_true,
                              const cv::Mat& mask, double focal_px, double baseline,
                              const DepthEvaluationSettings& settings) {
  if (depth_est.type() != CV_32FC1) Invalid("depth_est must be CV_32FC1 (m)");
  if (depth_true.type() != CV_32FC1) Invalid("depth_true must be CV_32FC1 (m)");
  if (mask.type() != CV_8UC1) Invalid("mask must be CV_8UC1");
  if (depth_est.empty() || depth_true.size() != depth_est.size() ||
      mask.size() != depth_est.size()) {
    Invalid("depth_est (" + std::to_string(depth_est.cols) + "x" + std::to_string(depth_est.rows) +
            "), depth_true (" + std::to_string(depth_true.cols) + "x" +
            std::to_string(depth_true.rows) + ") and mask (" + std::to_string(mask.cols) + "x" +
            std::to_string(mask.rows) + ") must have one non-empty size");
  }
  if (!(focal_px > 0.0) || !(baseline > 0.0)) {
    Invalid("focal_px = " + std::to_string(focal_px) +
            " and baseline = " + std::to_string(baseline) + " must be > 0");
  }
  const std::vector<double>& edges = settings.bin_edges;
  if (edges.size() < 2) Invalid("settings.bin_edges needs at least 2 edges");
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (!(edges[i + 1] > edges[i])) {
      Invalid("settings.bin_edges must increase, got " + std::to_string(edges[i]) + " then " +
              std::to_string(edges[i + 1]));
    }
  }
  if (!(settings.disparity_accuracy > 0.0)) {
    Invalid("settings.disparity_accuracy = " + std::to_string(settings.disparity_accuracy) +
            " px, expected > 0");
  }

  // Signed errors and pixel counts per bin.
  const std::size_t num_bins = edges.size() - 1;
  std::vector<std::vector<double>> errors(num_bins);
  std::vector<std::size_t> pixels(num_bins, 0);
  for (int r = 0; r < depth_est.rows; ++r) {
    const float* est = depth_est.ptr<float>(r);
    const float* truth = depth_true.ptr<float>(r);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < depth_est.cols; ++c) {
      if (!m[c] || !HasValue(truth[c])) continue;
      const double z = truth[c];
      const auto it = std::upper_bound(edges.begin(), edges.end(), z);
      if (it == edges.begin() || it == edges.end()) continue;
      const std::size_t bin = static_cast<std::size_t>(it - edges.begin()) - 1;
      ++pixels[bin];
      if (HasValue(est[c])) errors[bin].push_back(static_cast<double>(est[c]) - z);
    }
  }

  DepthEvaluation out;
  std::vector<double> all_errors;
  std::size_t all_pixels = 0;
  for (std::size_t b = 0; b < num_bins; ++b) {
    all_errors.insert(all_errors.end(), errors[b].begin(), errors[b].end());
    all_pixels += pixels[b];
    const double centre = 0.5 * (edges[b] + edges[b + 1]);
    out.bins.push_back(
        Summarize(errors[b], pixels[b], edges[b], edges[b + 1],
                  StereoDepthResolution(centre, focal_px, baseline, settings.disparity_accuracy)));
  }
  const double centre = 0.5 * (edges.front() + edges.back());
  out.all =
      Summarize(all_errors, all_pixels, edges.front(), edges.back(),
                StereoDepthResolution(centre, focal_px, baseline, settings.disparity_accuracy));
  return out;
}

}  // namespace twinbench
