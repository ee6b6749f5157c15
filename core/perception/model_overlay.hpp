#pragma once
// The hand model drawn onto a camera image at a pose (the report's pictures of what the
// registration did): each model point projected through the pinhole camera (Eq. 2.2-2.5),
// the nearest point per pixel kept (a z-buffer, so that the model's far side stays hidden),
// shaded by its depth and blended over the image.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/perception/camera.hpp"
#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct ModelOverlay {
  cv::Mat image;   ///< CV_8UC3, the input with the model blended over it
  cv::Mat mask;    ///< CV_8UC1, 255 where the model is drawn
  cv::Rect drawn;  ///< the pixels the model covers (empty when none: the model out of view)
  int pixels = 0;  ///< pixels covered
};

/// Draws `model` (points in the TCP frame, m) at `T_sensor_tcp` onto `rgb` (CV_8UC3): a point
/// p goes to the camera frame as R_rect_sensor (T_sensor_tcp p) (identity for the twin's
/// rectified rig), is projected by `camera` and splatted over `splat` x `splat` pixels; the
/// nearest point of each pixel, shaded from `colour` (the nearest pixel) to half of it (the
/// farthest), is blended over the image by `alpha` in [0, 1]. Points behind
/// the camera or outside the image are skipped. Throws std::invalid_argument on a wrong image
/// type or size.
ModelOverlay DrawModelOverlay(const cv::Mat& rgb, const PinholeCamera& camera,
                              const Eigen::Matrix3d& R_rect_sensor, const PointCloud& model,
                              const Eigen::Isometry3d& T_sensor_tcp, const cv::Vec3b& colour,
                              double alpha = 0.55, int splat = 2);

}  // namespace twinbench
