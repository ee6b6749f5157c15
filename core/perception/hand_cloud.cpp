#include "core/perception/hand_cloud.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace twinbench {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* StereoRegionName(StereoRegion region) {
  return region == StereoRegion::kHandBox ? "hand-box" : "image";
}

cv::Rect HandStereoRegion(const PinholeCamera& camera, double baseline,
                          const Eigen::Isometry3d& T_sensor_tcp_fk,
                          const HandCloudSettings& settings, int* missing_left) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  const int reach = DisparityReach(camera, baseline, settings.stereo);
  if (missing_left) *missing_left = reach;
  if (settings.stereo_region == StereoRegion::kImage || !T_sensor_tcp_fk.matrix().allFinite()) {
    return image;
  }
  const Eigen::Vector3d& lo = settings.segmentation.box_min;
  const Eigen::Vector3d& hi = settings.segmentation.box_max;
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                                 i & 4 ? hi.z() : lo.z());
    const Eigen::Vector3d p = T_sensor_tcp_fk * corner;
    if (!(p.z() > 1e-3)) return image;  // behind the camera: its projection is unbounded
    const double u = camera.fx * p.x() / p.z() + camera.cx;  // Eq. 2.2
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    u0 = std::min(u0, u), u1 = std::max(u1, u);
    v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const StereoMatcherSettings& st = settings.stereo;
  const int margin = settings.stereo_region_margin + st.block_size / 2 + st.subpixel_radius +
                     (st.discontinuity_jump > 0.0 ? st.discontinuity_radius : 0);
  // Whole pixels only, so that the region's camera keeps the image's exact geometry. The
  // columns of the box, and its rows unless `stereo_region_rows` is off: OpenCV's 3-way
  // SGBM cuts the image into row stripes, each with its own top-down paths, at seams set by
  // the image's height, so a region with fewer rows moves them (on the default pose 0.4 %
  // of the box's stereo points changed, against 1 of 55728 with whole columns).
  const double big = 1e6;  // projections far outside the image clip to it
  auto lower = [&](double x) { return static_cast<int>(std::floor(std::clamp(x, -big, big))); };
  auto upper = [&](double x) { return static_cast<int>(std::ceil(std::clamp(x, -big, big))); };
  const int x0 = lower(u0) - margin - reach, x1 = upper(u1) + margin + 1;
  const int y0 = settings.stereo_region_rows ? lower(v0) - margin : 0;
  const int y1 = settings.stereo_region_rows ? upper(v1) + margin + 1 : camera.height;
  const cv::Rect region = cv::Rect(x0, y0, x1 - x0, y1 - y0) & image;
  // Too narrow to hold a match, or too low for the SGM paths' margin (the box is off the
  // image's side): the whole image, whose cloud then has no point in the box.
  if (region.width <= reach + 1 || region.height < 2 * margin) return image;
  if (missing_left) *missing_left = std::clamp(-x0, 0, reach);
  return region;
}

