#pragma once
// Dense stereo on a rectified pair: semi-global matching (Sec. 2.1), disparity to depth
// z = f b / d (Eq. 2.6), and the depth image to a coloured cloud (Eq. 2.8-2.10).

#include <opencv2/core.hpp>

#include "core/math/field_range.hpp"
#include "core/perception/camera.hpp"
#include "core/perception/point_cloud.hpp"

namespace twinbench {

/// The matcher. The three OpenCV StereoSGBM modes use a Birchfield-Tomasi intensity cost;
/// kCensusSgm is the thesis's variant (SGM with a census cost, Sec. 2.1), our own code.
enum class StereoMode {
  kSgbm3Way,   ///< OpenCV SGBM, 3 paths per pass, parallel over rows (uses every core)
  kSgbm,       ///< OpenCV SGBM, 5 paths, single-threaded
  kHh,         ///< OpenCV SGBM, full 8 paths (Hirschmueller), single-threaded, slow
  kCensusSgm,  ///< census cost summed over a box, 5 SGM paths in one pass, left-right check
};

/// Every mode, and its name as written in scenarios and reports ("sgbm-3way", "sgbm",
/// "hh", "census-sgm").
constexpr StereoMode kStereoModes[] = {StereoMode::kSgbm3Way, StereoMode::kSgbm, StereoMode::kHh,
                                       StereoMode::kCensusSgm};
const char* StereoModeName(StereoMode mode);

/// Sub-pixel refinement after matching (StereoMatcherSettings::subpixel_radius > 0).
enum class SubpixelMethod {
  /// Each pixel's own window, one shift for the window on the plane the smoothed matched
  /// disparities slope along, the right image resampled by cubic convolution
  /// (RefineDisparityWindows). Takes out SGM's pixel locking (core/perception/README.md).
  kWindow,
  /// Every window pixel resampled at its own current disparity, each pixel moved by its
  /// window's mean step: the windows are coupled, and more iterations drift toward a
  /// per-pixel match (kept to compare; the recover scenarios used it before kWindow).
  kCoupled,
  /// kWindow's plane pass (2 steps), then a second pass from its disparities on each
  /// window's quadric: slope and second derivatives of the refined disparities (smoothed),
  /// so that curved surfaces are not fitted by their tangent plane. On a convex surface
  /// that plane puts the window's centre too far: on the recover_base poses the registered
  /// TCP z was -0.041 mm off on average (RMS 0.089 mm), with the quadric +0.006 (0.077).
  kQuadric,
};
constexpr SubpixelMethod kSubpixelMethods[] = {SubpixelMethod::kWindow, SubpixelMethod::kCoupled,
                                               SubpixelMethod::kQuadric};
/// "window", "coupled" or "quadric", as written in scenarios.
const char* SubpixelMethodName(SubpixelMethod method);

struct StereoMatcherSettings {
  /// Depth range to match (m): the disparity range is [f b / max_depth, f b / min_depth]
  /// rounded outward, its width a multiple of 16. 0.29-0.76 m gives minDisparity 48,
  /// numDisparities 80 at f = 732.5 px, b = 0.05 m.
  double min_depth = 0.29;  ///< m
  double max_depth = 0.76;  ///< m
  StereoMode mode = StereoMode::kSgbm3Way;
  int block_size = 5;  ///< px, odd: SGBM's matching window / the census window (5 or 7)
  /// SGM smoothness penalties for a disparity change of 1 px / more than 1 px. For the
  /// SGBM modes in OpenCV's units (0: 8 and 32 * channels * block_size^2); for census in
  /// bits of Hamming distance summed over the aggregation box (0: 40 and 500).
  int p1 = 0;
  int p2 = 0;
  int uniqueness_ratio = 10;      ///< %: the best cost must beat the second best by this
  int speckle_window_size = 100;  ///< px: connected blobs smaller than this are invalid
  int speckle_range = 2;          ///< px: disparity step that separates blobs
  int disp12_max_diff = 1;        ///< px: left-right consistency (< 0 disables)
  int pre_filter_cap = 63;        ///< SGBM modes: clip of the x-derivative prefilter
  bool use_color = false;         ///< SGBM modes: match RGB instead of grey
  /// Mixed pixels at depth discontinuities (Sec. 2.2, the "phantom points" between a
  /// finger and the background): > 0 invalidates every pixel whose disparity differs by
  /// more than this (px) from a valid disparity within discontinuity_radius px. 0: off.
  double discontinuity_jump = 0.0;
  int discontinuity_radius = 2;  ///< px
  /// Sub-pixel refinement of every valid disparity after matching: > 0 is the half-side
  /// (px) of the window over which the grey-level difference between the left image and
  /// the resampled right image is minimised by Gauss-Newton (at most 1 px from the match);
  /// subpixel_method says how. 0: off.
  /// The thesis matched without it; default.yaml uses 2 (5x5 windows, kWindow): on the
  /// recover_base campaign the registration error fell from 0.018 / 0.131 / 0.154 mm and
  /// 0.121 / 0.032 / 0.039 deg RMS per axis (kCoupled, 11x11) to 0.013 / 0.043 / 0.101 mm
  /// and 0.047 / 0.018 / 0.028 deg; larger windows put the curved fingers' disparities on
  /// their tangent planes (11x11: 0.27 mm of bias along the TCP z).
  int subpixel_radius = 0;
  int subpixel_iterations = 5;  ///< Gauss-Newton steps (kWindow: at most, per pixel)
  SubpixelMethod subpixel_method = SubpixelMethod::kWindow;
  /// kWindow / kQuadric: refine both ways (SymmetrizeDisparityWindows): every refined left
  /// disparity is averaged with the one its match gets on the right image's own windows.
  /// The thesis matched one way; default.yaml refines both: on recover_base (seeds 42, 7,
  /// 3, 11, 1) the mean of the RMS per TCP axis went 0.0085 / 0.0347 / 0.0618 mm and
  /// 0.0283 / 0.0136 / 0.0203 deg -> 0.0096 / 0.0304 / 0.0533 mm and 0.0277 / 0.0143 /
  /// 0.0207 deg (three frames per pose gave 0.053 mm in TCP z), for a second refinement
  /// pass. The gain is the pixels away from depth edges': averaged only within 3 px of a
  /// disparity jump, TCP z 0.0628 mm; only beyond, 0.0537 mm.
  bool subpixel_symmetric = false;
  /// kCensusSgm: side (px, odd) of the box that sums Hamming costs before SGM; 1: none.
  /// 5 cuts the plane noise at 0.5 m from 1.3 to 0.4 mm.
  int census_aggregation = 5;

