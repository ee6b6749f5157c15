#pragma once
// Pinhole camera of a rectified stereo rig (Eq. 2.2-2.5), and depth images to clouds
// (Eq. 2.8-2.10).

#include <opencv2/core.hpp>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

/// Intrinsics in pixels; the same for both cameras of the rectified rig.
struct PinholeCamera {
  int width = 780;
  int height = 580;
  double fx = 732.5, fy = 732.5;
  double cx = 389.5, cy = 289.5;
};

/// The point of pixel (col, row) at depth z (m): (z (col - cx) / fx, z (row - cy) / fy, z)
/// (Eq. 2.8-2.10), as CloudFromDepth computes it.
Eigen::Vector3f BackProject(const PinholeCamera& camera, int col, int row, double z);

/// Back-projects every pixel with a depth in [min_depth, max_depth] (m) to
/// p = (z (u - cx) / fx, z (v - cy) / fy, z) in the camera's optical frame (Eq. 2.8-2.10),
/// with its RGB colour (CV_8UC3, RGB order, may be empty) and pixel index. `depth` is
/// CV_32FC1 in metres; non-finite or non-positive depth means "no measurement".
/// Throws std::invalid_argument on wrong image types or sizes.
PointCloud CloudFromDepth(const cv::Mat& depth, const cv::Mat& rgb, const PinholeCamera& camera,
                          double min_depth = 0.0, double max_depth = 1e9);

}  // namespace twinbench
