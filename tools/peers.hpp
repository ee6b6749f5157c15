#pragma once
// Other libraries' registration, run on the same data as ours for the benchmark only.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct PeerResult {
  std::string name;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  double ms = 0.0;
  bool converged = false;
  int iterations = 0;
};

/// PCL's stock IterativeClosestPoint and GeneralizedIterativeClosestPoint at the thesis's
/// settings (1 m max correspondence distance, GICP epsilon 1e-4 via 20-neighbour
/// covariances) with explicit, tight convergence criteria.
std::vector<PeerResult> RunPclPeers(const PointCloud& source, const PointCloud& target,
                                    const Eigen::Isometry3d& initial);

/// Open3D's point-to-point and point-to-plane ICP; empty when built without Open3D.
std::vector<PeerResult> RunOpen3dPeers(const PointCloud& source, const PointCloud& target,
                                       const Eigen::Isometry3d& initial, int threads);
bool HaveOpen3d();

}  // namespace twinbench
