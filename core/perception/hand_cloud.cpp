#include "core/perception/hand_cloud.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

namespace twinbench {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

HandCloudResult ExtractHandCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                                 const PinholeCamera& camera, double baseline,
                                 const Eigen::Isometry3d& T_sensor_tcp_fk,
                                 const HandCloudSettings& settings) {
  if (!(settings.voxel_leaf >= 0.0)) {
    throw std::invalid_argument("ExtractHandCloud: voxel_leaf must be >= 0, got " +
                                std::to_string(settings.voxel_leaf));
  }
  if (settings.outliers.k < 1) {
    throw std::invalid_argument("ExtractHandCloud: outliers.k must be >= 1, got " +
                                std::to_string(settings.outliers.k));
  }
  HandCloudResult r;
  const auto t0 = std::chrono::steady_clock::now();
  r.stereo = StereoCloud(left_rgb, right_rgb, camera, baseline, settings.stereo);
  r.stereo_ms = MsSince(t0);
  r.valid = r.stereo.cloud.size();

  const auto t1 = std::chrono::steady_clock::now();
  const PointCloud near = PassThrough(r.stereo.cloud, settings.pass_through);
  r.near = near.size();
  PointCloud work = Subset(near, InHandBox(near, T_sensor_tcp_fk, settings.segmentation));
  r.in_box = work.size();
  if (settings.voxel_leaf > 0.0) {
    work = VoxelGrid(work, VoxelGridSettings{settings.voxel_leaf});
  }
  r.voxels = work.size();
  if (settings.remove_outliers && work.size() > static_cast<std::size_t>(settings.outliers.k)) {
    work = RemoveStatisticalOutliers(work, settings.outliers).cloud;
  }
  r.inliers = work.size();
  r.cloud = SegmentHand(work, T_sensor_tcp_fk, settings.segmentation).cloud;
  r.hand = r.cloud.size();
  r.filters_ms = MsSince(t1);
  return r;
}

}  // namespace twinbench
