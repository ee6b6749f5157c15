#include "core/perception/point_cloud.hpp"

#include <stdexcept>
#include <string>

namespace twinbench {

void CheckCloud(const PointCloud& cloud, const char* what) {
  const std::size_t n = cloud.size();
  auto bad_size = [&](const char* attr, std::size_t m) {
    throw std::invalid_argument(std::string(what) + ": cloud has " + std::to_string(n) +
                                " points but " + std::to_string(m) + " " + attr);
  };
  if (!cloud.colors.empty() && cloud.colors.size() != n) bad_size("colors", cloud.colors.size());
  if (!cloud.normals.empty() && cloud.normals.size() != n)
    bad_size("normals", cloud.normals.size());
  if (!cloud.pixels.empty() && cloud.pixels.size() != n)
    bad_size("pixel indices", cloud.pixels.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.points[i].allFinite()) {
      throw std::invalid_argument(std::string(what) + ": point " + std::to_string(i) +
                                  " is not finite (NaN or inf)");
    }
  }
}

PointCloud Transformed(const PointCloud& cloud, const Eigen::Isometry3d& T) {
  PointCloud out = cloud;
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (auto& p : out.points) p = Tf * p;
  for (auto& n : out.normals) n = Tf.linear() * n;
  return out;
}

PointCloud Subset(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  out.points.reserve(indices.size());
  for (int i : indices) out.points.push_back(cloud.points[i]);
  if (cloud.has_colors()) {
    out.colors.reserve(indices.size());
    for (int i : indices) out.colors.push_back(cloud.colors[i]);
  }
  if (cloud.has_normals()) {
    out.normals.reserve(indices.size());
    for (int i : indices) out.normals.push_back(cloud.normals[i]);
  }
  if (cloud.has_pixels()) {
    out.pixels.reserve(indices.size());
    for (int i : indices) out.pixels.push_back(cloud.pixels[i]);
  }
  return out;
}

bool CloudNeighbors::HoldsNearest(std::size_t i, int k) const {
  if (k < 1 || i >= count.size() || count[i] < k) return false;
  const float* d = sq_distance.data() + i * static_cast<std::size_t>(stride);
  for (int j = 0; j + 1 < k; ++j) {
    if (!(d[j] < d[j + 1])) return false;
  }
  return d[k - 1] < bound[i] && (count[i] == k || d[k - 1] < d[k]);
}

CloudNeighbors SubsetNeighbors(const CloudNeighbors& neighbors, const std::vector<int>& indices) {
  const std::size_t n = neighbors.size();
  std::vector<int> renumbered(n, -1);
  for (std::size_t j = 0; j < indices.size(); ++j) {
    if (indices[j] < 0 || static_cast<std::size_t>(indices[j]) >= n) {
      throw std::invalid_argument("SubsetNeighbors: index " + std::to_string(indices[j]) +
                                  " outside the " + std::to_string(n) + " points");
    }
    renumbered[indices[j]] = static_cast<int>(j);
  }
  CloudNeighbors out;
  out.stride = neighbors.stride;
  out.count.assign(indices.size(), 0);
  out.index.assign(indices.size() * out.stride, -1);
  out.sq_distance.assign(indices.size() * out.stride, 0.0f);
  out.bound.resize(indices.size());
  for (std::size_t j = 0; j < indices.size(); ++j) {
    const std::size_t from = static_cast<std::size_t>(indices[j]) * neighbors.stride;
    const std::size_t to = j * out.stride;
    int c = 0;
    for (int m = 0; m < neighbors.count[indices[j]]; ++m) {
      const int kept = renumbered[neighbors.index[from + m]];
      if (kept < 0) continue;
      out.index[to + c] = kept;
      out.sq_distance[to + c] = neighbors.sq_distance[from + m];
      ++c;
    }
    out.count[j] = c;
    out.bound[j] = neighbors.bound[indices[j]];
  }
  return out;
}

void Append(PointCloud& cloud, const PointCloud& other) {
  if (cloud.empty()) {
    cloud = other;
    return;
  }
  if (cloud.has_colors() != other.has_colors() || cloud.has_normals() != other.has_normals() ||
      cloud.has_pixels() != other.has_pixels()) {
    throw std::invalid_argument("Append: the clouds carry different attributes");
  }
  cloud.points.insert(cloud.points.end(), other.points.begin(), other.points.end());
  cloud.colors.insert(cloud.colors.end(), other.colors.begin(), other.colors.end());
  cloud.normals.insert(cloud.normals.end(), other.normals.begin(), other.normals.end());
  cloud.pixels.insert(cloud.pixels.end(), other.pixels.begin(), other.pixels.end());
}

}  // namespace twinbench
