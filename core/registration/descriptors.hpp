#pragma once
// Normals and local descriptors through PCL, behind a PCL-free interface (the only
// translation unit of the coarse stage that includes PCL's features). Private to
// twinbench_core.

#include <Eigen/Core>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/coarse_registration.hpp"

namespace twinbench {

/// PCA normals (Sec. 3.1.2, PlanePCA): the smallest principal axis of the neighbours within
/// `radius` (m), flipped to point toward `viewpoint` (same frame as the points: the sensor
/// origin for a cloud in the sensor frame). A point with fewer than 3 neighbours gets a
/// NaN normal. pcl::NormalEstimationOMP; the same result for any thread count.
std::vector<Eigen::Vector3f> EstimateNormals(const PointCloud& cloud, double radius,
                                             const Eigen::Vector3f& viewpoint, int num_threads);

/// Length of a descriptor: FPFH 33 (Sec. 3.1.2), SHOT 352 (PCL's SHOT352; the thesis's
/// "358" is not PCL's size), CSHOT 1344 (Sec. 3.1.3).
int DescriptorDimension(Descriptor descriptor);

/// Descriptors of `surface` (points, normals, and colours for CSHOT) at the surface points
/// `keypoints`, with all surface points within `radius` (m) as support: one column
/// (DescriptorDimension rows) per keypoint, NaN where PCL could not describe the point
/// (too few neighbours, no local reference frame). FPFHEstimationOMP (Eq. 3.1-3.2),
/// SHOTEstimationOMP (Eq. 3.3), SHOTColorEstimationOMP (Eq. 3.4); the same result for any
/// thread count. The caller checks sizes and finiteness.
Eigen::MatrixXf ComputeDescriptors(const PointCloud& surface, const std::vector<int>& keypoints,
                                   Descriptor descriptor, double radius, int num_threads);

/// `cloud` with normals: its own if it has them, else EstimateNormals(radius, viewpoint);
/// points whose normal is not finite are dropped (PCL's descriptors need finite normals).
PointCloud WithNormals(const PointCloud& cloud, double radius, const Eigen::Vector3f& viewpoint,
                       int num_threads);

/// The keypoints that got a finite descriptor: their indices into the surface and their
/// descriptors (one column each).
struct DescribedPoints {
  std::vector<int> indices;
  Eigen::MatrixXf descriptors;
};
DescribedPoints DescribeAt(const PointCloud& surface, const std::vector<int>& keypoints,
                           Descriptor descriptor, double radius, int num_threads);

}  // namespace twinbench
