#include "tools/bench_data.hpp"

#include <chrono>

#include "core/perception/filters.hpp"
#include "core/perception/hand_segmentation.hpp"
#include "core/perception/stereo.hpp"
#include "sim/hand_views.hpp"
#include "tools/timing.hpp"

namespace twinbench {

PointCloud MakeExactHandModel(const Scenario& scenario, const std::vector<double>& angles_deg,
                              double leaf) {
  HandViewRenderer exact(scenario, /*camera_noise=*/false);
  PointCloud merged;
  for (const double angle : angles_deg) {
    const HandView v = exact.Render(0, angle, 1);
    cv::Mat depth(v.frame.left_depth.size(), CV_32FC1, cv::Scalar(0));
    v.frame.left_depth.copyTo(depth, v.hand_mask);
    PointCloud view = CloudFromDepth(depth, v.frame.left_rgb, v.camera);
    view.pixels.clear();
    Append(merged, Transformed(view, v.held.T_sensor_tcp_true.inverse()));
  }
  VoxelGridSettings grid;
  grid.leaf_size = leaf;
  return VoxelGrid(merged, grid);
}

PointCloud MakeStereoHandCloud(const Scenario& scenario, double leaf,
                               Eigen::Isometry3d* T_sensor_tcp_true,
                               Eigen::Isometry3d* T_sensor_tcp_fk, double* stereo_ms,
                               double* filters_ms) {
  HandViewRenderer noisy(scenario, /*camera_noise=*/true);
  const HandView v = noisy.Render(0, 0.0, 11);
  const auto t0 = std::chrono::steady_clock::now();
  const StereoCloudResult stereo =
      StereoCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline);
  const auto t1 = std::chrono::steady_clock::now();
  // Pass-through, the FK hand box, voxel grid, outlier removal, then clustering: the box
  // first keeps the chain within its time budget (core/perception/README.md).
  const PointCloud near = PassThrough(stereo.cloud);
  const PointCloud boxed = Subset(near, InHandBox(near, v.held.T_sensor_tcp_fk));
  VoxelGridSettings grid;
  grid.leaf_size = leaf;
  const PointCloud voxels = leaf > 0.0 ? VoxelGrid(boxed, grid) : boxed;
  const PointCloud clean = RemoveStatisticalOutliers(voxels, {}).cloud;
  PointCloud out = SegmentHand(clean, v.held.T_sensor_tcp_fk).cloud;
  const auto t2 = std::chrono::steady_clock::now();
  if (stereo_ms) *stereo_ms = Ms(t0, t1);
  if (filters_ms) *filters_ms = Ms(t1, t2);
  if (T_sensor_tcp_true) *T_sensor_tcp_true = v.held.T_sensor_tcp_true;
  if (T_sensor_tcp_fk) *T_sensor_tcp_fk = v.held.T_sensor_tcp_fk;
  return out;
}

RegistrationBenchData MakeRegistrationBenchData(const Scenario& scenario) {
  RegistrationBenchData data;
  data.model_tcp = MakeExactHandModel(scenario, {-40.0, -20.0, 0.0, 20.0, 40.0}, 0.001);
  Eigen::Isometry3d T_true, T_fk;
  data.source_sensor =
      MakeStereoHandCloud(scenario, 0.0015, &T_true, &T_fk, &data.stereo_ms, &data.filters_ms);
  data.T_tcp_sensor_true = T_true.inverse();
  data.H_fk = T_fk.inverse();
  return data;
}

}  // namespace twinbench
