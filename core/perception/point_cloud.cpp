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
