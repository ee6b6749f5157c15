#include "core/model/visibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/math/statistics.hpp"
#include "core/registration/kdtree.hpp"

namespace twinbench {
namespace {

// Range (m) per pixel, +inf where empty; pixel (row, col) from elevation and azimuth.
struct ZBuffer {
  int size = 0;
  std::vector<double> range;
};

ZBuffer Project(const PointCloud& cloud, const VisibilitySettings& s) {
  const double res = s.resolution_deg * M_PI / 180.0;
  const double half = s.half_fov_deg * M_PI / 180.0;
  ZBuffer z;
  z.size = static_cast<int>(std::ceil(2.0 * half / res));
  z.range.assign(static_cast<std::size_t>(z.size) * z.size,
                 std::numeric_limits<double>::infinity());
  for (const auto& pf : cloud.points) {
    const Eigen::Vector3d p = pf.cast<double>();
    if (p.z() <= 0.0) continue;
    const double az = std::atan2(p.x(), p.z());
    const double el = std::atan2(p.y(), std::hypot(p.x(), p.z()));
    const int col = static_cast<int>(std::floor((az + half) / res));
    const int row = static_cast<int>(std::floor((el + half) / res));
    if (col < 0 || row < 0 || col >= z.size || row >= z.size) continue;
    double& r = z.range[static_cast<std::size_t>(row) * z.size + col];
    r = std::min(r, p.norm());
  }
  return z;
}

}  // namespace

VisibilityConsistency CompareVisibility(const PointCloud& registered, const PointCloud& reference,
                                        const VisibilitySettings& settings) {
  CheckCloud(registered, "CompareVisibility: registered");
  CheckCloud(reference, "CompareVisibility: reference");
  if (registered.empty() || reference.empty()) {
    throw std::invalid_argument("CompareVisibility: a model is empty");
  }
  if (!(settings.resolution_deg > 0.0) || !(settings.half_fov_deg > 0.0) ||
      settings.half_fov_deg >= 90.0 || !(settings.consistency_tolerance > 0.0)) {
    throw std::invalid_argument("CompareVisibility: resolution_deg and half_fov_deg out of range");
  }
  const ZBuffer y = Project(registered, settings);
  const ZBuffer x = Project(reference, settings);
  VisibilityConsistency v;
  double sum_sq = 0.0;
  std::size_t both = 0, off = 0;
  std::vector<double> diffs;
  for (std::size_t i = 0; i < y.range.size(); ++i) {
    if (std::isfinite(x.range[i])) ++v.reference_pixels;
    if (!std::isfinite(y.range[i])) continue;
    ++v.registered_pixels;
    if (!std::isfinite(x.range[i])) {
      ++v.out_of_bounds;
      continue;
    }
    const double d = x.range[i] - y.range[i];
    sum_sq += d * d;
    ++both;
    diffs.push_back(std::abs(d));
    if (std::abs(d) > settings.consistency_tolerance) ++off;
  }
  v.out_of_bounds_percent = v.registered_pixels
                                ? 100.0 * v.out_of_bounds / static_cast<double>(v.registered_pixels)
                                : 0.0;
  v.zbuffer_mse = both ? sum_sq / static_cast<double>(both) : 0.0;
  v.zbuffer_rms = std::sqrt(v.zbuffer_mse);
  v.zbuffer_median = Median(diffs);
  v.inconsistent_percent = v.registered_pixels ? 100.0 * (v.out_of_bounds + off) /
                                                     static_cast<double>(v.registered_pixels)
                                               : 0.0;
  const KdTree tree(reference.points);
  double sq = 0.0;
  std::vector<double> dist;
  for (const auto& p : registered.points) {
    const double d2 = tree.Nearest(p).sq_distance;
    sq += d2;
    dist.push_back(std::sqrt(d2));
  }
  v.rms_3d = std::sqrt(sq / static_cast<double>(registered.size()));
  v.median_3d = Median(dist);
  return v;
}

}  // namespace twinbench