HandCloudResult ExtractHandCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                                 const PinholeCamera& camera, double baseline,
                                 const Eigen::Isometry3d& T_sensor_tcp_fk,
                                 const HandCloudSettings& settings) {
  if (!(settings.voxel_leaf >= 0.0)) {
    throw std::invalid_argument("ExtractHandCloud: voxel_leaf must be >= 0, got " +
                                std::to_string(settings.voxel_leaf));
  }
  if (settings.num_threads < 1) {
    throw std::invalid_argument("ExtractHandCloud: num_threads must be >= 1, got " +
                                std::to_string(settings.num_threads));
  }
  if (settings.outliers.k < 1) {
    throw std::invalid_argument("ExtractHandCloud: outliers.k must be >= 1, got " +
                                std::to_string(settings.outliers.k));
  }
  for (const cv::Mat* image : {&left_rgb, &right_rgb}) {
    if (image->cols != camera.width || image->rows != camera.height) {
      throw std::invalid_argument(
          std::string("ExtractHandCloud: ") + (image == &left_rgb ? "left" : "right") +
          " image is " + std::to_string(image->cols) + "x" + std::to_string(image->rows) +
          ", the camera " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
  }
  HandCloudResult r;
  const auto t0 = std::chrono::steady_clock::now();
  int missing_left = 0;
  r.region = HandStereoRegion(camera, baseline, T_sensor_tcp_fk, settings, &missing_left);
  r.pad_left = settings.stereo_pad_left ? missing_left : 0;
  // The region's camera: the image's, its principal point moved with the crop (whole
  // pixels, so every back-projected point is the one the whole image would give).
  PinholeCamera crop = camera;
  crop.width = r.region.width;
  crop.height = r.region.height;
  crop.cx -= r.region.x;
  crop.cy -= r.region.y;
  // The window refinement is per pixel: only the pixels whose points fall in the FK box are
  // refined (a fifth of the image's on the default pose), then their points computed anew.
  // It runs after the discontinuity filter here (before it in ComputeDisparity), so that the
  // filtered phantom pixels weigh nothing in the windows.
  const StereoMatcherSettings& st = settings.stereo;
  const bool refine_box = st.subpixel_radius > 0 && st.subpixel_method != SubpixelMethod::kCoupled;
  StereoMatcherSettings matcher = st;
  if (refine_box) matcher.subpixel_radius = 0;
  r.stereo = StereoCloud(left_rgb(r.region), right_rgb(r.region), crop, baseline, matcher,
                         r.pad_left);
  if (refine_box) {
    const PointCloud near = PassThrough(r.stereo.cloud, settings.pass_through);
    cv::Mat mask(crop.height, crop.width, CV_8UC1, cv::Scalar(0));
    for (const int i : InHandBox(near, T_sensor_tcp_fk, settings.segmentation)) {
      mask.data[near.pixels[i]] = 255;
    }
    RefineDisparityWindows(r.stereo.stereo.disparity, left_rgb(r.region), right_rgb(r.region), mask,
                           st.subpixel_radius, st.subpixel_iterations, settings.num_threads,
                           st.subpixel_method);
    if (st.subpixel_symmetric) {
      SymmetrizeDisparityWindows(r.stereo.stereo.disparity, left_rgb(r.region),
                                 right_rgb(r.region), mask, st.subpixel_radius,
                                 st.subpixel_iterations, settings.num_threads, st.subpixel_method);
    }
    // Only the masked pixels moved (and stay valid): their depth and points, in place.
    r.stereo.depth = DepthFromDisparity(r.stereo.stereo.disparity, crop, baseline);
    PointCloud& cloud = r.stereo.cloud;
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      const int pixel = cloud.pixels[k];
      if (!mask.data[pixel]) continue;
      cloud.points[k] =
          BackProject(crop, pixel % crop.width, pixel / crop.width,
                      r.stereo.depth.at<float>(pixel / crop.width, pixel % crop.width));
    }
  }
  if (r.region.size() != cv::Size(camera.width, camera.height)) {
    for (int& pixel : r.stereo.cloud.pixels) {
      pixel = (pixel / crop.width + r.region.y) * camera.width + pixel % crop.width + r.region.x;
    }
  }
  r.stereo_ms = MsSince(t0);
  r.valid = r.stereo.cloud.size();

  const auto t1 = std::chrono::steady_clock::now();
  const PointCloud near = PassThrough(r.stereo.cloud, settings.pass_through);
  r.near = near.size();
  PointCloud work = Subset(near, InHandBox(near, T_sensor_tcp_fk, settings.segmentation));
  r.in_box = work.size();
  if (settings.voxel_leaf > 0.0) {
    work = VoxelGrid(work, VoxelGridSettings{settings.voxel_leaf});
  }
  r.voxels = work.size();
  CloudNeighbors neighbors;  // of the voxels: the outlier removal's search
  std::vector<int> kept;     // the voxels the outlier removal kept
  if (settings.remove_outliers && work.size() > static_cast<std::size_t>(settings.outliers.k)) {
    OutlierRemovalSettings outliers = settings.outliers;
    outliers.num_threads = settings.num_threads;
    OutlierRemovalResult removed = RemoveStatisticalOutliers(work, outliers);
    neighbors = std::move(removed.neighbors);
    kept = std::move(removed.kept);
    work = std::move(removed.cloud);
  }
  r.inliers = work.size();
  HandSegmentationSettings segmentation = settings.segmentation;
  segmentation.num_threads = settings.num_threads;
  HandSegmentationResult hand = SegmentHand(work, T_sensor_tcp_fk, segmentation);
  r.cloud = std::move(hand.cloud);
  // The hand's voxels among the lists: renumbered once, for both selections.
  if (!neighbors.empty()) {
    std::vector<int> voxels(hand.kept.size());
    for (std::size_t j = 0; j < hand.kept.size(); ++j) voxels[j] = kept[hand.kept[j]];
    r.neighbors = SubsetNeighbors(neighbors, voxels);
  }
  r.hand = r.cloud.size();
  r.filters_ms = MsSince(t1);
  return r;
}

}  // namespace twinbench
