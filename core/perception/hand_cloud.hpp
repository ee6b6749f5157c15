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

/// Where the stereo matcher runs: on the columns of the pair the FK hand box can project into
/// (widened by a margin and, to their left, by the disparity search), or on the whole image.
enum class StereoRegion { kHandBox, kImage };
constexpr StereoRegion kStereoRegions[] = {StereoRegion::kHandBox, StereoRegion::kImage};
/// "hand-box" or "image", as written in scenarios.
const char* StereoRegionName(StereoRegion region);

struct HandCloudSettings {
  StereoMatcherSettings stereo;
  /// Only the box's points are kept, and every point in the box comes from a pixel inside
  /// the box's projection (a convex box in front of the camera projects into the hull of its
  /// corners), so matching the rest of the image is wasted. The margin lets the SGM paths,
  /// which start afresh at the region's border, settle before they reach the box. The
  /// default is the whole image, the thesis's; `default.yaml` uses the box
  /// (scenarios/README.md).
  StereoRegion stereo_region = StereoRegion::kImage;
  int stereo_region_margin = 16;  ///< px around the box's projection
  /// `hand-box`: also only the rows of the box's projection (else every row).
  bool stereo_region_rows = true;
  /// Match the columns near the image's left edge too: where the region lacks the
  /// disparity search's reach on the image's left (HandStereoRegion's `missing_left`; the
  /// whole image lacks all of it), the pair is padded with that many black columns
  /// (ComputeDisparity's pad_left), so a pixel there is matched wherever its match lies in
  /// the right image. Off: OpenCV's matcher leaves the leftmost DisparityReach columns
  /// unmatched (the thesis's). `default.yaml`: on.
  bool stereo_pad_left = false;
  PassThroughSettings pass_through;
  HandSegmentationSettings segmentation;
  double voxel_leaf = 0.002;    ///< m, 0 = no voxel grid (2 mm: the thesis's, Sec. 6.4)
  bool remove_outliers = true;  ///< Eq. 2.11 on the voxelized box
  OutlierRemovalSettings outliers;
  /// OpenMP threads of the window refinement, the outlier removal and the clustering (they
  /// override outliers.num_threads and segmentation.num_threads; not a scenario key: any
  /// count gives the same cloud). A campaign with two workers runs each on one.
  int num_threads = 2;

  /// The scenario keys (perception.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Map("stereo", stereo);
    f.Name("stereo_region", stereo_region, kStereoRegions, &StereoRegionName);
    f.Int("stereo_region_margin_px", stereo_region_margin, 0, 1000);
    f.Bool("stereo_region_rows", stereo_region_rows);
    f.Bool("stereo_pad_left", stereo_pad_left);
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
  PointCloud cloud;  ///< the hand's points, sensor frame, colours and pixels kept
  /// The part of the left image matched (`stereo_region`); the right image is cut alike.
  cv::Rect region;
  /// Black columns the matcher had left of the region (stereo_pad_left).
  int pad_left = 0;
  /// Disparity and depth of the region (region-sized images); the cloud of every valid
  /// pixel of the region, its pixel indices those of the whole image.
  StereoCloudResult stereo;
  /// Points after each stage: valid stereo pixels, pass-through, in the box, voxels,
  /// after outlier removal, in the hand's clusters.
  std::size_t valid = 0, near = 0, in_box = 0, voxels = 0, inliers = 0, hand = 0;
  /// Of `cloud`: each point's nearest neighbours as the outlier removal found them (empty
  /// when it did not run), for the registration's covariances (RegisterFineAndRefine).
  CloudNeighbors neighbors;
  double stereo_ms = 0.0;   ///< matching, depth and cloud
  double filters_ms = 0.0;  ///< everything after it
};

/// The rectangle of the left image (and the right) that ExtractHandCloud matches: the rows
/// (every row without stereo_region_rows) and columns of the FK hand box's projected corners
/// widened by stereo_region_margin plus the matcher's windows (block, sub-pixel and
/// discontinuity radii), and the columns to the left by the disparity reach
/// (DisparityReach), clipped to the image. (Whole rows keep the matcher's row stripes where
/// the whole image has them.) The whole image for
/// StereoRegion::kImage, a box reaching behind the camera or a non-finite pose (which the
/// segmentation then reports). `missing_left` (if given) is set to the columns of the
/// disparity reach the clipping cut off on the image's left: 0 when the region starts a
/// whole reach left of its first column to match, DisparityReach for the whole image.
cv::Rect HandStereoRegion(const PinholeCamera& camera, double baseline,
                          const Eigen::Isometry3d& T_sensor_tcp_fk,
                          const HandCloudSettings& settings = {}, int* missing_left = nullptr);

/// Runs the chain. Images and camera as for StereoCloud; T_sensor_tcp_fk as for
/// SegmentHand. An empty hand is reported (cloud empty), not thrown; outlier removal is
/// skipped when fewer than outliers.k + 1 points are left for it. Throws
/// std::invalid_argument on bad images or settings (naming the field), as the stages do.
HandCloudResult ExtractHandCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                                 const PinholeCamera& camera, double baseline,
                                 const Eigen::Isometry3d& T_sensor_tcp_fk,
                                 const HandCloudSettings& settings = {});

}  // namespace twinbench
