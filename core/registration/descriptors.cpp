#include "core/registration/descriptors.hpp"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/shot_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cstring>
#include <limits>

#include "core/registration/kdtree.hpp"

namespace twinbench {

namespace {

using PclPoint = pcl::PointXYZRGB;
using PclCloud = pcl::PointCloud<PclPoint>;

PclCloud::Ptr ToPcl(const PointCloud& cloud) {
  auto out = std::make_shared<PclCloud>();
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PclPoint& q = (*out)[i];
    q.x = cloud.points[i].x();
    q.y = cloud.points[i].y();
    q.z = cloud.points[i].z();
    if (cloud.has_colors()) {
      q.r = cloud.colors[i][0];
      q.g = cloud.colors[i][1];
      q.b = cloud.colors[i][2];
    }
  }
  return out;
}

pcl::PointCloud<pcl::Normal>::Ptr NormalsToPcl(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::Normal& n = (*out)[i];
    n.normal_x = cloud.normals[i].x();
    n.normal_y = cloud.normals[i].y();
    n.normal_z = cloud.normals[i].z();
    n.curvature = 0.0f;
  }
  return out;
}

// Runs one PCL estimator at `keypoints` of `surface` and copies its histograms column-wise.
template <class Estimator, class Signature, int kDim, class Histogram>
Eigen::MatrixXf Describe(Estimator& estimator, const PclCloud::Ptr& surface,
                         const pcl::PointCloud<pcl::Normal>::Ptr& normals,
                         const std::vector<int>& keypoints, double radius, Histogram histogram) {
  auto indices = std::make_shared<pcl::Indices>(keypoints.begin(), keypoints.end());
  estimator.setInputCloud(surface);
  estimator.setIndices(indices);
  estimator.setInputNormals(normals);
  estimator.setSearchMethod(std::make_shared<pcl::search::KdTree<PclPoint>>(false));
  estimator.setRadiusSearch(radius);
  pcl::PointCloud<Signature> out;
  estimator.compute(out);
  Eigen::MatrixXf d(kDim, static_cast<Eigen::Index>(keypoints.size()));
  d.setConstant(std::numeric_limits<float>::quiet_NaN());
  if (out.size() != keypoints.size()) return d;  // PCL refused the input: all NaN
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::memcpy(d.col(static_cast<Eigen::Index>(i)).data(), histogram(out[i]),
                sizeof(float) * kDim);
  }
  return d;
}

}  // namespace

std::vector<Eigen::Vector3f> EstimateNormals(const PointCloud& cloud, double radius,
                                             const Eigen::Vector3f& viewpoint, int num_threads) {
  const PclCloud::Ptr pcl_cloud = ToPcl(cloud);
  pcl::NormalEstimationOMP<PclPoint, pcl::Normal> estimator(num_threads);
  estimator.setInputCloud(pcl_cloud);
  estimator.setSearchMethod(std::make_shared<pcl::search::KdTree<PclPoint>>(false));
  estimator.setRadiusSearch(radius);
  estimator.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  pcl::PointCloud<pcl::Normal> normals;
  estimator.compute(normals);
  std::vector<Eigen::Vector3f> out(
      cloud.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  if (normals.size() != cloud.size()) return out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out[i] = normals[i].getNormalVector3fMap();
  }
  return out;
}

int DescriptorDimension(Descriptor descriptor) {
  switch (descriptor) {
    case Descriptor::kFpfh:
      return 33;
    case Descriptor::kShot:
      return 352;
    case Descriptor::kCshot:
      return 1344;
  }
  return 0;
}

Eigen::MatrixXf ComputeDescriptors(const PointCloud& surface, const std::vector<int>& keypoints,
                                   Descriptor descriptor, double radius, int num_threads) {
  const PclCloud::Ptr pcl_surface = ToPcl(surface);
  const auto normals = NormalsToPcl(surface);
  switch (descriptor) {
    case Descriptor::kFpfh: {
      pcl::FPFHEstimationOMP<PclPoint, pcl::Normal, pcl::FPFHSignature33> e(num_threads);
      return Describe<decltype(e), pcl::FPFHSignature33, 33>(
          e, pcl_surface, normals, keypoints, radius,
          [](const pcl::FPFHSignature33& s) { return s.histogram; });
    }
    case Descriptor::kShot: {
      pcl::SHOTEstimationOMP<PclPoint, pcl::Normal, pcl::SHOT352> e(num_threads);
      return Describe<decltype(e), pcl::SHOT352, 352>(
          e, pcl_surface, normals, keypoints, radius,
          [](const pcl::SHOT352& s) { return s.descriptor; });
    }
    case Descriptor::kCshot: {
      pcl::SHOTColorEstimationOMP<PclPoint, pcl::Normal, pcl::SHOT1344> e(true, true, num_threads);
      return Describe<decltype(e), pcl::SHOT1344, 1344>(
          e, pcl_surface, normals, keypoints, radius,
          [](const pcl::SHOT1344& s) { return s.descriptor; });
    }
  }
  return Eigen::MatrixXf();
}

PointCloud WithNormals(const PointCloud& cloud, double radius, const Eigen::Vector3f& viewpoint,
                       int num_threads) {
  PointCloud out = cloud;
  if (!out.has_normals()) out.normals = EstimateNormals(cloud, radius, viewpoint, num_threads);
  std::vector<int> keep;
  keep.reserve(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out.normals[i].allFinite()) keep.push_back(static_cast<int>(i));
  }
  return keep.size() == out.size() ? out : Subset(out, keep);
}

DescribedPoints DescribeAt(const PointCloud& surface, const std::vector<int>& keypoints,
                           Descriptor descriptor, double radius, int num_threads) {
  // Only keypoints with the 5 support points SHOT's reference frame needs are described
  // (PCL would print a warning for each other one and return NaN).
  constexpr int kMinSupport = 5;
  const KdTree tree(surface.points);
  std::vector<char> ok(keypoints.size(), 0);
  const auto n = static_cast<long>(keypoints.size());
  const float r2 = static_cast<float>(radius * radius);
#pragma omp parallel num_threads(num_threads)
  {
    std::vector<Neighbor> nbrs;
#pragma omp for schedule(static)
    for (long i = 0; i < n; ++i) {
      tree.KNearest(surface.points[keypoints[i]], kMinSupport, nbrs);
      ok[i] = nbrs.size() == static_cast<std::size_t>(kMinSupport) && nbrs.back().sq_distance <= r2;
    }
  }
  std::vector<int> supported;
  for (long i = 0; i < n; ++i) {
    if (ok[i]) supported.push_back(keypoints[i]);
  }
  DescribedPoints out;
  out.descriptors.resize(DescriptorDimension(descriptor), 0);
  if (supported.empty()) return out;
  const Eigen::MatrixXf all =
      ComputeDescriptors(surface, supported, descriptor, radius, num_threads);
  std::vector<Eigen::Index> good;
  for (Eigen::Index i = 0; i < all.cols(); ++i) {
    if (all.col(i).allFinite()) good.push_back(i);
  }
  out.descriptors.resize(all.rows(), static_cast<Eigen::Index>(good.size()));
  for (std::size_t j = 0; j < good.size(); ++j) {
    out.indices.push_back(supported[good[j]]);
    out.descriptors.col(static_cast<Eigen::Index>(j)) = all.col(good[j]);
  }
  return out;
}

}  // namespace twinbench