  /// The scenario keys (perception.stereo.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Name("mode", mode, kStereoModes, &StereoModeName);
    f.Number("min_depth_m", min_depth, OpenClosed(0, 10));
    f.Number("max_depth_m", max_depth, OpenClosed(0, 10));
    f.Check(min_depth < max_depth, "min_depth_m (" + FormatNumber(min_depth) +
                                       ") must be below max_depth_m (" + FormatNumber(max_depth) +
                                       ")");
    f.OddInt("block_size", block_size, 1, 21);
    f.Int("p1", p1, 0, 100000);
    f.Int("p2", p2, 0, 1000000);
    f.Int("uniqueness_ratio", uniqueness_ratio, 0, 100);
    f.Int("speckle_window_size", speckle_window_size, 0, 100000);
    f.Int("speckle_range", speckle_range, 0, 100);
    f.Int("disp12_max_diff", disp12_max_diff, -1, 100);
    f.Number("discontinuity_jump_px", discontinuity_jump, Closed(0, 100));
    f.Int("discontinuity_radius_px", discontinuity_radius, 1, 20);
    f.Int("subpixel_radius_px", subpixel_radius, 0, 10);
    f.Int("subpixel_iterations", subpixel_iterations, 1, 20);
    f.Name("subpixel_method", subpixel_method, kSubpixelMethods, &SubpixelMethodName);
    f.Bool("subpixel_symmetric", subpixel_symmetric);
    f.Check(!subpixel_symmetric || (subpixel_radius > 0 && subpixel_method != SubpixelMethod::kCoupled),
            "subpixel_symmetric needs the window refinement (subpixel_radius_px > 0, "
            "subpixel_method window or quadric)");
    f.OddInt("census_aggregation", census_aggregation, 1, 21);
  }
};

struct StereoResult {
  /// CV_32FC1, disparity of the left image in px (sub-pixel); <= 0 where invalid.
  cv::Mat disparity;
  int min_disparity = 0;    ///< px, smallest disparity searched
  int num_disparities = 0;  ///< count searched (a multiple of 16)
  double min_depth = 0.0;   ///< m, depth of the largest disparity searched
  double max_depth = 0.0;   ///< m, depth of the smallest disparity searched
  double ms = 0.0;          ///< wall time
};

