#pragma once
// The view sequences of Ch. 4 captured on the twin: the hand turned about its TCP z axis
// in steps, each view a filtered stereo cloud of the hand (the scenario's perception
// chain) with the joint data's FK pose and the twin's truth.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

struct CapturedView {
  double angle_deg = 0.0;  ///< turn about the TCP z axis of the base pose
  PointCloud cloud;        ///< the hand's stereo points, sensor frame
  PointCloud exact;        ///< the hand's exact-depth points (truth), same frame
  Eigen::Isometry3d T_sensor_tcp_fk = Eigen::Isometry3d::Identity();    ///< by FK
  Eigen::Isometry3d T_sensor_tcp_true = Eigen::Isometry3d::Identity();  ///< the truth
};

/// "upright": -30..150 deg in 10 deg steps (19 views); "sideways": -360..0 deg (37 views).
/// Throws std::invalid_argument for another name.
std::vector<double> ViewSequenceAngles(const std::string& name);

/// Renders pose `pose_index` of the scenario turned by each angle. A view whose pose the arm
/// cannot reach or whose hand cloud is empty is left out and named in `skipped`.
std::vector<CapturedView> CaptureViews(const Scenario& scenario, int pose_index,
                                       const std::vector<double>& angles_deg,
                                       std::vector<std::string>* skipped);

/// The hand's design geometry in its TCP frame, as a cloud: what a CAD model of the hand
/// gives. Here the twin's own hand (nominal shape; the injected errors are in joints, links
/// and mountings, not in the hand) rendered noise-free from `angles_deg` about the TCP z of
/// pose `pose_index` and placed by the true TCP pose, merged on a `leaf` m grid.
PointCloud DesignHandModel(const Scenario& scenario, int pose_index,
                           const std::vector<double>& angles_deg, double leaf);

}  // namespace twinbench
