#pragma once
// Test data made by the twin itself: the default scenario's pose rendered, and the hand's
// points taken from the renderer's exact depth where the label image says "hand".

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "core/perception/camera.hpp"
#include "core/perception/point_cloud.hpp"

namespace twinbench::test {

struct RenderedHand {
  PinholeCamera camera;
  double baseline = 0.05;
  cv::Mat left_rgb, right_rgb, left_depth, right_depth, left_labels;
  cv::Mat hand_mask;               ///< CV_8UC1, 255 where the left label is a hand body
  PointCloud hand_cloud_sensor;    ///< exact depth, hand pixels only, with colours
  Eigen::Isometry3d T_sensor_tcp;  ///< the true TCP in the true sensor frame
};

/// Renders pose `pose_index` of scenarios/default.yaml (camera noise as in the scenario
/// unless `noise` is false). Cached per (pose, noise) within a test process.
const RenderedHand& RenderDefaultHand(int pose_index = 0, bool noise = true);

/// A cloud of the hand as seen from the default scenario's camera, rotated about the TCP
/// z axis by `angle_deg` (the thesis's "upright" sequence), exact depth, in the TCP frame.
PointCloud HandViewInTcpFrame(double angle_deg);

}  // namespace twinbench::test
