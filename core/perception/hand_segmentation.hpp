#pragma once
// The hand's points in a stereo cloud without ground truth: what the robot knows is the FK
// pose of its TCP in the nominal sensor frame (a few mm off the truth) and the hand's size.
// A box in the TCP frame around the hand cuts away background and the forearm; Euclidean
// clustering then drops what lies in the box but is not connected to the hand.

#include <Eigen/Geometry>
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "core/math/field_range.hpp"
#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct HandSegmentationSettings {
  /// The hand's box in the TCP frame (m). TCP on the palm's inner surface, z along the
  /// fingers, -x out of the palm (models/README.md). The twin's right hand spans x
  /// -0.081..0.031 (fingers curled toward -x), y -0.108 (thumb)..0.045, z -0.085 (wrist
  /// adapter)..0.136 (finger tips); the box adds ~1 cm for FK error, except z_min, 5 mm
  /// above the adapter's start: the forearm's flange ends there.
  Eigen::Vector3d box_min = {-0.095, -0.12, -0.080};
  Eigen::Vector3d box_max = {0.045, 0.06, 0.145};
  double cluster_tolerance = 0.005;  ///< m, Euclidean clustering distance
  int min_cluster_size = 20;         ///< points: smaller clusters are dropped
  /// A cluster is the hand's if one of its points lies this close to the TCP (m): the
  /// palm's corners are ~8.5 cm from it, the finger roots ~4.5 cm.
  double keep_radius = 0.06;
  int num_threads = 2;

  /// The scenario keys (perception.segmentation.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Numbers("box_min_m", box_min, AbsAtMost(1));
    f.Numbers("box_max_m", box_max, AbsAtMost(1));
    for (int i = 0; i < 3; ++i) {
      f.Check(box_min[i] < box_max[i],
              "box_min_m must lie below box_max_m on every axis, not on axis " + std::to_string(i));
    }
    f.Number("cluster_tolerance_m", cluster_tolerance, OpenClosed(0, 0.1));
    f.Int("min_cluster_size", min_cluster_size, 1, 1000000);
    f.Number("keep_radius_m", keep_radius, OpenClosed(0, 1));
  }
};

struct HandSegmentationResult {
  PointCloud cloud;              ///< the hand's points, every attribute kept
  std::vector<int> kept;         ///< their indices in the input
  std::size_t in_box = 0;        ///< points inside the box
  std::size_t num_clusters = 0;  ///< clusters of at least min_cluster_size in the box
  std::size_t clusters_kept = 0;
  double ms = 0.0;
};

/// Indices of the points of `cloud_sensor` inside the hand's box (settings.box_min/max in
/// the frame of T_sensor_tcp_fk). Cheap: run it early, before the voxel grid and outlier
/// removal, so that they only see the hand's region. Throws as SegmentHand.
std::vector<int> InHandBox(const PointCloud& cloud_sensor, const Eigen::Isometry3d& T_sensor_tcp_fk,
                           const HandSegmentationSettings& settings = {});

/// Segments the hand from `cloud_sensor` (sensor frame) given the TCP pose the robot
/// believes, T_sensor_tcp_fk. An empty result is reported, not thrown. Throws
/// std::invalid_argument on a malformed cloud (CheckCloud), box_min > box_max, a
/// non-finite pose or settings out of range.
HandSegmentationResult SegmentHand(const PointCloud& cloud_sensor,
                                   const Eigen::Isometry3d& T_sensor_tcp_fk,
                                   const HandSegmentationSettings& settings = {});

/// Quality of a segmentation against the render's hand mask, through the points' pixels.
struct SegmentationQuality {
  std::size_t kept = 0;        ///< points in the segmented cloud
  std::size_t kept_hand = 0;   ///< of those, on a hand pixel
  std::size_t input_hand = 0;  ///< points of the input cloud on a hand pixel
  double precision = 0.0;      ///< kept_hand / kept (0 if nothing kept)
  double recall = 0.0;         ///< kept_hand / input_hand (0 if the input has no hand)
};

/// Precision and recall of `segmented` (a subset of `input`) against `hand_mask` (CV_8UC1,
/// non-zero on the hand), both clouds carrying pixel indices into the mask. Throws
/// std::invalid_argument when a cloud lacks pixels, a pixel lies outside the mask, or the
/// mask is not CV_8UC1.
SegmentationQuality EvaluateSegmentation(const PointCloud& segmented, const PointCloud& input,
                                         const cv::Mat& hand_mask);

}  // namespace twinbench
