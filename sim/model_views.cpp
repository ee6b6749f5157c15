#include "sim/model_views.hpp"

#include <cstdio>
#include <stdexcept>

#include "core/perception/filters.hpp"
#include "core/perception/hand_cloud.hpp"
#include "sim/hand_views.hpp"

namespace twinbench {

std::vector<double> ViewSequenceAngles(const std::string& name) {
  std::vector<double> a;
  if (name == "upright") {
    for (int k = -30; k <= 150; k += 10) a.push_back(k);
  } else if (name == "sideways") {
    for (int k = -360; k <= 0; k += 10) a.push_back(k);
  } else {
    throw std::invalid_argument("view sequence '" + name + "': expected upright or sideways");
  }
  return a;
}

std::vector<CapturedView> CaptureViews(const Scenario& scenario, int pose_index,
                                       const std::vector<double>& angles_deg,
                                       std::vector<std::string>* skipped) {
  HandViewRenderer renderer(scenario, /*camera_noise=*/true);
  std::vector<CapturedView> views;
  for (std::size_t k = 0; k < angles_deg.size(); ++k) {
    const double angle = angles_deg[k];
    HandView v;
    try {
      v = renderer.Render(pose_index, angle, 1000 + k);
    } catch (const std::runtime_error& e) {
      if (skipped) skipped->push_back(std::to_string(angle) + " deg: " + e.what());
      continue;
    }
    CapturedView c;
    c.angle_deg = angle;
    c.cloud = ExtractHandCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline,
                               v.held.T_sensor_tcp_fk, scenario.perception)
                  .cloud;
    if (c.cloud.size() < 100) {
      if (skipped) {
        skipped->push_back(std::to_string(angle) + " deg: only " + std::to_string(c.cloud.size()) +
                           " hand points");
      }
      continue;
    }
    cv::Mat depth(v.frame.left_depth.size(), CV_32FC1, cv::Scalar(0));
    v.frame.left_depth.copyTo(depth, v.hand_mask);
    c.exact = CloudFromDepth(depth, v.frame.left_rgb, v.camera);
    if (scenario.perception.voxel_leaf > 0.0) {
      c.exact = VoxelGrid(c.exact, VoxelGridSettings{scenario.perception.voxel_leaf});
    }
    c.exact.pixels.clear();
    c.T_sensor_tcp_fk = v.held.T_sensor_tcp_fk;
    c.T_sensor_tcp_true = v.held.T_sensor_tcp_true;
    views.push_back(std::move(c));
  }
  return views;
}

PointCloud DesignHandModel(const Scenario& scenario, int pose_index,
                           const std::vector<double>& angles_deg, double leaf) {
  HandViewRenderer exact(scenario, /*camera_noise=*/false);
  PointCloud merged;
  for (const double angle : angles_deg) {
    const HandView v = exact.Render(pose_index, angle, 1);
    cv::Mat depth(v.frame.left_depth.size(), CV_32FC1, cv::Scalar(0));
    v.frame.left_depth.copyTo(depth, v.hand_mask);
    PointCloud view = CloudFromDepth(depth, v.frame.left_rgb, v.camera);
    view.pixels.clear();
    Append(merged, Transformed(view, v.held.T_sensor_tcp_true.inverse()));
  }
  return leaf > 0.0 ? VoxelGrid(merged, VoxelGridSettings{leaf}) : merged;
}

}  // namespace twinbench
