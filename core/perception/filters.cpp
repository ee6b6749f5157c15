#include "core/perception/filters.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/perception/neighbor_grid.hpp"

namespace twinbench {

namespace {

// nanoflann's view of the cloud's points.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                        PointsAdaptor, 3, std::uint32_t>;

std::string Num(double v) { return std::to_string(v); }

void CheckThreads(int num_threads, const char* what) {
  if (num_threads < 1) {
    throw std::invalid_argument(std::string(what) + ": settings.num_threads = " +
                                std::to_string(num_threads) + ", expected >= 1");
  }
}

}  // namespace

PointCloud PassThrough(const PointCloud& cloud, const PassThroughSettings& settings) {
  CheckCloud(cloud, "PassThrough");
  if (settings.axis < 0 || settings.axis > 2) {
    throw std::invalid_argument("PassThrough: settings.axis = " + std::to_string(settings.axis) +
                                ", expected 0 (x), 1 (y) or 2 (z)");
  }
  if (std::isnan(settings.min) || std::isnan(settings.max) || settings.min > settings.max) {
    throw std::invalid_argument("PassThrough: settings.min = " + Num(settings.min) +
                                " m, max = " + Num(settings.max) + " m, expected min <= max");
  }
  std::vector<int> kept;
  kept.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double v = cloud.points[i][settings.axis];
    if (v >= settings.min && v <= settings.max) kept.push_back(static_cast<int>(i));
  }
  return Subset(cloud, kept);
}

PointCloud VoxelGrid(const PointCloud& cloud, const VoxelGridSettings& settings) {
  CheckCloud(cloud, "VoxelGrid");
  const double leaf = settings.leaf_size;
  if (!(leaf > 0.0) || !std::isfinite(leaf)) {
    throw std::invalid_argument("VoxelGrid: settings.leaf_size = " + Num(leaf) +
                                " m, expected > 0");
  }
  if (cloud.empty()) return cloud;

  // Integer voxel coordinates floor(p / leaf) and their extent.
  const std::size_t n = cloud.size();
  Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Array3d hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Array3d c = (cloud.points[i].cast<double>().array() / leaf).floor();
    lo = lo.min(c);
    hi = hi.max(c);
  }
  const Eigen::Array3d extent = hi - lo + 1.0;
  if (extent.prod() > 9.0e18 || (hi.abs() > 2.0e9).any() || (lo.abs() > 2.0e9).any()) {
    throw std::invalid_argument("VoxelGrid: settings.leaf_size = " + Num(leaf) +
                                " m is too small for the cloud's extent (voxel index overflow)");
  }
  const std::uint64_t nx = static_cast<std::uint64_t>(extent.x());
  const std::uint64_t ny = static_cast<std::uint64_t>(extent.y());

  // Points sorted by voxel key (x fastest, then y, then z), ties by index.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Array3d c = (cloud.points[i].cast<double>().array() / leaf).floor() - lo;
    const std::uint64_t key =
        (static_cast<std::uint64_t>(c.z()) * ny + static_cast<std::uint64_t>(c.y())) * nx +
        static_cast<std::uint64_t>(c.x());
    order[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());

  // One output point per run of equal keys.
  PointCloud out;
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin + 1;
    while (end < n && order[end].first == order[begin].first) ++end;
    const double count = static_cast<double>(end - begin);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d color = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (std::size_t j = begin; j < end; ++j) {
      const std::uint32_t i = order[j].second;
      sum += cloud.points[i].cast<double>();
      if (cloud.has_colors()) color += cloud.colors[i].cast<double>();
      if (cloud.has_normals()) normal += cloud.normals[i].cast<double>();
    }
    const Eigen::Vector3d centroid = sum / count;
    out.points.push_back(centroid.cast<float>());
    if (cloud.has_colors()) {
      out.colors.push_back((color / count).array().round().cast<std::uint8_t>().matrix());
    }
    if (cloud.has_normals()) {
      const double norm = normal.norm();
      out.normals.push_back(norm > 1e-9 ? (normal / norm).cast<float>().eval()
                                        : cloud.normals[order[begin].second]);
    }
    if (cloud.has_pixels()) {
      // The member nearest the centroid names the voxel's pixel.
      std::uint32_t nearest = order[begin].second;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = begin; j < end; ++j) {
        const double d = (cloud.points[order[j].second].cast<double>() - centroid).squaredNorm();
        if (d < best) {
          best = d;
          nearest = order[j].second;
        }
      }
      out.pixels.push_back(cloud.pixels[nearest]);
    }
    begin = end;
  }
  return out;
}

