#pragma once
// Real stereo cameras (issue 16): lens distortion (OpenCV's plumb-bob k1 k2 p1 p2 k3, or the
// rational model k1 k2 p1 p2 k3 k4 k5 k6) and a right camera that is not exactly parallel
// to the left. Before matching, both images are undistorted and rectified
// (cv::stereoRectify, cv::initUndistortRectifyMap) into a pinhole pair whose right camera
// lies along the left's x; the rectified left frame is the sensor frame turned by
// R_rect_sensor, which the pipeline undoes on the hand cloud. The inverse, DistortImage,
// makes a real camera's image from an ideal one (to test the chain on the twin).

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/perception/camera.hpp"

namespace twinbench {

/// A camera as calibrated: pinhole intrinsics and distortion coefficients.
struct CalibratedCamera {
  PinholeCamera intrinsics;
  std::vector<double> distortion;  ///< empty (none), 5 (plumb-bob) or 8 (rational)
};

struct StereoRectification {
  PinholeCamera camera;   ///< the rectified pair's (both cameras)
  double baseline = 0.0;  ///< m, the right camera along the rectified left's x
  /// p_rect = R_rect_sensor p_sensor: the rectified left frame against the left camera's.
  Eigen::Matrix3d R_rect_sensor = Eigen::Matrix3d::Identity();
  cv::Mat left_x, left_y, right_x, right_y;  ///< remap tables (CV_32FC1)
};

/// The rectification of a calibrated pair; `T_left_right` is the right camera's pose in the
/// left camera's frame. The rectified images keep the size; alpha 0 keeps only valid
/// pixels. Throws std::invalid_argument for a bad size, coefficient count or baseline.
StereoRectification MakeStereoRectification(const CalibratedCamera& left,
                                            const CalibratedCamera& right,
                                            const Eigen::Isometry3d& T_left_right);

/// Both images undistorted and rectified (Lanczos-4).
void Rectify(const StereoRectification& r, const cv::Mat& left, const cv::Mat& right,
             cv::Mat* left_rect, cv::Mat* right_rect);

/// How well a rectified pair is rectified: the vertical offsets |y_left - y_right| of ORB
/// features matched between the two (cross-checked, within 2 px rows of each other or
/// not), median and 95th percentile, px.
struct RectificationError {
  int matches = 0;
  double median_dy = 0.0, p95_dy = 0.0;
};
RectificationError MeasureRectification(const cv::Mat& left_rect, const cv::Mat& right_rect);

/// What a real camera `raw` sees when an ideal pinhole camera `ideal` (no distortion) sees
/// an image, the raw camera turned by R_ideal_raw (p_ideal = R_ideal_raw p_raw) about the
/// same centre: for each raw pixel, where it lies in the ideal image. One per rig.
struct DistortionMap {
  cv::Mat x, y;  ///< CV_32FC1, the raw image's size
};
DistortionMap MakeDistortionMap(const PinholeCamera& ideal, const CalibratedCamera& raw,
                                const Eigen::Matrix3d& R_ideal_raw);

/// The raw camera's image of an ideal one (Lanczos-4); pixels outside it are black.
cv::Mat DistortImage(const cv::Mat& image, const DistortionMap& map);

}  // namespace twinbench
