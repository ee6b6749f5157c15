// The only translation unit of tools/ that includes PCL.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <chrono>

#include "tools/peers.hpp"

namespace twinbench {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& c) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->reserve(c.size());
  for (const auto& p : c.points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

template <typename Reg>
PeerResult Run(const std::string& name, Reg& reg, const Eigen::Isometry3d& initial) {
  pcl::PointCloud<pcl::PointXYZ> aligned;
  const auto t0 = std::chrono::steady_clock::now();
  reg.align(aligned, initial.matrix().cast<float>());
  PeerResult r;
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.name = name;
  r.converged = reg.hasConverged();
  r.T_target_source.matrix() = reg.getFinalTransformation().template cast<double>();
  return r;
}

}  // namespace

std::vector<PeerResult> RunPclPeers(const PointCloud& source, const PointCloud& target,
                                    const Eigen::Isometry3d& initial) {
  const auto src = ToPcl(source);
  const auto tgt = ToPcl(target);
  std::vector<PeerResult> out;
  {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.setMaxCorrespondenceDistance(1.0);  // the thesis's d_max
    icp.setMaximumIterations(100);
    icp.setTransformationEpsilon(1e-12);
    icp.setEuclideanFitnessEpsilon(1e-14);
    out.push_back(Run("PCL IterativeClosestPoint", icp, initial));
  }
  {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setInputSource(src);
    gicp.setInputTarget(tgt);
    gicp.setMaxCorrespondenceDistance(1.0);
    gicp.setMaximumIterations(100);
    gicp.setCorrespondenceRandomness(20);
    gicp.setTransformationEpsilon(1e-12);
    gicp.setRotationEpsilon(1e-12);  // PCL's default 2e-3 stops degrees short
    out.push_back(Run("PCL GeneralizedIterativeClosestPoint", gicp, initial));
  }
  return out;
}

}  // namespace twinbench
