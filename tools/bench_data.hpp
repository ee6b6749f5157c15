#pragma once
// Benchmark data made by the twin: a hand model from exact views and a stereo cloud of
// one pose, with the truth that relates them.

#include <Eigen/Geometry>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

struct RegistrationBenchData {
  PointCloud model_tcp;      ///< merged exact views of the hand, TCP frame (~65k points)
  PointCloud source_sensor;  ///< filtered, segmented stereo cloud of pose 0, sensor frame
  Eigen::Isometry3d T_tcp_sensor_true;  ///< the truth: model <- source
  Eigen::Isometry3d H_fk;               ///< the FK pre-guess (Eq. 6.5-6.6)
  /// Diagnostics: source_sensor's points on the render's hand labels (what a perfect
  /// segmentation would keep), and the hand's exact-depth points on the same grid.
  PointCloud source_hand_labels;
  PointCloud source_exact;
  double stereo_ms = 0.0, filters_ms = 0.0;
};

/// Renders the views and the stereo pair of the scenario's first pose (a TCP target).
RegistrationBenchData MakeRegistrationBenchData(const Scenario& scenario);

/// The source part alone: the stereo cloud of pose 0, pass-through, hand segmentation by
/// the FK pose, voxel grid (`leaf` m) and statistical outlier removal (sensor frame).
PointCloud MakeStereoHandCloud(const Scenario& scenario, double leaf,
                               Eigen::Isometry3d* T_sensor_tcp_true = nullptr,
                               Eigen::Isometry3d* T_sensor_tcp_fk = nullptr,
                               double* stereo_ms = nullptr, double* filters_ms = nullptr,
                               PointCloud* hand_labels_only = nullptr,
                               PointCloud* exact_hand = nullptr);

}  // namespace twinbench
