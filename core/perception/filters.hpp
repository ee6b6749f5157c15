#pragma once
// Point cloud filters of Sec. 2.2: pass-through (0.7 m), voxel grid (centroid per voxel),
// statistical outlier removal (Eq. 2.11); and Euclidean clustering. The thesis's order,
// voxel grid before outlier removal, is ~5x cheaper (the kNN search runs on fewer points).
//
// Selecting filters (pass-through, outlier removal) keep every attribute, pixel indices
// included. The voxel grid merges points: it averages colours and normals and keeps, per
// voxel, the pixel index of the member nearest the centroid, so image labels can still
// be looked up on a downsampled cloud.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct PassThroughSettings {
  int axis = 2;                                           ///< 0 x, 1 y, 2 z
  double min = -std::numeric_limits<double>::infinity();  ///< m, kept if min <= p <= max
  double max = 0.7;                                       ///< m (Sec. 2.2: cuts the background)
};

/// The points whose coordinate `axis` lies in [min, max]. Throws std::invalid_argument on
/// a malformed cloud (CheckCloud), an axis outside 0-2, or min > max / NaN bounds.
PointCloud PassThrough(const PointCloud& cloud, const PassThroughSettings& settings = {});

struct VoxelGridSettings {
  double leaf_size = 0.002;  ///< m, edge of a cubic voxel; voxels are aligned to the origin
};

/// One point per occupied voxel: the centroid of its points, their mean colour and, if
/// the cloud has normals, their renormalized mean normal (the first member's normal where
/// they cancel). Output order: by voxel (x fastest, then y, then z), deterministic.
/// Throws std::invalid_argument on a malformed cloud or a leaf size <= 0 or so small that
/// the grid's index overflows.
PointCloud VoxelGrid(const PointCloud& cloud, const VoxelGridSettings& settings = {});

struct OutlierRemovalSettings {
  int k = 20;            ///< neighbours per point (the thesis's P_i^k, the point excluded)
  double d_thres = 1.0;  ///< multiples of sigma_k (Eq. 2.11)
  /// Eq. 2.11 as printed also removes points whose mean distance is below
  /// mu_k - d_thres sigma_k; false keeps those (PCL's filter removes only the sparse side).
  bool two_sided = false;
  int num_threads = 2;
};

struct OutlierRemovalResult {
  PointCloud cloud;
  std::vector<int> kept;       ///< indices of the kept points in the input
  double mean_distance = 0.0;  ///< m, mu_k: mean over points of their mean kNN distance
  double stddev = 0.0;         ///< m, sigma_k
  double lower = 0.0;          ///< m, the kept interval of a point's mean distance
  double upper = 0.0;          ///< m
  /// Of the input cloud: each point's k + 1 nearest (itself among them), as searched.
  CloudNeighbors neighbors;
};

/// Statistical outlier removal (Eq. 2.11): a point is kept when the mean distance to its k
/// nearest neighbours lies within mu_k +/- d_thres sigma_k (only the upper bound unless
/// two_sided). Throws std::invalid_argument on a malformed cloud, fewer than k + 1 points,
/// k < 1, d_thres < 0 or num_threads < 1.
OutlierRemovalResult RemoveStatisticalOutliers(const PointCloud& cloud,
                                               const OutlierRemovalSettings& settings = {});

struct EuclideanClusterSettings {
  double tolerance = 0.005;  ///< m, points closer than this join one cluster
  int min_size = 1;          ///< points; smaller clusters are dropped
  int num_threads = 2;       ///< for the neighbour search
};

/// Connected components of the graph "distance < tolerance", as point indices, largest
/// first (ties by smallest index), each sorted ascending. Throws std::invalid_argument on
/// a malformed cloud, tolerance <= 0, min_size < 1 or num_threads < 1.
std::vector<std::vector<int>> EuclideanClusters(const PointCloud& cloud,
                                                const EuclideanClusterSettings& settings = {});

}  // namespace twinbench
