#include "core/verification/error_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/math/statistics.hpp"

namespace twinbench {
FitnessRejection RejectByFitness(const std::vector<double>& fitness,
                                 const FitnessRejectionSettings& settings) {
  if (!(settings.band_sigmas > 0.0) || !(settings.min_band > 0.0)) {
    throw std::invalid_argument("RejectByFitness: band_sigmas and min_band must be > 0");
  }
  FitnessRejection r;
  r.kept.assign(fitness.size(), false);
  auto valid = [](double f) { return std::isfinite(f) && f > 0.0; };
  std::vector<double> finite;  // log10 scores
  for (const double f : fitness) {
    if (valid(f)) finite.push_back(std::log10(f));
  }
  if (finite.empty()) {
    r.rejected = static_cast<int>(fitness.size());
    return r;
  }
  const double median = Median(finite);
  std::vector<double> dev;
  for (const double f : finite) dev.push_back(std::abs(f - median));
  r.band = std::max(settings.min_band, settings.band_sigmas * 1.4826 * Median(dev));
  std::size_t best = 0;
  for (const double c : finite) {
    std::size_t n = 0;
    for (const double f : finite) n += std::abs(f - c) <= r.band ? 1 : 0;
    if (n > best || (n == best && c < r.center)) {  // r.center: log10 while searching
      best = n;
      r.center = c;
    }
  }
  const double log_threshold = r.center + r.band;
  r.center = std::pow(10.0, r.center);
  r.threshold = std::pow(10.0, log_threshold);
  for (std::size_t i = 0; i < fitness.size(); ++i) {
    r.kept[i] = valid(fitness[i]) && std::log10(fitness[i]) <= log_threshold;
    r.rejected += r.kept[i] ? 0 : 1;
  }
  return r;
}

std::vector<bool> KeepByPointCount(const std::vector<double>& counts, double min_fraction) {
  if (!(min_fraction >= 0.0 && min_fraction <= 1.0)) {
    throw std::invalid_argument("KeepByPointCount: min_fraction must lie in [0, 1]");
  }
  const double floor = min_fraction * Median(counts);
  std::vector<bool> kept;
  for (const double c : counts) kept.push_back(c >= floor);
  return kept;
}

double SuccessRate(int total, int rejected) {
  return total > 0 ? 100.0 * (total - rejected) / total : 0.0;
}

ErrorBounds BoundsOf(const std::vector<PoseError>& errors, const std::vector<bool>& kept) {
  if (!kept.empty() && kept.size() != errors.size()) {
    throw std::invalid_argument("BoundsOf: one kept flag per error is needed");
  }
  ErrorBounds b;
  std::vector<double> t, r;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!kept.empty() && !kept[i]) continue;
    t.push_back(errors[i].e_t);
    r.push_back(errors[i].e_theta);
  }
  b.count = static_cast<int>(t.size());
  if (t.empty()) return b;
  auto stats = [](const std::vector<double>& v, double* max, double* mean, double* sd) {
    *max = *std::max_element(v.begin(), v.end());
    double s = 0.0;
    for (const double x : v) s += x;
    *mean = s / v.size();
    double q = 0.0;
    for (const double x : v) q += (x - *mean) * (x - *mean);
    *sd = v.size() > 1 ? std::sqrt(q / (v.size() - 1)) : 0.0;
  };
  stats(t, &b.max_e_t, &b.mean_e_t, &b.std_e_t);
  stats(r, &b.max_e_theta, &b.mean_e_theta, &b.std_e_theta);
  return b;
}

}  // namespace twinbench
