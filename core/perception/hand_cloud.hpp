#pragma once
// The perception chain of ch. 2 in one call: a rectified stereo pair and the TCP pose the
// robot believes (FK) -> the hand's points in the sensor frame. Stereo (Sec. 2.1), the
// pass-through (0.7 m), the FK hand box, the voxel grid, statistical outlier removal
// (Eq. 2.11) and clustering (Sec. 2.2). The box is cut right after the pass-through: the
// voxel grid and the kNN search then see the hand's region only (README.md).

#include <Eigen/Geometry>
#include <cstddef>
#include <opencv2/core.hpp>

#include "core/math/field_range.hpp"
#include "core/perception/camera.hpp"
#include "core/perception/filters.hpp"
#include "core/perception/hand_segmentation.hpp"
#include "core/perception/point_cloud.hpp"
#include "core/perception/stereo.hpp"

namespace twinbench {

struct HandCloudSettings {
  StereoMatcherSettings stereo;
  PassThroughSettings pass_through;
  HandSegmentationSettings segmentation;
  double voxel_leaf = 0.002;    ///< m, 0 = no voxel grid (2 mm: the thesis's, Sec. 6.4)
  bool remove_outliers = true;  ///< Eq. 2.11 on the voxelized box
  OutlierRemovalSettings outliers;

  /// The scenario keys (perception.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Map("stereo", stereo);
    f.Number("pass_through_max_m", pass_through.max, OpenClosed(0, 10));
    f.Number("voxel_leaf_m", voxel_leaf, ZeroOr(Closed(1e-4, 0.05)));
    f.Map("outlier_removal", [this](auto& g) {
      g.Bool("enabled", remove_outliers);
      g.Int("k", outliers.k, 1, 1000);
      g.Number("d_thres", outliers.d_thres, Closed(0, 100));
      g.Bool("two_sided", outliers.two_sided);
    });
    f.Map("segmentation", segmentation);
  }
};

struct HandCloudResult {
  PointCloud cloud;          ///< the hand's points, sensor frame, colours and pixels kept
  StereoCloudResult stereo;  ///< disparity, depth and the whole cloud
  /// Points after each stage: valid stereo pixels, pass-through, in the box, voxels,
  /// after outlier removal, in the hand's clusters.
  std::size_t valid = 0, near = 0, in_box = 0, voxels = 0, inliers = 0, hand = 0;
  double stereo_ms = 0.0;   ///< matching, depth and cloud
  double filters_ms = 0.0;  ///< everything after it
};

/// Runs the chain. Images and camera as for StereoCloud; T_sensor_tcp_fk as for
/// SegmentHand. An empty hand is reported (cloud empty), not thrown; outlier removal is
/// skipped when fewer than outliers.k + 1 points are left for it. Throws
/// std::invalid_argument on bad images or settings (naming the field), as the stages do.
HandCloudResult ExtractHandCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                                 const PinholeCamera& camera, double baseline,
                                 const Eigen::Isometry3d& T_sensor_tcp_fk,
                                 const HandCloudSettings& settings = {});

}  // namespace twinbench