OutlierRemovalResult RemoveStatisticalOutliers(const PointCloud& cloud,
                                               const OutlierRemovalSettings& settings) {
  const char* what = "RemoveStatisticalOutliers";
  CheckCloud(cloud, what);
  CheckThreads(settings.num_threads, what);
  if (settings.k < 1) {
    throw std::invalid_argument(std::string(what) + ": settings.k = " + std::to_string(settings.k) +
                                ", expected >= 1");
  }
  if (!(settings.d_thres >= 0.0) || !std::isfinite(settings.d_thres)) {
    throw std::invalid_argument(
        std::string(what) + ": settings.d_thres = " + Num(settings.d_thres) + ", expected >= 0");
  }
  const std::size_t n = cloud.size();
  if (n < static_cast<std::size_t>(settings.k) + 1) {
    throw std::invalid_argument(std::string(what) + ": the cloud has " + std::to_string(n) +
                                " points, fewer than k + 1 = " + std::to_string(settings.k + 1));
  }

  // Mean distance of every point to its k nearest neighbours. The k + 1 nearest include a
  // distance 0 (the point itself, or a duplicate of it), so their sum is the sum over k.
  const PointsAdaptor adaptor{cloud.points};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const std::size_t kq = static_cast<std::size_t>(settings.k) + 1;
  std::vector<double> mean_distance(n);
  OutlierRemovalResult result;
  CloudNeighbors& nb = result.neighbors;
  nb.stride = static_cast<int>(kq);
  nb.count.resize(n);
  nb.index.resize(n * kq);
  nb.sq_distance.resize(n * kq);
  nb.bound.resize(n);
#pragma omp parallel num_threads(settings.num_threads)
  {
    std::vector<std::uint32_t> idx(kq);
    std::vector<float> d2(kq);
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t found = tree.knnSearch(cloud.points[i].data(), kq, idx.data(), d2.data());
      double sum = 0.0;
      for (std::size_t j = 0; j < found; ++j) sum += std::sqrt(static_cast<double>(d2[j]));
      mean_distance[i] = sum / settings.k;
      nb.count[i] = static_cast<int>(found);
      for (std::size_t j = 0; j < found; ++j) {
        nb.index[i * kq + j] = static_cast<int>(idx[j]);
        nb.sq_distance[i * kq + j] = d2[j];
      }
      // Every point not found is at least as far as the last one found.
      nb.bound[i] =
          found == n || found == 0 ? std::numeric_limits<float>::infinity() : d2[found - 1];
    }
  }

  // mu_k, sigma_k and the kept interval (Eq. 2.11).
  const double sum = std::accumulate(mean_distance.begin(), mean_distance.end(), 0.0);
  result.mean_distance = sum / n;
  double sq = 0.0;
  for (double d : mean_distance) sq += (d - result.mean_distance) * (d - result.mean_distance);
  result.stddev = n > 1 ? std::sqrt(sq / (n - 1)) : 0.0;
  result.upper = result.mean_distance + settings.d_thres * result.stddev;
  result.lower = settings.two_sided ? result.mean_distance - settings.d_thres * result.stddev
                                    : -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    if (mean_distance[i] >= result.lower && mean_distance[i] <= result.upper) {
      result.kept.push_back(static_cast<int>(i));
    }
  }
  result.cloud = Subset(cloud, result.kept);
  return result;
}

std::vector<std::vector<int>> EuclideanClusters(const PointCloud& cloud,
                                                const EuclideanClusterSettings& settings) {
  const char* what = "EuclideanClusters";
  CheckCloud(cloud, what);
  CheckThreads(settings.num_threads, what);
  if (!(settings.tolerance > 0.0) || !std::isfinite(settings.tolerance)) {
    throw std::invalid_argument(std::string(what) + ": settings.tolerance = " +
                                Num(settings.tolerance) + " m, expected > 0");
  }
  if (settings.min_size < 1) {
    throw std::invalid_argument(std::string(what) + ": settings.min_size = " +
                                std::to_string(settings.min_size) + ", expected >= 1");
  }
  const std::size_t n = cloud.size();
  if (n == 0) return {};

  // Edges closer than the tolerance, each pair once (from the point earlier in the grid's
  // order), found in parallel, per thread; the components do not depend on their order.
  // Cells a little wider than the tolerance: each search scans 3 x 3 x 3 of them.
  const NeighborGrid grid(cloud.points, static_cast<float>(1.001 * settings.tolerance));
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> edges(settings.num_threads);
#pragma omp parallel num_threads(settings.num_threads)
  {
    auto& mine = edges[omp_get_thread_num()];
    std::vector<GridNeighbor> found;
#pragma omp for schedule(dynamic, 512)
    for (std::size_t i = 0; i < n; ++i) {
      grid.WithinAfter(static_cast<int>(i), settings.tolerance, found);
      for (const GridNeighbor& f : found) mine.emplace_back(static_cast<std::uint32_t>(i), f.index);
    }
  }

  // Union-find over the edges; the root of a component is its smallest index.
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& list : edges) {
    for (const auto& [a, b] : list) {
      const std::uint32_t ra = find(a), rb = find(b);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
  }
  std::vector<int> label(n, -1);
  std::vector<std::vector<int>> clusters;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t root = find(static_cast<std::uint32_t>(i));
    if (label[root] < 0) {
      label[root] = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[label[root]].push_back(static_cast<int>(i));
  }
  clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                [&](const std::vector<int>& c) {
                                  return static_cast<int>(c.size()) < settings.min_size;
                                }),
                 clusters.end());
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

}  // namespace twinbench