/// Disparity of the left image of a rectified pair (identical intrinsics, the right
/// camera `baseline` metres along the left camera's +x). Images are RGB CV_8UC3 of the
/// camera's size, row 0 on top. The matchers search a column's whole disparity range or
/// not at all, so the leftmost min_disparity + num_disparities columns (DisparityReach)
/// have no match. `pad_left` > 0 puts that many black columns left of both images before
/// matching (and cuts them off the result): a column within the reach of the left edge is
/// then matched wherever its match lies in the right image (a point at disparity d is seen
/// by both cameras from column d on); DisparityReach(...) columns match every such pixel.
/// Throws std::invalid_argument on wrong image types or sizes, a non-positive baseline or
/// focal length, pad_left outside [0, 4096], or settings out of range (naming the field
/// and value).
StereoResult ComputeDisparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                              const PinholeCamera& camera, double baseline,
                              const StereoMatcherSettings& settings = {}, int pad_left = 0);

/// How far left of a left-image column the matcher looks for its match: the largest
/// disparity searched plus one (px). The leftmost this many columns have no match; a crop
/// of the pair that should match columns [x0, x1) must start this far left of x0.
int DisparityReach(const PinholeCamera& camera, double baseline,
                   const StereoMatcherSettings& settings = {});

/// The kWindow sub-pixel refinement (SubpixelMethod) of the valid disparities where `mask`
/// (CV_8UC1 of the disparity's size; empty: everywhere) is set, in place. Per pixel c: the
/// window of half-side `radius` is taken to lie on the plane D(c) + s . (x - c), the slope s
/// that of the matched disparities smoothed (a normalized Gaussian); window pixels whose
/// matched disparity is more than 0.75 px off that plane (another surface, e.g. behind a
/// silhouette) and invalid ones weigh nothing; D(c) takes Gauss-Newton steps (at most
/// `iterations`, each clamped to 0.5 px, until one is below 1e-3 px) on
/// sum_w (L(x) - R(x - D(x)))^2, R resampled along its row by cubic convolution
/// (Catmull-Rom) and its derivative from the same kernel. A pixel whose result is more than
/// 1 px from its match keeps the match. Images as for ComputeDisparity; the result does not
/// depend on the thread count (`num_threads`, OpenMP). `method` kQuadric: 2 such steps, then
/// a second pass from their result with at most `iterations` steps, each window on the
/// quadric D(c) + s . dx + dx^T H dx / 2, s and H the central first and second differences of
/// the first pass's disparities smoothed (H with a Gaussian of 2.5 px; H = 0 where an entry
/// exceeds 0.1 px / px^2, a silhouette), the gate against the first pass's disparities.
/// Throws std::invalid_argument on mismatched sizes or types, num_threads < 1 or kCoupled.
void RefineDisparityWindows(cv::Mat& disparity, const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                            const cv::Mat& mask, int radius, int iterations, int num_threads = 2,
                            SubpixelMethod method = SubpixelMethod::kWindow);

/// The window refinement both ways (StereoMatcherSettings::subpixel_symmetric). A pixel's
/// window in the left image and its match's window in the right image are two different
/// pixel grids on the same surface, each its base image's noise unsmoothed and the other's
/// resampled, so their errors are partly independent and their mean is better than either.
/// `disparity` holds the left image's disparities as RefineDisparityWindows left them.
/// Each valid one is carried to its match in the right image (column x - d rounded; where
/// several land, the nearest surface's), those are refined on the right image's own windows
/// by RefineDisparityWindows on the mirrored pair (the right image flipped is a left
/// image; the same radius, iterations and method) and read back at x - d, linearly between
/// the two columns around it; a valid left pixel in `mask` (CV_8UC1, empty: all) whose two
/// columns hold disparities within 0.5 px of its own gets the mean of its own and that
/// one; every other pixel keeps its own. The result does not depend on the thread count.
/// Throws std::invalid_argument as RefineDisparityWindows does.
void SymmetrizeDisparityWindows(cv::Mat& disparity, const cv::Mat& left_rgb,
                                const cv::Mat& right_rgb, const cv::Mat& mask, int radius,
                                int iterations, int num_threads = 2,
                                SubpixelMethod method = SubpixelMethod::kWindow);

/// Depth z = fx b / d (Eq. 2.6) in metres, CV_32FC1; 0 where d <= 0 or not finite.
cv::Mat DepthFromDisparity(const cv::Mat& disparity, const PinholeCamera& camera, double baseline);

struct StereoCloudResult {
  StereoResult stereo;
  cv::Mat depth;     ///< CV_32FC1 (m), 0 where invalid
  PointCloud cloud;  ///< left camera's optical frame, with colours and pixel indices
  double ms = 0.0;   ///< wall time, matching included
};

/// Convenience: disparity (ComputeDisparity, `pad_left` as there), depth and the cloud of
/// every valid pixel (CloudFromDepth).
StereoCloudResult StereoCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                              const PinholeCamera& camera, double baseline,
                              const StereoMatcherSettings& settings = {}, int pad_left = 0);

}  // namespace twinbench
