#include "core/perception/hand_segmentation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "core/perception/filters.hpp"

namespace twinbench {

namespace {

[[noreturn]] void Invalid(const char* function, const std::string& what) {
  throw std::invalid_argument(std::string(function) + ": " + what);
}

// Number of the points on a hand pixel; throws on pixels outside the mask.
std::size_t CountHand(const PointCloud& cloud, const cv::Mat& mask, const char* name) {
  if (!cloud.empty() && !cloud.has_pixels()) {
    Invalid("EvaluateSegmentation", std::string(name) + " cloud has no pixel indices");
  }
  const int total = static_cast<int>(mask.total());
  std::size_t hand = 0;
  for (int p : cloud.pixels) {
    if (p < 0 || p >= total) {
      Invalid("EvaluateSegmentation", std::string(name) + " cloud has pixel " + std::to_string(p) +
                                          " outside the " + std::to_string(mask.cols) + "x" +
                                          std::to_string(mask.rows) + " mask");
    }
    hand += mask.data[p] != 0;
  }
  return hand;
}

void CheckInputs(const char* what, const PointCloud& cloud_sensor,
                 const Eigen::Isometry3d& T_sensor_tcp_fk,
                 const HandSegmentationSettings& settings) {
  CheckCloud(cloud_sensor, what);
  if (!T_sensor_tcp_fk.matrix().allFinite()) Invalid(what, "T_sensor_tcp_fk is not finite");
  if (!settings.box_min.allFinite() || !settings.box_max.allFinite() ||
      (settings.box_min.array() > settings.box_max.array()).any()) {
    Invalid(what, "settings.box_min must not exceed settings.box_max on any axis");
  }
  if (!(settings.cluster_tolerance > 0.0) || !std::isfinite(settings.cluster_tolerance)) {
    Invalid(what, "settings.cluster_tolerance = " + std::to_string(settings.cluster_tolerance) +
                      " m, expected > 0");
  }
  if (settings.min_cluster_size < 1 || settings.num_threads < 1) {
    Invalid(what, "settings.min_cluster_size = " + std::to_string(settings.min_cluster_size) +
                      " and num_threads = " + std::to_string(settings.num_threads) +
                      " must be >= 1");
  }
  if (!(settings.keep_radius > 0.0)) {
    Invalid(what,
            "settings.keep_radius = " + std::to_string(settings.keep_radius) + " m, expected > 0");
  }
}

// The points inside the box, as indices and in the TCP frame.
std::vector<int> BoxIndices(const PointCloud& cloud_sensor, const Eigen::Isometry3d& T_sensor_tcp,
                            const HandSegmentationSettings& settings,
                            std::vector<Eigen::Vector3f>* points_tcp) {
  const Eigen::Isometry3f T_tcp_sensor = T_sensor_tcp.inverse().cast<float>();
  const Eigen::Array3f lo = settings.box_min.cast<float>().array();
  const Eigen::Array3f hi = settings.box_max.cast<float>().array();
  std::vector<int> in_box;
  for (std::size_t i = 0; i < cloud_sensor.size(); ++i) {
    const Eigen::Vector3f p = T_tcp_sensor * cloud_sensor.points[i];
    if ((p.array() >= lo).all() && (p.array() <= hi).all()) {
      in_box.push_back(static_cast<int>(i));
      if (points_tcp) points_tcp->push_back(p);
    }
  }
  return in_box;
}

}  // namespace

std::vector<int> InHandBox(const PointCloud& cloud_sensor, const Eigen::Isometry3d& T_sensor_tcp_fk,
                           const HandSegmentationSettings& settings) {
  CheckInputs("InHandBox", cloud_sensor, T_sensor_tcp_fk, settings);
  return BoxIndices(cloud_sensor, T_sensor_tcp_fk, settings, nullptr);
}

HandSegmentationResult SegmentHand(const PointCloud& cloud_sensor,
                                   const Eigen::Isometry3d& T_sensor_tcp_fk,
                                   const HandSegmentationSettings& settings) {
  const char* what = "SegmentHand";
  const auto t0 = std::chrono::steady_clock::now();
  CheckInputs(what, cloud_sensor, T_sensor_tcp_fk, settings);

  // The points inside the box, in the TCP frame.
  PointCloud box_tcp;
  const std::vector<int> in_box =
      BoxIndices(cloud_sensor, T_sensor_tcp_fk, settings, &box_tcp.points);

  // Clusters in the box; those reaching near the TCP are the hand.
  HandSegmentationResult result;
  result.in_box = in_box.size();
  EuclideanClusterSettings cs;
  cs.tolerance = settings.cluster_tolerance;
  cs.min_size = settings.min_cluster_size;
  cs.num_threads = settings.num_threads;
  const std::vector<std::vector<int>> clusters = EuclideanClusters(box_tcp, cs);
  result.num_clusters = clusters.size();
  const float r2 = static_cast<float>(settings.keep_radius * settings.keep_radius);
  for (const auto& cluster : clusters) {
    const bool near = std::any_of(cluster.begin(), cluster.end(),
                                  [&](int j) { return box_tcp.points[j].squaredNorm() <= r2; });
    if (!near) continue;
    ++result.clusters_kept;
    for (int j : cluster) result.kept.push_back(in_box[j]);
  }
  std::sort(result.kept.begin(), result.kept.end());
  result.cloud = Subset(cloud_sensor, result.kept);
  result.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

SegmentationQuality EvaluateSegmentation(const PointCloud& segmented, const PointCloud& input,
                                         const cv::Mat& hand_mask) {
  if (hand_mask.type() != CV_8UC1 || hand_mask.empty()) {
    Invalid("EvaluateSegmentation", "hand_mask must be a non-empty CV_8UC1 image");
  }
  if (!hand_mask.isContinuous()) {
    Invalid("EvaluateSegmentation", "hand_mask must be continuous (not a strided view)");
  }
  SegmentationQuality q;
  q.kept = segmented.size();
  q.kept_hand = CountHand(segmented, hand_mask, "segmented");
  q.input_hand = CountHand(input, hand_mask, "input");
  q.precision = q.kept > 0 ? static_cast<double>(q.kept_hand) / q.kept : 0.0;
  q.recall = q.input_hand > 0 ? static_cast<double>(q.kept_hand) / q.input_hand : 0.0;
  return q;
}

}  // namespace twinbench
