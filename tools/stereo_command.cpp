// twinbench stereo: the perception chain of the campaign (core/perception) on a user's own
// stereo pair and camera file.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/perception/filters.hpp"
#include "core/perception/rectification.hpp"
#include "core/perception/stereo.hpp"
#include "sim/scenario.hpp"
#include "tools/cloud_io.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/file_commands.hpp"
#include "tools/image_io.hpp"
#include "tools/outputs.hpp"

namespace twinbench {
namespace {

// A false-colour preview of a float image over [lo, hi], black where invalid (<= 0).
void WritePreview(const std::string& path, const cv::Mat& image, double lo, double hi) {
  cv::Mat scaled(image.size(), CV_8UC1), mask = image > 0.0f;
  image.convertTo(scaled, CV_8UC1, 255.0 / std::max(hi - lo, 1e-9), -lo * 255.0 / (hi - lo));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), ~mask);
  WritePng(path, colour);
}

std::pair<double, double> Range(const cv::Mat& image) {
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(image, &lo, &hi, nullptr, nullptr, image > 0.0f);
  return {lo, hi};
}

}  // namespace

int RunStereo(const StereoOptions& o) {
  DatasetInfo rig;
  cv::Mat left, right;
  try {
    rig = ReadCameraFile(o.camera);
    left = ReadRigImage(o.left, rig);
    right = ReadRigImage(o.right, rig);
  } catch (const DatasetError& e) {
    throw InputError(e.what());
  }
  const CoreSettings settings = o.config.empty() ? CoreSettings{} : LoadCoreSettings(o.config);
  const HandCloudSettings& p = settings.perception;
  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  std::printf("twinbench stereo %s %s (%dx%d) -> %s\n", o.left.c_str(), o.right.c_str(), left.cols,
              left.rows, out.string().c_str());

  // Real cameras: undistorted and rectified first, as a replayed dataset's.
  PinholeCamera camera = rig.left.intrinsics;
  double baseline = rig.T_left_right.translation().x();
  Eigen::Matrix3d R_rect_left = Eigen::Matrix3d::Identity();
  nlohmann::json j;
  j["schema"] = "twinbench.stereo/1";
  j["left"] = o.left;
  j["right"] = o.right;
  j["camera"] = o.camera;
  std::optional<StereoRectification> rect;
  try {
    rect = DatasetRectification(rig);
  } catch (const DatasetError& e) {
    throw InputError(e.what());
  }
  if (rect) {
    cv::Mat l, r;
    Rectify(*rect, left, right, &l, &r);
    const RectificationError before = MeasureRectification(left, right);
    const RectificationError after = MeasureRectification(l, r);
    std::printf(
        "rectified (distortion %s / %s): f %.2f px, baseline %.5f m; row offsets of %d ORB "
        "matches: median %.2f px, p95 %.2f px (as recorded: median %.2f, p95 %.2f)\n",
        rig.left.distortion_model.c_str(), rig.right.distortion_model.c_str(), rect->camera.fx,
        rect->baseline, after.matches, after.median_dy, after.p95_dy, before.median_dy,
        before.p95_dy);
    left = l;
    right = r;
    camera = rect->camera;
    baseline = rect->baseline;
    R_rect_left = rect->R_rect_sensor;
    j["rectification"] = {{"fx", camera.fx},
                          {"baseline_m", baseline},
                          {"row_offset_before_px", {before.median_dy, before.p95_dy}},
                          {"row_offset_after_px", {after.median_dy, after.p95_dy}},
                          {"matches", after.matches}};
  }
  StereoCloudResult s;
  try {
    // The whole image lacks all of the disparity search's reach on its left.
    const int pad = p.stereo_pad_left ? DisparityReach(camera, baseline, p.stereo) : 0;
    s = StereoCloud(left, right, camera, baseline, p.stereo, pad);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.camera + ": " + e.what());
  }
  // The cloud in the left camera's own frame (the rectified frame turned back).
  PointCloud cloud = s.cloud;
  if (rect) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_rect_left.transpose();
    cloud = Transformed(cloud, T);
  }
  const auto t_filter = std::chrono::steady_clock::now();
  PointCloud filtered = PassThrough(cloud, p.pass_through);
  const std::size_t near = filtered.size();
  if (p.voxel_leaf > 0.0) filtered = VoxelGrid(filtered, {p.voxel_leaf});
  const std::size_t voxels = filtered.size();
  if (p.remove_outliers && filtered.size() > static_cast<std::size_t>(p.outliers.k)) {
    filtered = RemoveStatisticalOutliers(filtered, p.outliers).cloud;
  }
  const double filter_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_filter)
          .count();

  WriteUint16Png((out / "disparity.png").string(), s.stereo.disparity, 16.0);  // 1/16 px
  WriteDepthPng((out / "depth.png").string(), s.depth);
  const auto [d_lo, d_hi] = Range(s.stereo.disparity);
  const auto [z_lo, z_hi] = Range(s.depth);
  WritePreview((out / "disparity_preview.png").string(), s.stereo.disparity, d_lo, d_hi);
  WritePreview((out / "depth_preview.png").string(), s.depth, z_lo, z_hi);
  if (!cloud.empty()) {
    WritePcd((out / "cloud.pcd").string(), cloud, PcdData::kBinary);
    WritePly((out / "cloud.ply").string(), cloud, /*binary=*/true);
  }
  if (!filtered.empty())
    WritePcd((out / "cloud_filtered.pcd").string(), filtered, PcdData::kBinary);
  const int pixels = left.rows * left.cols;
  j["image_size"] = {left.cols, left.rows};
  j["camera_used"] = {{"fx", camera.fx},
                      {"fy", camera.fy},
                      {"cx", camera.cx},
                      {"cy", camera.cy},
                      {"baseline_m", baseline}};
  j["disparity_png"] = "uint16, 1/16 px per unit, 0 = no disparity";
  j["depth_png"] = "uint16, 0.1 mm per unit, 0 = no depth, 65535 = 6.5535 m or more";
  j["searched_depth_m"] = {s.stereo.min_depth, s.stereo.max_depth};
  j["valid_pixels"] = cloud.size();
  j["valid_fraction"] = static_cast<double>(cloud.size()) / pixels;
  j["depth_range_m"] = {z_lo, z_hi};
  j["filtered"] = {{"pass_through", near}, {"voxels", voxels}, {"after_outliers", filtered.size()}};
  j["times_ms"] = {{"stereo", s.ms}, {"filters", filter_ms}};
  WriteJson((out / "stereo.json").string(), j);
  std::printf(
      "disparity searched for depths %.3f-%.3f m (perception.stereo); %zu valid pixels (%.1f %%), "
      "depth %.3f-%.3f m, in %.1f ms\n",
      s.stereo.min_depth, s.stereo.max_depth, cloud.size(), 100.0 * cloud.size() / pixels, z_lo,
      z_hi, s.ms);
  std::printf(
      "filters: %zu within %.2f m, %zu voxels of %.1f mm, %zu after outlier removal (%.1f ms)\n",
      near, p.pass_through.max, voxels, p.voxel_leaf * 1e3, filtered.size(), filter_ms);
  std::printf(
      "results in %s (disparity.png, depth.png, previews, cloud.pcd / .ply, "
      "cloud_filtered.pcd, stereo.json)\n",
      out.string().c_str());
  return 0;
}

}  // namespace twinbench
