// twinbench perception-eval: stereo depth against the renderer's truth by range (beside
// Eq. 2.7 / Table 2.1), invalid pixels, Table 2.2 (points vs leaf size), hand segmentation
// precision / recall against the label image, and per-stage times.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/perception/depth_evaluation.hpp"
#include "core/perception/filters.hpp"
#include "core/perception/hand_cloud.hpp"
#include "core/perception/hand_segmentation.hpp"
#include "core/perception/stereo.hpp"
#include "sim/hand_views.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"
#include "tools/timing.hpp"

namespace twinbench {
namespace {

constexpr StereoMode kModes[] = {StereoMode::kSgbm3Way, StereoMode::kCensusSgm};

// The first pose's TCP moved along its line of sight 0.30-0.70 m (Sec. 6.3's method): per
// depth the true depth and hand mask, each matcher's depth, the segmentation's quality.
struct DepthSweep {
  std::vector<cv::Mat> true_depths, masks;
  std::vector<std::vector<cv::Mat>> est_depths = std::vector<std::vector<cv::Mat>>(2);
  std::vector<std::vector<double>> seg_rows;
  CameraIntrinsics camera;
  double baseline = 0.05;
};

DepthSweep SweepDepths(const Scenario& scenario) {
  const Eigen::Vector3d ray = scenario.poses[0].T_sensor_tcp->translation().normalized();
  const HandCloudSettings& p = scenario.perception;
  DepthSweep d;
  for (double z = 0.30; z <= 0.701; z += 0.05) {
    Scenario s = scenario;
    s.poses.resize(1);
    s.poses[0].T_sensor_tcp->translation() = ray * (z / ray.z());
    HandViewRenderer renderer(s, /*camera_noise=*/true);
    HandView v;
    try {
      v = renderer.Render(0, 0.0, 100 + static_cast<int>(z * 100));
    } catch (const std::exception& e) {
      std::printf("  z = %.2f m: skipped (%s)\n", z, e.what());
      continue;
    }
    d.camera = v.camera;
    d.baseline = v.baseline;
    d.true_depths.push_back(v.frame.left_depth);
    d.masks.push_back(v.hand_mask);
    for (std::size_t m = 0; m < std::size(kModes); ++m) {
      StereoMatcherSettings st = p.stereo;
      st.mode = kModes[m];
      const int pad = p.stereo_pad_left ? DisparityReach(v.camera, v.baseline, st) : 0;
      const StereoCloudResult r =
          StereoCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline, st, pad);
      d.est_depths[m].push_back(r.depth);
      if (m != 0) continue;
      const PointCloud near = PassThrough(r.cloud, p.pass_through);
      const HandSegmentationResult hand = SegmentHand(near, v.held.T_sensor_tcp_fk, p.segmentation);
      const SegmentationQuality q = EvaluateSegmentation(hand.cloud, near, v.hand_mask);
      d.seg_rows.push_back({z, static_cast<double>(near.size()), static_cast<double>(q.kept),
                            100 * q.precision, 100 * q.recall});
    }
  }
  if (d.true_depths.empty())
    throw std::runtime_error("perception-eval: no depth could be rendered");
  return d;
}

// Per matcher: the depth error on the hand by true depth beside Eq. 2.7.
void DepthErrors(const DepthSweep& d, const std::filesystem::path& out) {
  cv::Mat truth, mask;
  cv::vconcat(d.true_depths, truth);
  cv::vconcat(d.masks, mask);
  for (std::size_t m = 0; m < std::size(kModes); ++m) {
    cv::Mat est;
    cv::vconcat(d.est_depths[m], est);
    const DepthEvaluation e = EvaluateDepth(est, truth, mask, d.camera.fx, d.baseline);
    std::printf("\nstereo depth error on the hand (%s), by true depth:\n",
                StereoModeName(kModes[m]));
    std::printf("  %-11s %8s %9s %9s %9s %9s %9s %11s\n", "z (m)", "pixels", "invalid", "bias mm",
                "median mm", "RMS mm", "p95 mm", "Eq.2.7 mm");
    std::vector<std::vector<double>> rows;
    for (const auto& b : e.bins) {
      if (b.pixels == 0) continue;
      std::printf("  %.2f-%.2f %8zu %8.1f%% %9.2f %9.2f %9.2f %9.2f %11.2f\n", b.z_min, b.z_max,
                  b.pixels, 100 * b.invalid_fraction, 1e3 * b.mean_signed, 1e3 * b.median_abs,
                  1e3 * b.rms, 1e3 * b.p95_abs, 1e3 * b.predicted);
      rows.push_back({b.z_min, b.z_max, double(b.pixels), b.invalid_fraction, b.mean_signed,
                      b.median_abs, b.rms, b.p95_abs, b.predicted});
    }
    WriteCsv((out / (std::string("depth_error_") + StereoModeName(kModes[m]) + ".csv")).string(),
             {"z_min_m", "z_max_m", "pixels", "invalid_fraction", "bias_m", "median_abs_m", "rms_m",
              "p95_abs_m", "eq27_m"},
             rows);
  }
  std::printf("\nhand segmentation (FK box + clustering) against the label image:\n");
  std::printf("  %-6s %10s %8s %11s %8s\n", "z (m)", "in 0.7 m", "kept", "precision", "recall");
  for (const auto& r : d.seg_rows) {
    std::printf("  %.2f %10.0f %8.0f %10.1f%% %7.1f%%\n", r[0], r[1], r[2], r[3], r[4]);
  }
  WriteCsv((out / "segmentation.csv").string(),
           {"z_m", "points_after_pass_through", "kept", "precision_percent", "recall_percent"},
           d.seg_rows);
}

// Per-stage times of the chain on one pose; returns its segmented hand cloud.
PointCloud StageTimes(const HandView& v, const HandCloudSettings& p, int repeats) {
  std::vector<double> t_stereo, t_pass, t_seg, t_voxel, t_sor, t_total, t_chain;
  PointCloud hand_cloud;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto a = Clock::now();
    const int pad = p.stereo_pad_left ? DisparityReach(v.camera, v.baseline, p.stereo) : 0;
    const StereoCloudResult r =
        StereoCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera, v.baseline, p.stereo, pad);
    const auto b = Clock::now();
    const PointCloud near = PassThrough(r.cloud, p.pass_through);
    const auto c = Clock::now();
    const PointCloud boxed = Subset(near, InHandBox(near, v.held.T_sensor_tcp_fk, p.segmentation));
    const PointCloud voxels =
        p.voxel_leaf > 0.0 ? VoxelGrid(boxed, VoxelGridSettings{p.voxel_leaf}) : boxed;
    const auto d = Clock::now();
    const PointCloud inliers =
        p.remove_outliers ? RemoveStatisticalOutliers(voxels, p.outliers).cloud : voxels;
    const auto e = Clock::now();
    const HandSegmentationResult hand =
        SegmentHand(inliers, v.held.T_sensor_tcp_fk, p.segmentation);
    const auto f = Clock::now();
    (void)hand;
    const HandCloudResult chain = ExtractHandCloud(v.frame.left_rgb, v.frame.right_rgb, v.camera,
                                                   v.baseline, v.held.T_sensor_tcp_fk, p);
    t_chain.push_back(Ms(f, Clock::now()));
    t_stereo.push_back(Ms(a, b));
    t_pass.push_back(Ms(b, c));
    t_voxel.push_back(Ms(c, d));
    t_sor.push_back(Ms(d, e));
    t_seg.push_back(Ms(e, f));
    t_total.push_back(Ms(a, f));
    hand_cloud = Subset(near, SegmentHand(near, v.held.T_sensor_tcp_fk, p.segmentation).kept);
  }
  std::printf("\nper stage (median of %d), stereo pair -> filtered hand cloud:\n", repeats);
  std::printf("  stereo (%s + depth + cloud)   %7.1f ms\n", StereoModeName(p.stereo.mode),
              Median(t_stereo));
  std::printf("  pass-through %.2f m                 %7.1f ms\n", p.pass_through.max,
              Median(t_pass));
  std::printf("  FK hand box + voxel grid %.1f mm     %7.1f ms\n", 1e3 * p.voxel_leaf,
              Median(t_voxel));
  std::printf("  statistical outlier removal         %7.1f ms\n", Median(t_sor));
  std::printf("  hand segmentation (clustering)      %7.1f ms\n", Median(t_seg));
  std::printf("  total                               %7.1f ms\n", Median(t_total));
  std::printf("  ExtractHandCloud, the same in one call %4.1f ms\n", Median(t_chain));
  return hand_cloud;
}

