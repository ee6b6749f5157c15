#pragma once
// SIFT keypoints on intensity (Sec. 3.1.1) through pcl::SIFTKeypoint, behind a PCL-free
// interface (the coarse stage's second and last translation unit with PCL). Private to
// twinbench_core.

#include <Eigen/Core>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/coarse_registration.hpp"

namespace twinbench {

/// The 3D SIFT keypoints of a coloured cloud: DoG extrema over `octaves` x
/// `scales_per_octave` Gaussian scales from `min_scale` (Sec. 3.1.1, Table 3.1). The
/// intensity is PCL's for pcl::PointXYZRGB (SIFTKeypointFieldSelector): the luma
/// (299 r + 587 g + 114 b) / 1000 on the 0-255 scale, so `min_contrast` is in the thesis's
/// 0-255 grey levels (5 there). A keypoint is a point of the octave's voxel grid (leaf =
/// the octave's scale), not necessarily a point of the cloud. Single-threaded (PCL's);
/// deterministic. The caller checks the cloud (finite, with colours) and the settings.
std::vector<Eigen::Vector3f> SiftKeypoints(const PointCloud& cloud, const SiftSettings& settings);

}  // namespace twinbench
