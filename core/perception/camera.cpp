#include "core/perception/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace twinbench {

Eigen::Vector3f BackProject(const PinholeCamera& camera, int col, int row, double z) {
  const double u = (col - camera.cx) * (1.0 / camera.fx);  // Eq. 2.8
  const double v = (row - camera.cy) * (1.0 / camera.fy);  // Eq. 2.9
  return Eigen::Vector3f(static_cast<float>(z * u), static_cast<float>(z * v),
                         static_cast<float>(z));  // Eq. 2.10
}

PointCloud CloudFromDepth(const cv::Mat& depth, const cv::Mat& rgb, const PinholeCamera& camera,
                          double min_depth, double max_depth) {
  if (depth.type() != CV_32FC1) {
    throw std::invalid_argument("CloudFromDepth: depth must be CV_32FC1 (metres)");
  }
  if (depth.cols != camera.width || depth.rows != camera.height) {
    throw std::invalid_argument("CloudFromDepth: depth is " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + ", the camera " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != depth.size())) {
    throw std::invalid_argument("CloudFromDepth: rgb must be CV_8UC3 of the depth's size");
  }
  PointCloud cloud;
  for (int r = 0; r < depth.rows; ++r) {
    const float* z = depth.ptr<float>(r);
    const cv::Vec3b* c = rgb.empty() ? nullptr : rgb.ptr<cv::Vec3b>(r);
    for (int col = 0; col < depth.cols; ++col) {
      const double zz = z[col];
      if (!std::isfinite(zz) || zz <= 0.0 || zz < min_depth || zz > max_depth) continue;
      cloud.points.push_back(BackProject(camera, col, r, zz));
      if (c) cloud.colors.emplace_back(c[col][0], c[col][1], c[col][2]);
      cloud.pixels.push_back(r * depth.cols + col);
    }
  }
  return cloud;
}

}  // namespace twinbench
