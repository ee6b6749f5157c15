#include "core/model/view_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace twinbench {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("SelectViews: " + what);
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

}  // namespace

std::size_t SeriesSelection::count() const {
  return static_cast<std::size_t>(std::count(kept.begin(), kept.end(), true));
}

ViewDepths DepthsOf(const PointCloud& cloud_sensor) {
  CheckCloud(cloud_sensor, "DepthsOf");
  if (cloud_sensor.empty()) throw std::invalid_argument("DepthsOf: the cloud is empty");
  ViewDepths d{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const auto& p : cloud_sensor.points) {
    d.min_depth = std::min(d.min_depth, static_cast<double>(p.z()));
    d.max_depth = std::max(d.max_depth, static_cast<double>(p.z()));
  }
  return d;
}

SeriesSelection SelectBySeries(const std::vector<double>& depth,
                               const ThresholdingSettings& settings) {
  const int n = static_cast<int>(depth.size());
  SeriesSelection s;
  s.kept.assign(n, true);
  s.global_min = static_cast<int>(std::min_element(depth.begin(), depth.end()) - depth.begin());
  s.global_max = static_cast<int>(std::max_element(depth.begin(), depth.end()) - depth.begin());
  // Views next to the global extrema are unstable (occlusion peaks); the best view is the
  // least-depth view of what remains, so the global minimum itself is rejected as well.
  for (const int g : {s.global_min, s.global_max}) {
    for (int k = g - settings.extremum_neighbors; k <= g + settings.extremum_neighbors; ++k) {
      if (k >= 0 && k < n) s.kept[k] = false;
    }
  }
  const double lo = depth[s.global_min], hi = depth[s.global_max];
  switch (settings.cut_off) {
    case UpperCutOff::kMean:
      s.cut_off = std::accumulate(depth.begin(), depth.end(), 0.0) / n;
      break;
    case UpperCutOff::kUpperQuartile:
      s.cut_off = Quantile(depth, 0.75);
      break;
    case UpperCutOff::kFraction:
      s.cut_off = lo + settings.fraction * (hi - lo);
      break;
  }
  for (int k = 0; k < n; ++k) {
    if (depth[k] > s.cut_off) s.kept[k] = false;
  }
  // Local extrema of the whole series (strict on one side, as plateaus occur in steps).
  for (int k = 1; k + 1 < n; ++k) {
    if (depth[k] > depth[k - 1] && depth[k] >= depth[k + 1]) s.local_maxima.push_back(k);
    if (depth[k] < depth[k - 1] && depth[k] <= depth[k + 1]) s.local_minima.push_back(k);
  }
  if (s.local_maxima.size() >= 2) {
    for (int k = 0; k < n; ++k) {
      if (k < s.local_maxima.front() || k > s.local_maxima.back()) s.kept[k] = false;
    }
  }
  return s;
}

double NextViewMetric(double depth_x_m, int index_x, double depth_y_m, int index_y) {
  const double dd = 1e3 * (depth_x_m - depth_y_m);
  const double di = static_cast<double>(index_x - index_y);
  return std::sqrt(dd * dd + di * di);
}

std::vector<int> NextBestViewOrder(const std::vector<double>& depth,
                                   const std::vector<int>& subset) {
  std::vector<int> order;
  if (subset.empty()) return order;
  std::vector<int> remaining = subset;
  auto best = std::min_element(remaining.begin(), remaining.end(),
                               [&](int a, int b) { return depth[a] < depth[b]; });
  order.push_back(*best);
  remaining.erase(best);
  while (!remaining.empty()) {
    const int last = order.back();
    auto next = std::min_element(remaining.begin(), remaining.end(), [&](int a, int b) {
      const double ma = NextViewMetric(depth[last], last, depth[a], a);
      const double mb = NextViewMetric(depth[last], last, depth[b], b);
      return ma < mb || (ma == mb && a < b);
    });
    order.push_back(*next);
    remaining.erase(next);
  }
  return order;
}

ViewSelection SelectViews(const std::vector<ViewDepths>& views,
                          const ThresholdingSettings& settings) {
  if (views.size() < 3) Fail("needs at least 3 views, got " + std::to_string(views.size()));
  if (settings.cut_off == UpperCutOff::kFraction &&
      !(settings.fraction > 0.0 && settings.fraction <= 1.0)) {
    Fail("settings.fraction must lie in (0, 1], got " + std::to_string(settings.fraction));
  }
  if (settings.extremum_neighbors < 0) Fail("settings.extremum_neighbors must be >= 0");
  std::vector<double> dmax, dmin;
  for (const auto& v : views) {
    if (!std::isfinite(v.min_depth) || !std::isfinite(v.max_depth)) Fail("a depth is not finite");
    dmax.push_back(v.max_depth);
    dmin.push_back(v.min_depth);
  }
  ViewSelection sel;
  sel.by_max = SelectBySeries(dmax, settings);
  sel.by_min = SelectBySeries(dmin, settings);
  switch (settings.series) {
    case DepthSeries::kLarger:
      sel.used_max = sel.by_max.count() >= sel.by_min.count();
      break;
    case DepthSeries::kMax:
      sel.used_max = true;
      break;
    case DepthSeries::kMin:
      sel.used_max = false;
      break;
  }
  const SeriesSelection& used = sel.used_max ? sel.by_max : sel.by_min;
  for (int k = 0; k < static_cast<int>(views.size()); ++k) {
    if (used.kept[k]) sel.subset.push_back(k);
  }
  sel.order = NextBestViewOrder(sel.used_max ? dmax : dmin, sel.subset);
  return sel;
}

}  // namespace twinbench
