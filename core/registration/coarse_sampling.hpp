#pragma once
// The uniform subsample of the coarse stage (one input point per cell, no PCL): the points
// descriptors are computed at. Deterministic: the output follows the order in which cells
// are first met. Private to twinbench_core. (The voxel grid is perception/filters.hpp's.)

#include <vector>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

/// Indices of one point per occupied cube of edge `spacing` (m): the point nearest the
/// cube's centre (ties: the lower index), like pcl::UniformSampling. spacing <= 0 returns
/// every index.
std::vector<int> UniformSampleIndices(const std::vector<Eigen::Vector3f>& points, double spacing);

}  // namespace twinbench
