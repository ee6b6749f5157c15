#include "core/perception/model_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace twinbench {

ModelOverlay DrawModelOverlay(const cv::Mat& rgb, const PinholeCamera& camera,
                              const Eigen::Matrix3d& R_rect_sensor, const PointCloud& model,
                              const Eigen::Isometry3d& T_sensor_tcp, const cv::Vec3b& colour,
                              double alpha, int splat) {
  if (rgb.type() != CV_8UC3 || rgb.cols != camera.width || rgb.rows != camera.height) {
    throw std::invalid_argument("DrawModelOverlay: expected a CV_8UC3 image of the camera's " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                " pixels");
  }
  if (!(alpha >= 0.0 && alpha <= 1.0) || splat < 1) {
    throw std::invalid_argument("DrawModelOverlay: alpha in [0, 1] and splat >= 1");
  }
  // Camera frame = R_rect_sensor * T_sensor_tcp.
  const Eigen::Matrix3d R = R_rect_sensor * T_sensor_tcp.linear();
  const Eigen::Vector3d t = R_rect_sensor * T_sensor_tcp.translation();
  cv::Mat1f depth(rgb.rows, rgb.cols, std::numeric_limits<float>::infinity());
  for (const Eigen::Vector3f& p : model.points) {
    const Eigen::Vector3d c = R * p.cast<double>() + t;
    if (!(c.z() > 1e-6)) continue;
    // Eq. 2.2-2.5: u = fx x / z + cx, v = fy y / z + cy.
    const double u = camera.fx * c.x() / c.z() + camera.cx;
    const double v = camera.fy * c.y() / c.z() + camera.cy;
    const int u0 = static_cast<int>(std::lround(u)) - splat / 2;
    const int v0 = static_cast<int>(std::lround(v)) - splat / 2;
    for (int dv = 0; dv < splat; ++dv) {
      for (int du = 0; du < splat; ++du) {
        const int col = u0 + du, row = v0 + dv;
        if (col < 0 || row < 0 || col >= rgb.cols || row >= rgb.rows) continue;
        float& z = depth(row, col);
        z = std::min(z, static_cast<float>(c.z()));
      }
    }
  }
  // Shaded by depth, so that the surface reads as one: the nearest pixel in `colour`, the
  // farthest at half of it.
  float z_near = std::numeric_limits<float>::infinity(), z_far = 0.0f;
  for (const float z : depth) {
    if (!std::isfinite(z)) continue;
    z_near = std::min(z_near, z);
    z_far = std::max(z_far, z);
  }
  const double span = std::max(1e-6, static_cast<double>(z_far - z_near));
  ModelOverlay out;
  out.image = rgb.clone();
  out.mask = cv::Mat::zeros(rgb.rows, rgb.cols, CV_8UC1);
  int lo_c = rgb.cols, lo_r = rgb.rows, hi_c = -1, hi_r = -1;
  for (int row = 0; row < rgb.rows; ++row) {
    for (int col = 0; col < rgb.cols; ++col) {
      const float z = depth(row, col);
      if (!std::isfinite(z)) continue;
      const double shade = 1.0 - 0.5 * (z - z_near) / span;
      cv::Vec3b& px = out.image.at<cv::Vec3b>(row, col);
      for (int k = 0; k < 3; ++k) {
        px[k] = cv::saturate_cast<uchar>((1.0 - alpha) * px[k] + alpha * shade * colour[k]);
      }
      out.mask.at<uchar>(row, col) = 255;
      ++out.pixels;
      lo_c = std::min(lo_c, col);
      lo_r = std::min(lo_r, row);
      hi_c = std::max(hi_c, col);
      hi_r = std::max(hi_r, row);
    }
  }
  if (out.pixels > 0) out.drawn = cv::Rect(lo_c, lo_r, hi_c - lo_c + 1, hi_r - lo_r + 1);
  return out;
}

}  // namespace twinbench