// Table 2.2: points of the segmented hand cloud by voxel leaf size, beside the thesis's.
void Table22(const PointCloud& hand_cloud, const std::filesystem::path& out) {
  const double thesis[] = {93914, 93914, 51140, 28150, 17780, 12250, 8987, 6834};
  const double leaves[] = {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5};
  std::printf("\nTable 2.2, points vs voxel leaf size (segmented stereo hand cloud):\n");
  std::printf("  %-10s %10s %10s %14s\n", "leaf (mm)", "twin", "thesis", "twin / thesis");
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 8; ++i) {
    std::size_t n = hand_cloud.size();
    if (leaves[i] > 0) {
      VoxelGridSettings g;
      g.leaf_size = leaves[i] * 1e-3;
      n = VoxelGrid(hand_cloud, g).size();
    }
    std::printf("  %-10.1f %10zu %10.0f %14.2f\n", leaves[i], n, thesis[i], n / thesis[i]);
    rows.push_back({leaves[i], double(n), thesis[i]});
  }
  WriteCsv((out / "table_2_2.csv").string(), {"leaf_mm", "points_twin", "points_thesis"}, rows);
}

}  // namespace

int RunPerceptionEval(const PerceptionEvalOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  if (!scenario.poses.at(0).T_sensor_tcp) {
    throw ScenarioError(scenario.path + ": poses[0]: must be a tcp_in_sensor pose");
  }
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "perception_eval");
  std::filesystem::create_directories(out);
  std::printf("twinbench perception-eval %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  DepthErrors(SweepDepths(scenario), out);
  // Table 2.2 and per-stage times on the scenario's own first pose.
  HandViewRenderer renderer(scenario, true);
  const HandView v = renderer.Render(0, 0.0, 11);
  Table22(StageTimes(v, scenario.perception, o.repeats), out);
  return 0;
}

}  // namespace twinbench
