#include "core/registration/sift_keypoints.hpp"

#include <pcl/keypoints/sift_keypoint.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace twinbench {

std::vector<Eigen::Vector3f> SiftKeypoints(const PointCloud& cloud, const SiftSettings& settings) {
  auto input = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  input->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointXYZRGB& q = (*input)[i];
    q.getVector3fMap() = cloud.points[i];
    q.r = cloud.colors[i][0];
    q.g = cloud.colors[i][1];
    q.b = cloud.colors[i][2];
  }
  pcl::SIFTKeypoint<pcl::PointXYZRGB, pcl::PointWithScale> sift;
  sift.setInputCloud(input);
  sift.setScales(static_cast<float>(settings.min_scale), settings.octaves,
                 settings.scales_per_octave);
  sift.setMinimumContrast(static_cast<float>(settings.min_contrast));
  pcl::PointCloud<pcl::PointWithScale> keypoints;
  sift.compute(keypoints);
  std::vector<Eigen::Vector3f> out;
  out.reserve(keypoints.size());
  for (const auto& k : keypoints) out.push_back(k.getVector3fMap());
  return out;
}

}  // namespace twinbench
