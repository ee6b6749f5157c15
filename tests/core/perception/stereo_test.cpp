// Dense stereo against the renderer's exact depth: a textured plane of known distance
// rendered by an inline MJCF model, and the twin's hand (default scenario), each against the
// stereo depth resolution of Eq. 2.7 (Table 2.1).
//
// Set TWINBENCH_PERCEPTION_DUMP_DIR to a directory to also write the disparity and the
// depth-error maps of the hand view as PNGs there (for looking at, not checked).
#include "core/perception/stereo.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/perception/depth_evaluation.hpp"
#include "sim/mujoco_handles.hpp"
#include "sim/stereo_renderer.hpp"
#include "support/rendered_hand.hpp"
#include "tools/image_io.hpp"

namespace twinbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Two cameras 0.05 m apart at height 1 m looking along +y (f = 732.5 px at 780x580: fovy
// 43.197665 deg), a box whose front face is the plane y = 0.5 m, textured with random marks.
// No multisampling: exact depth. `half_width` (m): the box's; 0.2 leaves the face 134 px
// from the left camera's left edge, 0.4 fills the image's width.
std::string PlaneMjcf(double half_width = 0.2) {
  return R"(<mujoco model="stereo_plane_test">
  <visual>
    <global offwidth="780" offheight="580"/>
    <quality offsamples="0"/>
    <map znear="0.01" zfar="50"/>
  </visual>
  <statistic extent="1" center="0 0.5 1"/>
  <asset>
    <texture name="marks" type="cube" builtin="checker" mark="random" random="0.3"
             rgb1="0.75 0.75 0.75" rgb2="0.35 0.35 0.35" markrgb="0.95 0.95 0.95"
             width="512" height="512"/>
    <material name="marks" texture="marks"/>
  </asset>
  <worldbody>
    <light pos="0 0 2" dir="0 0.3 -1" diffuse="0.7 0.7 0.7"/>
    <camera name="left" pos="-0.025 0 1" xyaxes="1 0 0 0 0 1" fovy="43.197665"/>
    <camera name="right" pos="0.025 0 1" xyaxes="1 0 0 0 0 1" fovy="43.197665"/>
    <body name="plane" pos="0 0.55 1">
      <geom name="face" type="box" size=")" +
         std::to_string(half_width) + R"( 0.05 0.15" material="marks"/>
    </body>
  </worldbody>
</mujoco>
)";
}

struct RenderedPlane {
  CameraIntrinsics camera;
  StereoFrame frame;
  cv::Mat face;  ///< CV_8UC1: the box's pixels, 8 px away from its outline
};

RenderedPlane MakePlane(double half_width) {
  const std::string path = ::testing::TempDir() + "/stereo_plane_test_" +
                           std::to_string(static_cast<int>(half_width * 1000)) + ".xml";
  std::ofstream(path) << PlaneMjcf(half_width);
  MjModelPtr model = LoadMjcf(path);
  MjDataPtr data = MakeData(model.get());
  mj_forward(model.get(), data.get());
  RenderSettings settings;  // default camera noise
  settings.shadows = false;
  StereoRenderer renderer(model.get(), settings);
  RenderedPlane p;
  p.camera = renderer.intrinsics();
  p.frame = renderer.Render(model.get(), data.get(), 3);
  for (int i = 0; i < mjNWARNING; ++i) EXPECT_EQ(data->warning[i].number, 0) << "warning " << i;
  const int body = RequireId(model.get(), mjOBJ_BODY, "plane");
  const cv::Mat on_box = p.frame.left_labels == body;
  cv::erode(on_box, p.face, cv::Mat(), cv::Point(-1, -1), 8);
  return p;
}

const RenderedPlane& RenderPlane() {
  static const RenderedPlane plane = MakePlane(0.2);
  return plane;
}

struct PlaneFit {
  Eigen::Vector3d normal;  ///< unit, pointing away from the camera
  double distance = 0.0;   ///< m, from the camera's origin
  double rms = 0.0;        ///< m, of the point-to-plane residuals
};

// Least-squares plane: through the centroid, normal along the covariance's smallest
// eigenvector.
PlaneFit FitPlane(const PointCloud& cloud) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) c += p.cast<double>();
  c /= static_cast<double>(cloud.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d d = p.cast<double>() - c;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  PlaneFit fit;
  fit.normal = eig.eigenvectors().col(0);
  if (fit.normal.z() < 0) fit.normal = -fit.normal;
  fit.distance = fit.normal.dot(c);
  double sq = 0.0;
  for (const auto& p : cloud.points) {
    const double r = fit.normal.dot(p.cast<double>() - c);
    sq += r * r;
  }
  fit.rms = std::sqrt(sq / static_cast<double>(cloud.size()));
  return fit;
}

// Fraction of the `mask` pixels that the right camera cannot see (occluded or out of its
// view), from the exact depths of both cameras: no matcher can find them.
double OccludedFraction(const test::RenderedHand& h, const cv::Mat& mask) {
  int occluded = 0, total = 0;
  const double fb = h.camera.fx * h.baseline;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (!mask.at<std::uint8_t>(r, c)) continue;
      ++total;
      const float z = h.left_depth.at<float>(r, c);
      const int c_right = static_cast<int>(std::lround(c - fb / z));
      occluded += c_right < 0 || h.right_depth.at<float>(r, c_right) < z - 0.002f;
    }
  }
  return total > 0 ? static_cast<double>(occluded) / total : 0.0;
}

void DumpPngs(const test::RenderedHand& h, const StereoResult& stereo, const cv::Mat& depth,
              const std::string& tag) {
  const char* dir = std::getenv("TWINBENCH_PERCEPTION_DUMP_DIR");
  if (!dir) return;
  // Disparity over the searched range, black where invalid.
  cv::Mat disp8;
  stereo.disparity.convertTo(disp8, CV_8U, 255.0 / stereo.num_disparities,
                             -255.0 * stereo.min_disparity / stereo.num_disparities);
  disp8.setTo(0, stereo.disparity <= 0);
  cv::Mat disp_color;
  cv::applyColorMap(disp8, disp_color, cv::COLORMAP_JET);
  WritePng(std::string(dir) + "/disparity_" + tag + ".png", disp_color);
  // |z - z_true| from 0 (blue) to 5 mm (red); without a match: magenta where the true
  // depth is inside the matched range, grey (the scene) where it is not; the hand's outline
  // white.
  cv::Mat err8(depth.size(), CV_8UC1);
  for (int i = 0; i < static_cast<int>(depth.total()); ++i) {
    const float e = std::abs(depth.at<float>(i) - h.left_depth.at<float>(i));
    err8.at<std::uint8_t>(i) = cv::saturate_cast<std::uint8_t>(e / 0.005 * 255.0);
  }
  cv::Mat err;
  cv::applyColorMap(err8, err, cv::COLORMAP_JET);
  cv::Mat outline;
  cv::morphologyEx(h.hand_mask, outline, cv::MORPH_GRADIENT, cv::Mat());
  for (int i = 0; i < static_cast<int>(depth.total()); ++i) {
    const float t = h.left_depth.at<float>(i);
    cv::Vec3b& px = err.at<cv::Vec3b>(i);
    if (!(depth.at<float>(i) > 0.0f)) {
      const std::uint8_t g = h.left_rgb.at<cv::Vec3b>(i)[1] / 3;
      px = t < stereo.min_depth || t > stereo.max_depth ? cv::Vec3b(g, g, g)
                                                        : cv::Vec3b(255, 0, 255);
    }
    if (outline.at<std::uint8_t>(i)) px = {255, 255, 255};
  }
  WritePng(std::string(dir) + "/depth_error_" + tag + ".png", err);
}

// ---------------------------------------------------------------------------------------
// The disparity range and Eq. 2.6.
// ---------------------------------------------------------------------------------------
TEST(Stereo, DefaultRangeIsTheMeasuredOne) {
  // f = 732.5 px, b = 0.05 m, 0.29-0.76 m: minDisparity 48, numDisparities 80 (MEASURED.md).
  const test::RenderedHand& h = test::RenderDefaultHand();
  const StereoResult r = ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline);
  EXPECT_EQ(r.min_disparity, 48);
  EXPECT_EQ(r.num_disparities, 80);
  EXPECT_LE(r.min_depth, 0.29);
  EXPECT_GE(r.max_depth, 0.76);
  EXPECT_NEAR(r.min_depth, 36.625 / 127, 1e-9);
  EXPECT_NEAR(r.max_depth, 36.625 / 48, 1e-9);
  ASSERT_EQ(r.disparity.type(), CV_32FC1);
  // The leftmost min + num columns have no match; matched values lie in the range.
  for (int row = 0; row < r.disparity.rows; ++row) {
    for (int col = 0; col < r.disparity.cols; ++col) {
      const float d = r.disparity.at<float>(row, col);
      if (col < r.min_disparity + r.num_disparities - 1) {
        ASSERT_LE(d, 0.0f) << row << "," << col;
      } else if (d > 0.0f) {
        ASSERT_GE(d, r.min_disparity - 1.0f);
        ASSERT_LE(d, r.min_disparity + r.num_disparities);
      }
    }
  }
}

TEST(Stereo, DepthFromDisparityIsEq2_6) {
  PinholeCamera cam;
  cam.width = 4;
  cam.height = 2;
  cam.fx = 700.0;
  cv::Mat d = (cv::Mat_<float>(2, 4) << 70.0f, 35.0f, 0.0f, -1.0f, 140.0f, 1.0f,
               std::numeric_limits<float>::quiet_NaN(), 56.0f);
  const cv::Mat z = DepthFromDisparity(d, cam, 0.05);
  ASSERT_EQ(z.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(z.at<float>(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(z.at<float>(0, 1), 1.0f);
  EXPECT_EQ(z.at<float>(0, 2), 0.0f);
  EXPECT_EQ(z.at<float>(0, 3), 0.0f);
  EXPECT_FLOAT_EQ(z.at<float>(1, 0), 0.25f);
  EXPECT_FLOAT_EQ(z.at<float>(1, 1), 35.0f);
  EXPECT_EQ(z.at<float>(1, 2), 0.0f);
  EXPECT_FLOAT_EQ(z.at<float>(1, 3), 0.625f);
}

TEST(Stereo, Eq2_7ReproducesTable2_1) {
  // Table 2.1 (cm) for f = 732.5 px, b = 0.05 m, dd = 0.5 px. Eq. 2.7 gives 0.341 cm at
  // 0.5 m and 1.365 at 1 m where the table prints 0.33 and 1.35: the table rounds down by
  // up to 0.015 cm; the other entries agree to 0.005.
  const double f = 732.5, b = 0.05;
  EXPECT_NEAR(StereoDepthResolution(0.3, f, b) * 100, 0.12, 0.005);
  EXPECT_NEAR(StereoDepthResolution(0.5, f, b) * 100, 0.33, 0.015);
  EXPECT_NEAR(StereoDepthResolution(0.6, f, b) * 100, 0.49, 0.005);
  EXPECT_NEAR(StereoDepthResolution(1.0, f, b) * 100, 1.35, 0.02);
  EXPECT_NEAR(StereoDepthResolution(1.5, f, b) * 100, 3.05, 0.03);
}

// ---------------------------------------------------------------------------------------
// A rendered plane at 0.5 m: plane fit residual and distance within Eq. 2.7 (3.3 mm).
// ---------------------------------------------------------------------------------------
// The face's pixels with a match, as a cloud.
PointCloud FaceCloud(const StereoCloudResult& s, const RenderedPlane& p) {
  cv::Mat depth_on_face(s.depth.size(), CV_32FC1, cv::Scalar(0));
  s.depth.copyTo(depth_on_face, p.face);
  return CloudFromDepth(depth_on_face, cv::Mat(), p.camera);
}

class StereoPlane : public ::testing::TestWithParam<StereoMode> {};

TEST_P(StereoPlane, RecoversThePlaneWithinEq2_7) {
  const RenderedPlane& p = RenderPlane();
  StereoMatcherSettings settings;
  settings.mode = GetParam();
  const StereoCloudResult s =
      StereoCloud(p.frame.left_rgb, p.frame.right_rgb, p.camera, 0.05, settings);
  const PointCloud face = FaceCloud(s, p);
  // Columns left of min + num disparities cannot match; the rest of the face must.
  cv::Mat matchable = p.face.clone();
  matchable.colRange(0, s.stereo.min_disparity + s.stereo.num_disparities).setTo(0);
  const double valid_fraction =
      static_cast<double>(face.size()) / static_cast<double>(cv::countNonZero(matchable));
  ASSERT_GT(face.size(), 50000u);

  const PlaneFit fit = FitPlane(face);
  const double tolerance = 3.3e-3;  // Table 2.1 at 0.5 m (Eq. 2.7 gives 3.41 mm)
  const double tilt_deg = std::acos(std::min(1.0, fit.normal.z())) * 180.0 / kPi;
  std::printf(
      "%s plane: %zu points (%.1f %% of the matchable face), distance %.2f mm off, "
      "residual RMS %.3f mm, tilt %.3f deg, Table 2.1: %.2f mm, %.1f ms\n",
      StereoModeName(GetParam()), face.size(), 100 * valid_fraction, (fit.distance - 0.5) * 1e3,
      fit.rms * 1e3, tilt_deg, tolerance * 1e3, s.stereo.ms);
  EXPECT_NEAR(fit.distance, 0.5, tolerance);
  EXPECT_LT(fit.rms, tolerance);
  // Measured: RMS 0.30 mm (SGBM) and 0.43 mm (census), tilt < 0.01 deg, > 99.9 % matched,
  // distance 0.45-0.8 mm too far (a disparity bias of -0.07 to -0.11 px).
  EXPECT_LT(fit.rms, 0.6e-3);
  EXPECT_LT(tilt_deg, 0.5);
  EXPECT_GT(valid_fraction, 0.97);
}

INSTANTIATE_TEST_SUITE_P(Modes, StereoPlane,
                         ::testing::Values(StereoMode::kSgbm3Way, StereoMode::kSgbm,
                                           StereoMode::kCensusSgm),
                         [](const auto& param_info) {
                           switch (param_info.param) {
                             case StereoMode::kSgbm3Way:
                               return std::string("Sgbm3Way");
                             case StereoMode::kSgbm:
                               return std::string("Sgbm");
                             case StereoMode::kHh:
                               return std::string("Hh");
                             case StereoMode::kCensusSgm:
                               return std::string("CensusSgm");
                           }
                           return std::string("Unknown");
                         });

// The leftmost columns: the matchers search a column's whole range or not at all, so
// without padding the DisparityReach leftmost columns have no match; padded with black
// columns, a pixel of the plane at 0.5 m (73.25 px) is matched from where its window lies
// in the right image, and the pixels the right camera does not see stay (mostly) invalid.
TEST(Stereo, LeftPaddingMatchesTheLeftmostColumns) {
  static const RenderedPlane p = MakePlane(0.4);
  const double d_true = p.camera.fx * 0.05 / 0.5;
  for (const StereoMode mode : {StereoMode::kSgbm3Way, StereoMode::kCensusSgm}) {
    StereoMatcherSettings settings;
    settings.mode = mode;
    const int reach = DisparityReach(p.camera, 0.05, settings);
    ASSERT_EQ(reach, 128);
    const StereoResult plain =
        ComputeDisparity(p.frame.left_rgb, p.frame.right_rgb, p.camera, 0.05, settings);
    const StereoResult padded =
        ComputeDisparity(p.frame.left_rgb, p.frame.right_rgb, p.camera, 0.05, settings, reach);
    ASSERT_EQ(padded.disparity.size(), plain.disparity.size());
    // Seen by both cameras with the whole 5x5 window: columns d + 3 on; not seen: below d.
    const int seen_from = static_cast<int>(std::ceil(d_true)) + 3;
    int seen = 0, seen_valid = 0, seen_plain = 0, unseen = 0, unseen_valid = 0;
    std::vector<double> errors;
    for (int y = 0; y < p.face.rows; ++y) {
      for (int x = 0; x < reach; ++x) {
        if (!p.face.at<uchar>(y, x)) continue;
        const float d = padded.disparity.at<float>(y, x);
        if (x >= seen_from) {
          ++seen;
          seen_plain += plain.disparity.at<float>(y, x) > 0.0f;
          if (d > 0.0f) {
            ++seen_valid;
            errors.push_back(std::abs(d - d_true));
          }
        } else if (x < static_cast<int>(d_true)) {
          ++unseen;
          unseen_valid += d > 0.0f;
        }
      }
    }
    ASSERT_GT(seen, 10000);
    ASSERT_GT(unseen, 10000);
    std::sort(errors.begin(), errors.end());
    const double median = errors.empty() ? 1e9 : errors[errors.size() / 2];
    const double p95 = errors.empty() ? 1e9 : errors[errors.size() * 95 / 100];
    std::printf(
        "%s, columns %d-%d: %d of %d face pixels matched (%d without padding), |error| median "
        "%.3f px, p95 %.3f px; columns below %.0f (not seen by the right camera): %d of %d "
        "matched\n",
        StereoModeName(mode), seen_from, reach - 1, seen_valid, seen, seen_plain, median, p95,
        d_true, unseen_valid, unseen);
    EXPECT_EQ(seen_plain, 0);
    EXPECT_GT(seen_valid, 0.97 * seen);
    EXPECT_LT(median, 0.25);
    EXPECT_LT(p95, 1.0);
    EXPECT_LT(unseen_valid, 0.1 * unseen);
    // Farther right the padding changes no more than the SGM paths' start.
    int both = 0, differ = 0;
    for (int y = 0; y < p.face.rows; ++y) {
      for (int x = reach + 64; x < p.face.cols; ++x) {
        if (!p.face.at<uchar>(y, x)) continue;
        const float a = plain.disparity.at<float>(y, x), b = padded.disparity.at<float>(y, x);
        if (a > 0.0f && b > 0.0f) ++both, differ += std::abs(a - b) > 0.5f;
      }
    }
    EXPECT_LT(differ, 0.001 * both) << differ << " of " << both;
  }
  try {
    ComputeDisparity(p.frame.left_rgb, p.frame.right_rgb, p.camera, 0.05, {}, -1);
    ADD_FAILURE() << "no exception for pad_left -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pad_left"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// The twin's hand: stereo depth against the true depth inside the hand mask.
// ---------------------------------------------------------------------------------------
struct HandBounds {
  StereoMode mode;
  double extra_invalid;  ///< allowed invalid fraction beyond the occluded one
};

class StereoHand : public ::testing::TestWithParam<HandBounds> {};

TEST_P(StereoHand, MedianErrorBelowEq2_7PerDepthBin) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  StereoMatcherSettings settings;
  settings.mode = GetParam().mode;
  const StereoResult stereo =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  const cv::Mat depth = DepthFromDisparity(stereo.disparity, h.camera, h.baseline);
  const DepthEvaluation e =
      EvaluateDepth(depth, h.left_depth, h.hand_mask, h.camera.fx, h.baseline);
  DumpPngs(h, stereo, depth, settings.mode == StereoMode::kCensusSgm ? "census" : "sgbm");

  std::printf("%s on the hand (%.1f ms): |z - z_true| in mm\n", StereoModeName(settings.mode),
              stereo.ms);
  std::printf("  bin (m)      pixels  invalid  median    mean     RMS     p95   bias  Eq.2.7\n");
  for (const DepthErrorStats& b : e.bins) {
    if (b.pixels == 0) continue;
    std::printf("  %.2f-%.2f %8zu  %6.1f%%  %6.2f  %6.2f  %6.2f  %6.2f  %5.2f  %6.2f\n", b.z_min,
                b.z_max, b.pixels, 100 * b.invalid_fraction, b.median_abs * 1e3, b.mean_abs * 1e3,
                b.rms * 1e3, b.p95_abs * 1e3, b.mean_signed * 1e3, b.predicted * 1e3);
  }
  const double occluded = OccludedFraction(h, h.hand_mask);
  std::printf("  all       %8zu  %6.1f%%  %6.2f  %6.2f  %6.2f  %6.2f  %5.2f   (occluded %.1f%%)\n",
              e.all.pixels, 100 * e.all.invalid_fraction, e.all.median_abs * 1e3,
              e.all.mean_abs * 1e3, e.all.rms * 1e3, e.all.p95_abs * 1e3, e.all.mean_signed * 1e3,
              100 * occluded);

  // The hand lies at 0.35-0.50 m in this view.
  ASSERT_GT(e.all.pixels, 40000u);
  int bins_checked = 0;
  for (const DepthErrorStats& b : e.bins) {
    if (b.pixels < 1000) continue;
    ++bins_checked;
    EXPECT_LT(b.median_abs, b.predicted) << b.z_min << "-" << b.z_max << " m";
    EXPECT_LT(std::abs(b.mean_signed), 0.5 * b.predicted) << "bias, " << b.z_min << " m";
  }
  EXPECT_GE(bins_checked, 2);
  // Pixels the right camera cannot see (1.2 % of the hand) have no match; beyond those the
  // matchers lose 0.7 % (SGBM) and 0.9 % (census) of the hand.
  EXPECT_LT(e.all.invalid_fraction, occluded + GetParam().extra_invalid);
}

INSTANTIATE_TEST_SUITE_P(Modes, StereoHand,
                         ::testing::Values(HandBounds{StereoMode::kSgbm3Way, 0.02},
                                           HandBounds{StereoMode::kCensusSgm, 0.02}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.mode == StereoMode::kCensusSgm
                                                  ? "CensusSgm"
                                                  : "Sgbm3Way");
                         });

// The coupled sub-pixel refinement (11x11, 3 steps) on the twin's hand view (SGBM): the median
// depth error falls (measured 0.58 -> 0.45 mm, +31 ms), no pixel moves by more than 1 px from its
// match and none gains or loses validity; off, the disparity is the matcher's. On the rendered
// plane it over-corrects instead (0.76 mm too far -> 0.68 mm too near, residual 0.30 -> 1.0 mm): it
// is a choice of the recover scenarios, not a default (scenarios/README.md).
TEST(Stereo, SubpixelRefinementOnTheHand) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  StereoMatcherSettings settings;
  const StereoResult matched =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  settings.subpixel_radius = 5;
  settings.subpixel_iterations = 3;  // more drift (Stereo.WindowRefinementTakesOutPixelLocking)
  settings.subpixel_method = SubpixelMethod::kCoupled;
  const StereoResult refined =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  auto median = [&](const StereoResult& r) {
    const cv::Mat depth = DepthFromDisparity(r.disparity, h.camera, h.baseline);
    return EvaluateDepth(depth, h.left_depth, h.hand_mask, h.camera.fx, h.baseline).all.median_abs;
  };
  const double m0 = median(matched), m1 = median(refined);
  std::printf("hand, median |z - z_true|: %.3f -> %.3f mm, %.1f -> %.1f ms\n", m0 * 1e3, m1 * 1e3,
              matched.ms, refined.ms);
  EXPECT_LT(m1, 0.9 * m0);
  const cv::Mat valid0 = matched.disparity > 0.0f, valid1 = refined.disparity > 0.0f;
  EXPECT_EQ(cv::countNonZero(valid0 != valid1), 0);
  cv::Mat moved = cv::abs(refined.disparity - matched.disparity);
  double max_moved = 0.0;
  cv::minMaxLoc(moved, nullptr, &max_moved, nullptr, nullptr, valid0);
  EXPECT_LE(max_moved, 1.0 + 1e-6);
  EXPECT_GT(max_moved, 0.01);
  settings.subpixel_radius = 0;
  const StereoResult off =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  EXPECT_EQ(cv::countNonZero(off.disparity != matched.disparity), 0);
}

// The window refinement (SubpixelMethod::kWindow, 5x5 as default.yaml) against SGBM's pixel
// locking: on the hand the mean disparity error by fractional true disparity (10 bins)
// spans -0.07..+0.12 px as matched (stripes across the palm) and is flat after it; the RMS
// does not grow with more iterations (the coupled refinement's does: 0.25 -> 0.30 px at 3,
// 0.46 at 10); on the fronto-parallel plane the distance bias (a disparity bias, as locking
// is constant on it) falls.
TEST(Stereo, WindowRefinementTakesOutPixelLocking) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const double fb = h.camera.fx * h.baseline;
  struct Stats {
    double spread = 0.0, rms = 0.0;
  };
  auto stats = [&](const cv::Mat& disparity) {
    std::vector<double> sum(10, 0.0), count(10, 0.0);
    double sq = 0.0, n = 0.0;
    for (int v = 0; v < disparity.rows; ++v) {
      for (int u = 0; u < disparity.cols; ++u) {
        const float d = disparity.at<float>(v, u), z = h.left_depth.at<float>(v, u);
        if (!h.hand_mask.at<std::uint8_t>(v, u) || !(d > 0.0f) || !(z > 0.0f)) continue;
        const double truth = fb / z, e = d - truth;
        if (std::abs(e) > 2.0) continue;  // false matches
        const int bin = std::min(9, static_cast<int>((truth - std::floor(truth)) * 10.0));
        sum[bin] += e, count[bin] += 1.0, sq += e * e, n += 1.0;
      }
    }
    double lo = 1e9, hi = -1e9;
    for (int b = 0; b < 10; ++b) {
      EXPECT_GT(count[b], 500.0);
      lo = std::min(lo, sum[b] / count[b]), hi = std::max(hi, sum[b] / count[b]);
    }
    return Stats{hi - lo, std::sqrt(sq / n)};
  };
  StereoMatcherSettings settings;
  const Stats matched =
      stats(ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings).disparity);
  settings.subpixel_radius = 2;
  settings.subpixel_iterations = 5;
  const StereoResult refined =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  const Stats window = stats(refined.disparity);
  settings.subpixel_iterations = 20;
  const Stats longer =
      stats(ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings).disparity);
  std::printf(
      "hand: locking spread %.3f -> %.3f px, RMS %.3f -> %.3f px (20 steps: %.3f), %.1f ms\n",
      matched.spread, window.spread, matched.rms, window.rms, longer.rms, refined.ms);
  EXPECT_GT(matched.spread, 0.12);
  EXPECT_LT(window.spread, 0.05);
  EXPECT_LT(window.rms, matched.rms);
  EXPECT_LT(longer.rms, window.rms + 0.005);

  // The plane: its fitted distance, matched and refined.
  const RenderedPlane& p = RenderPlane();
  auto distance_off = [&](const StereoMatcherSettings& st) {
    const StereoCloudResult s =
        StereoCloud(p.frame.left_rgb, p.frame.right_rgb, p.camera, 0.05, st);
    return FitPlane(FaceCloud(s, p)).distance - 0.5;
  };
  StereoMatcherSettings plain;
  settings.subpixel_iterations = 5;
  const double off_matched = distance_off(plain), off_refined = distance_off(settings);
  std::printf("plane at 0.5 m: %.3f -> %.3f mm off\n", off_matched * 1e3, off_refined * 1e3);
  EXPECT_LT(std::abs(off_refined), 0.5 * std::abs(off_matched));
  // The mask limits the work: nothing outside it moves.
  cv::Mat disparity =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, plain).disparity;
  const cv::Mat before = disparity.clone();
  cv::Mat mask(disparity.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(300, 200, 100, 80)).setTo(255);
  RefineDisparityWindows(disparity, h.left_rgb, h.right_rgb, mask, 2, 5);
  const cv::Mat moved = disparity != before;
  EXPECT_GT(cv::countNonZero(moved(cv::Rect(300, 200, 100, 80))), 1000);
  EXPECT_EQ(cv::countNonZero(moved) - cv::countNonZero(moved(cv::Rect(300, 200, 100, 80))), 0);
  // And the refined pixels of the mask are those of refining everywhere.
  const cv::Mat all = refined.disparity(cv::Rect(300, 200, 100, 80));
  EXPECT_EQ(cv::countNonZero(all != disparity(cv::Rect(300, 200, 100, 80))), 0);
  // On one thread, the same.
  cv::Mat one = before.clone();
  RefineDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 5, 1);
  EXPECT_EQ(cv::countNonZero(one != disparity), 0);
  EXPECT_THROW(RefineDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 5, 0),
               std::invalid_argument);
  EXPECT_THROW(RefineDisparityWindows(disparity, h.left_rgb, h.right_rgb, mask, 0, 5),
               std::invalid_argument);
  EXPECT_THROW(
      RefineDisparityWindows(disparity, h.left_rgb, h.right_rgb, cv::Mat(10, 10, CV_8UC1), 2, 5),
      std::invalid_argument);
}

// The quadric windows on synthetic data with a known answer: a dome of disparity
// d = 40 - k r^2 (k = 0.01 px / px^2, so the plane a 5x5 window is fitted by misses its
// corners by 0.08 px), the left image the right one's continuous texture seen through it,
// L(x, y) = T(x - d(x, y), y), R = T; the matcher's answer d rounded to whole pixels. Fitted
// by planes the windows' centres come out low by about k <u^2 + v^2> (0.04 px); by quadrics
// they come out right (measured: -0.0406 -> -0.0009 px, RMS 0.0447 -> 0.0093 px).
TEST(Stereo, QuadricWindowsRecoverAKnownDome) {
  const int cols = 260, rows = 200;
  const double cx = 130.0, cy = 100.0, k = 0.01;
  auto texture = [](double x, double y) {
    return 128.0 + 40.0 * std::sin(0.9 * x + 0.3 * y) + 30.0 * std::sin(0.37 * x - 0.8 * y + 1.0) +
           25.0 * std::sin(1.7 * x + 1.1 * y + 2.0);
  };
  cv::Mat left(rows, cols, CV_8UC3), right(rows, cols, CV_8UC3);
  cv::Mat truth(rows, cols, CV_32FC1), matched(rows, cols, CV_32FC1);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const double d = 40.0 - k * ((x - cx) * (x - cx) + (y - cy) * (y - cy));
      truth.at<float>(y, x) = static_cast<float>(d);
      matched.at<float>(y, x) = static_cast<float>(std::round(d));
      const auto l = cv::saturate_cast<std::uint8_t>(texture(x - d, y));
      const auto r = cv::saturate_cast<std::uint8_t>(texture(x, y));
      left.at<cv::Vec3b>(y, x) = cv::Vec3b(l, l, l);
      right.at<cv::Vec3b>(y, x) = cv::Vec3b(r, r, r);
    }
  }
  cv::Mat inner(rows, cols, CV_8UC1, cv::Scalar(0));
  cv::circle(inner, cv::Point(130, 100), 40, cv::Scalar(255), cv::FILLED);
  auto mean_error = [&](SubpixelMethod method, int iterations, double* rms) {
    cv::Mat d = matched.clone();
    RefineDisparityWindows(d, left, right, cv::Mat(), 2, iterations, 2, method);
    double sum = 0.0, sq = 0.0, n = 0.0;
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (!inner.at<std::uint8_t>(y, x)) continue;
        const double e = d.at<float>(y, x) - truth.at<float>(y, x);
        sum += e, sq += e * e, n += 1.0;
      }
    }
    *rms = std::sqrt(sq / n);
    return sum / n;
  };
  double rms_plane = 0.0, rms_quadric = 0.0;
  const double plane = mean_error(SubpixelMethod::kWindow, 5, &rms_plane);
  const double quadric = mean_error(SubpixelMethod::kQuadric, 3, &rms_quadric);
  std::printf("dome: mean disparity error %.4f px (plane) -> %.4f px (quadric), RMS %.4f -> %.4f\n",
              plane, quadric, rms_plane, rms_quadric);
  EXPECT_LT(plane, -0.02);
  EXPECT_LT(std::abs(quadric), 0.25 * std::abs(plane));
  EXPECT_LT(rms_quadric, 0.5 * rms_plane);
}

// The quadric windows (SubpixelMethod::kQuadric, 2 + 3 steps as recover_base.yaml) against
// the plane ones (kWindow, 5 steps) on the twin's hand. A 5x5 window on a convex surface
// fitted by its tangent plane puts the centre too far (its disparity too small) by about
// the window's mean of the surface's quadratic term. Measured: 4 px or more inside the
// silhouette the mean disparity error goes -0.0038 -> +0.0015 px and the RMS 0.1215 ->
// 0.1173 px; in the band along the silhouette (where the surface curves away from the
// camera) -0.0967 -> -0.0855 px, RMS 0.4909 -> 0.4676 px. Then the contract: the mask
// limits the work and gives what refining everywhere gives, the thread count changes
// nothing, the coupled method is refused.
TEST(Stereo, QuadricWindowsFollowTheHandsCurvature) {
  const test::RenderedHand& h = test::RenderDefaultHand();
  const double fb = h.camera.fx * h.baseline;
  // The hand's pixels at least 4 px inside its silhouette (the surface), and the others
  // (the band along the silhouette, where the surface curves away from the camera).
  cv::Mat inner;
  cv::erode(h.hand_mask, inner, cv::Mat::ones(9, 9, CV_8UC1));
  const cv::Mat band = h.hand_mask & ~inner;
  struct Stats {
    double mean = 0.0, rms = 0.0;
  };
  auto stats = [&](const cv::Mat& disparity, const cv::Mat& where) {
    double sum = 0.0, sq = 0.0, n = 0.0;
    for (int v = 0; v < disparity.rows; ++v) {
      for (int u = 0; u < disparity.cols; ++u) {
        const float d = disparity.at<float>(v, u), z = h.left_depth.at<float>(v, u);
        if (!where.at<std::uint8_t>(v, u) || !(d > 0.0f) || !(z > 0.0f)) continue;
        const double e = d - fb / z;
        if (std::abs(e) > 2.0) continue;  // false matches
        sum += e, sq += e * e, n += 1.0;
      }
    }
    return Stats{sum / n, std::sqrt(sq / n)};
  };
  StereoMatcherSettings settings;
  settings.subpixel_radius = 2;
  settings.subpixel_iterations = 5;
  const cv::Mat plane =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings).disparity;
  settings.subpixel_method = SubpixelMethod::kQuadric;
  settings.subpixel_iterations = 3;
  const StereoResult refined =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  const Stats in_plane = stats(plane, inner), in_quadric = stats(refined.disparity, inner);
  const Stats band_plane = stats(plane, band), band_quadric = stats(refined.disparity, band);
  std::printf("hand inside: mean disparity error %.4f -> %.4f px, RMS %.4f -> %.4f px\n",
              in_plane.mean, in_quadric.mean, in_plane.rms, in_quadric.rms);
  std::printf("hand band: mean disparity error %.4f -> %.4f px, RMS %.4f -> %.4f px\n",
              band_plane.mean, band_quadric.mean, band_plane.rms, band_quadric.rms);
  EXPECT_LT(in_plane.mean, -0.002);
  EXPECT_LT(std::abs(in_quadric.mean), 0.5 * std::abs(in_plane.mean));
  EXPECT_LT(in_quadric.rms, in_plane.rms);
  EXPECT_GT(band_quadric.mean, band_plane.mean);
  EXPECT_LT(band_quadric.rms, band_plane.rms);
  StereoMatcherSettings plain;
  cv::Mat disparity =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, plain).disparity;
  const cv::Mat before = disparity.clone();
  const cv::Rect inside(300, 200, 100, 80);
  cv::Mat mask(disparity.size(), CV_8UC1, cv::Scalar(0));
  mask(inside).setTo(255);
  RefineDisparityWindows(disparity, h.left_rgb, h.right_rgb, mask, 2, 3, 2,
                         SubpixelMethod::kQuadric);
  const cv::Mat moved = disparity != before;
  EXPECT_GT(cv::countNonZero(moved(inside)), 1000);
  EXPECT_EQ(cv::countNonZero(moved) - cv::countNonZero(moved(inside)), 0);
  // Refining everywhere gives the same inside the mask: the plane pass ran on the mask grown
  // by what the quadric pass reads.
  EXPECT_EQ(cv::countNonZero(refined.disparity(inside) != disparity(inside)), 0);
  cv::Mat one = before.clone();
  RefineDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 3, 1, SubpixelMethod::kQuadric);
  EXPECT_EQ(cv::countNonZero(one != disparity), 0);
  EXPECT_THROW(
      RefineDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 3, 1, SubpixelMethod::kCoupled),
      std::invalid_argument);
}

// The window refinement both ways (SymmetrizeDisparityWindows). First on synthetic data
// with a known answer: a slanted surface d = 40.3 + 0.03 x - 0.02 y seen through a
// continuous texture, L(x, y) = T(x - d(x, y), y), R = T, the matcher's answer d rounded.
// Both ways find it, so the mean of the two must too, and it can only if each left pixel
// reads the right image's disparity at its own match (x - d: 1.2 px of slope across 40 px).
// Measured: RMS 0.0271 px one way, 0.0216 px both ways. Then on the twin's hand against the
// renderer's depth, by where the background lies.
TEST(Stereo, SymmetricWindowsAverageTwoPartlyIndependentEstimates) {
  const int cols = 260, rows = 200;
  auto texture = [](double x, double y) {
    return 128.0 + 40.0 * std::sin(0.9 * x + 0.3 * y) + 30.0 * std::sin(0.37 * x - 0.8 * y + 1.0) +
           25.0 * std::sin(1.7 * x + 1.1 * y + 2.0);
  };
  auto slanted = [](double x, double y) { return 40.3 + 0.03 * x - 0.02 * y; };
  cv::Mat left(rows, cols, CV_8UC3), right(rows, cols, CV_8UC3), matched(rows, cols, CV_32FC1);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const double d = slanted(x, y);
      matched.at<float>(y, x) = static_cast<float>(std::round(d));
      const auto l = cv::saturate_cast<std::uint8_t>(texture(x - d, y));
      const auto r = cv::saturate_cast<std::uint8_t>(texture(x, y));
      left.at<cv::Vec3b>(y, x) = cv::Vec3b(l, l, l);
      right.at<cv::Vec3b>(y, x) = cv::Vec3b(r, r, r);
    }
  }
  cv::Mat one_way = matched.clone();
  RefineDisparityWindows(one_way, left, right, cv::Mat(), 2, 5);
  cv::Mat both = one_way.clone();
  SymmetrizeDisparityWindows(both, left, right, cv::Mat(), 2, 5);
  double sq1 = 0.0, sq2 = 0.0, n = 0.0, averaged = 0.0;
  for (int y = 10; y < rows - 10; ++y) {
    for (int x = 60; x < cols - 10; ++x) {
      const double truth = slanted(x, y);
      const double e1 = one_way.at<float>(y, x) - truth, e2 = both.at<float>(y, x) - truth;
      sq1 += e1 * e1, sq2 += e2 * e2, n += 1.0;
      if (both.at<float>(y, x) != one_way.at<float>(y, x)) averaged += 1.0;
    }
  }
  std::printf("slanted surface: RMS %.4f px one way, %.4f px both ways (%.1f %% averaged)\n",
              std::sqrt(sq1 / n), std::sqrt(sq2 / n), 100.0 * averaged / n);
  EXPECT_GT(averaged, 0.95 * n);
  EXPECT_LT(std::sqrt(sq2 / n), 0.9 * std::sqrt(sq1 / n));
  EXPECT_LT(std::sqrt(sq2 / n), 0.025);

  // The hand: its pixels with the background (10 mm or more behind them) within 3 px on
  // their left only, on their right only, and the rest.
  const test::RenderedHand& h = test::RenderDefaultHand();
  const double fb = h.camera.fx * h.baseline;
  struct Stats {
    double mean = 0.0, rms = 0.0, n = 0.0;
  };
  auto stats = [&](const cv::Mat& disparity) {
    std::array<Stats, 3> s{};  // background left, right, neither
    for (int v = 0; v < disparity.rows; ++v) {
      for (int u = 0; u < disparity.cols; ++u) {
        const float d = disparity.at<float>(v, u), z = h.left_depth.at<float>(v, u);
        if (!h.hand_mask.at<std::uint8_t>(v, u) || !(d > 0.0f) || !(z > 0.0f)) continue;
        const double e = d - fb / z;
        if (std::abs(e) > 2.0) continue;  // false matches
        bool bg_left = false, bg_right = false;
        for (int q = 1; q <= 3; ++q) {
          const float zl = u - q >= 0 ? h.left_depth.at<float>(v, u - q) : 0.0f;
          const float zr = u + q < disparity.cols ? h.left_depth.at<float>(v, u + q) : 0.0f;
          bg_left = bg_left || !(zl > 0.0f) || zl > z + 0.01f;
          bg_right = bg_right || !(zr > 0.0f) || zr > z + 0.01f;
        }
        Stats& t = s[bg_left && !bg_right ? 0 : (bg_right && !bg_left ? 1 : 2)];
        t.mean += e, t.rms += e * e, t.n += 1.0;
      }
    }
    for (Stats& t : s) t.mean /= t.n, t.rms = std::sqrt(t.rms / t.n);
    return s;
  };
  StereoMatcherSettings settings;
  settings.subpixel_radius = 2;
  settings.subpixel_iterations = 5;
  const StereoResult plain =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  settings.subpixel_symmetric = true;
  const StereoResult symmetric =
      ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, settings);
  const auto s1 = stats(plain.disparity), s2 = stats(symmetric.disparity);
  const char* names[3] = {"background on the left", "background on the right", "inside"};
  for (int k = 0; k < 3; ++k) {
    std::printf("hand, %s (%.0f px): mean %+.4f -> %+.4f px, RMS %.4f -> %.4f px\n", names[k],
                s1[k].n, s1[k].mean, s2[k].mean, s1[k].rms, s2[k].rms);
  }
  std::printf("%.1f -> %.1f ms\n", plain.ms, symmetric.ms);
  // Measured: background on the left -0.264 -> -0.237 px, RMS 0.609 -> 0.598; on the right
  // RMS 0.595 -> 0.589; inside RMS 0.197 -> 0.191 (the two ways' noise partly independent).
  EXPECT_LT(std::abs(s2[0].mean), std::abs(s1[0].mean) - 0.01);
  for (int k = 0; k < 3; ++k) EXPECT_LT(s2[k].rms, s1[k].rms) << names[k];
  EXPECT_LT(s2[2].rms, 0.98 * s1[2].rms);
  // Every pixel stays valid or invalid as it was, and moves by at most 0.5 px.
  const cv::Mat valid1 = plain.disparity > 0.0f, valid2 = symmetric.disparity > 0.0f;
  EXPECT_EQ(cv::countNonZero(valid1 != valid2), 0);
  double max_moved = 0.0;
  cv::minMaxLoc(cv::abs(symmetric.disparity - plain.disparity), nullptr, &max_moved, nullptr,
                nullptr, valid1);
  EXPECT_LE(max_moved, 0.5 + 1e-5);

  // The mask limits the work; the thread count changes nothing; bad input is refused.
  cv::Mat masked = plain.disparity.clone();
  const cv::Rect inside(300, 200, 100, 80);
  cv::Mat mask(masked.size(), CV_8UC1, cv::Scalar(0));
  mask(inside).setTo(255);
  SymmetrizeDisparityWindows(masked, h.left_rgb, h.right_rgb, mask, 2, 5);
  const cv::Mat moved = masked != plain.disparity;
  EXPECT_GT(cv::countNonZero(moved(inside)), 1000);
  EXPECT_EQ(cv::countNonZero(moved) - cv::countNonZero(moved(inside)), 0);
  cv::Mat one = plain.disparity.clone();
  SymmetrizeDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 5, 1);
  EXPECT_EQ(cv::countNonZero(one != masked), 0);
  EXPECT_THROW(SymmetrizeDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 5, 0),
               std::invalid_argument);
  EXPECT_THROW(
      SymmetrizeDisparityWindows(one, h.left_rgb, h.right_rgb, cv::Mat(10, 10, CV_8UC1), 2, 5),
      std::invalid_argument);
  EXPECT_THROW(SymmetrizeDisparityWindows(one, h.left_rgb, h.right_rgb, mask, 2, 5, 2,
                                          SubpixelMethod::kCoupled),
               std::invalid_argument);
  // Disparities no image holds (NaN, inf, beyond the row) are left as they are.
  cv::Mat odd = plain.disparity.clone();
  const float kOdd[] = {std::numeric_limits<float>::quiet_NaN(),
                        std::numeric_limits<float>::infinity(), 1e30f, 780.0f};
  for (int k = 0; k < 4; ++k) odd.at<float>(240, 320 + k) = kOdd[k];
  SymmetrizeDisparityWindows(odd, h.left_rgb, h.right_rgb, cv::Mat(), 2, 5);
  EXPECT_TRUE(std::isnan(odd.at<float>(240, 320)));
  for (int k = 1; k < 4; ++k) EXPECT_EQ(odd.at<float>(240, 320 + k), kOdd[k]);
}

TEST(Stereo, DiscontinuityFilterRemovesPhantomPoints) {
  // Around the hand (its mask grown by 10 px), pixels more than 1 cm off the true depth are
  // phantoms (mixed pixels between the hand and the background, whatever the background's
  // depth); the filter must remove most of them and few good pixels.
  const test::RenderedHand& h = test::RenderDefaultHand();
  cv::Mat around;
  cv::dilate(h.hand_mask, around, cv::Mat(), cv::Point(-1, -1), 10);
  auto count = [&](const StereoMatcherSettings& s, int* good) {
    const StereoResult r = ComputeDisparity(h.left_rgb, h.right_rgb, h.camera, h.baseline, s);
    const cv::Mat z = DepthFromDisparity(r.disparity, h.camera, h.baseline);
    int phantoms = 0;
    *good = 0;
    for (int i = 0; i < static_cast<int>(z.total()); ++i) {
      const float est = z.at<float>(i), truth = h.left_depth.at<float>(i);
      if (!(est > 0.0f) || !around.at<std::uint8_t>(i)) continue;
      (std::abs(est - truth) > 0.01f ? phantoms : *good) += 1;
    }
    return phantoms;
  };
  StereoMatcherSettings plain;
  plain.mode = StereoMode::kCensusSgm;
  StereoMatcherSettings filtered = plain;
  filtered.discontinuity_jump = 1.0;
  int good_plain = 0, good_filtered = 0;
  const int phantoms_plain = count(plain, &good_plain);
  const int phantoms_filtered = count(filtered, &good_filtered);
  std::printf("phantom pixels (> 1 cm off): %d -> %d; good pixels %d -> %d\n", phantoms_plain,
              phantoms_filtered, good_plain, good_filtered);
  // Measured: 6068 -> 4167 phantoms, 48931 -> 46751 good pixels.
  EXPECT_LT(phantoms_filtered, 0.8 * phantoms_plain);
  EXPECT_GT(good_filtered, 0.9 * good_plain);
}

// ---------------------------------------------------------------------------------------
// Input contracts.
// ---------------------------------------------------------------------------------------
TEST(Stereo, InputContracts) {
  const PinholeCamera cam;
  const cv::Mat rgb(580, 780, CV_8UC3, cv::Scalar(0, 0, 0));
  auto throws = [&](const cv::Mat& l, const cv::Mat& r, double b, const StereoMatcherSettings& s,
                    const std::string& word) {
    try {
      ComputeDisparity(l, r, cam, b, s);
      ADD_FAILURE() << "no exception, expected one naming " << word;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  const StereoMatcherSettings ok;
  throws(cv::Mat(), rgb, 0.05, ok, "left");
  throws(cv::Mat(580, 780, CV_8UC1), rgb, 0.05, ok, "left");
  throws(rgb, cv::Mat(480, 640, CV_8UC3), 0.05, ok, "right");
  throws(rgb, rgb, 0.0, ok, "baseline");
  throws(rgb, rgb, std::numeric_limits<double>::quiet_NaN(), ok, "baseline");
  StereoMatcherSettings s = ok;
  s.block_size = 4;
  throws(rgb, rgb, 0.05, s, "block_size");
  s = ok;
  s.min_depth = 0.8;
  throws(rgb, rgb, 0.05, s, "max_depth");
  s = ok;
  s.min_depth = 0.02;  // 1831 px of disparity: wider than the image
  throws(rgb, rgb, 0.05, s, "depth range");
  s = ok;
  s.uniqueness_ratio = 120;
  throws(rgb, rgb, 0.05, s, "uniqueness_ratio");
  s = ok;
  s.mode = StereoMode::kCensusSgm;
  s.block_size = 9;
  throws(rgb, rgb, 0.05, s, "block_size");
  s.block_size = 5;
  s.p2 = 5000;
  throws(rgb, rgb, 0.05, s, "p2");
  s = ok;
  s.discontinuity_jump = -1.0;
  throws(rgb, rgb, 0.05, s, "discontinuity_jump");
  s = StereoMatcherSettings{};
  s.subpixel_radius = 11;
  throws(rgb, rgb, 0.05, s, "subpixel_radius");
  s = StereoMatcherSettings{};
  s.subpixel_iterations = 0;
  throws(rgb, rgb, 0.05, s, "subpixel_iterations");

  EXPECT_THROW(DepthFromDisparity(cv::Mat(2, 2, CV_16SC1), cam, 0.05), std::invalid_argument);
  EXPECT_THROW(DepthFromDisparity(cv::Mat(2, 2, CV_32FC1), cam, -0.05), std::invalid_argument);

  const cv::Mat z(4, 4, CV_32FC1, cv::Scalar(0.5f));
  const cv::Mat mask(4, 4, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(EvaluateDepth(z, z, cv::Mat(4, 4, CV_32FC1), 700, 0.05), std::invalid_argument);
  EXPECT_THROW(EvaluateDepth(z, cv::Mat(3, 4, CV_32FC1), mask, 700, 0.05), std::invalid_argument);
  EXPECT_THROW(EvaluateDepth(cv::Mat(4, 4, CV_64FC1), z, mask, 700, 0.05), std::invalid_argument);
  EXPECT_THROW(EvaluateDepth(z, z, mask, 0.0, 0.05), std::invalid_argument);
  DepthEvaluationSettings bad_bins;
  bad_bins.bin_edges = {0.4, 0.3};
  EXPECT_THROW(EvaluateDepth(z, z, mask, 700, 0.05, bad_bins), std::invalid_argument);
}

TEST(DepthEvaluation, StatisticsOfAKnownErrorImage) {
  // True depth 0.32 m (first bin) and 0.52 m (fifth); errors +1, -2, +3 mm and one invalid
  // pixel in the first bin, +4 mm in the fifth; one pixel outside the mask.
  cv::Mat truth(1, 6, CV_32FC1), est(1, 6, CV_32FC1);
  const float t[6] = {0.32f, 0.32f, 0.32f, 0.32f, 0.52f, 0.32f};
  const float e[6] = {0.321f, 0.318f, 0.323f, 0.0f, 0.524f, 0.4f};
  for (int i = 0; i < 6; ++i) {
    truth.at<float>(i) = t[i];
    est.at<float>(i) = e[i];
  }
  cv::Mat mask(1, 6, CV_8UC1, cv::Scalar(255));
  mask.at<std::uint8_t>(5) = 0;
  const DepthEvaluation ev = EvaluateDepth(est, truth, mask, 732.5, 0.05);
  ASSERT_EQ(ev.bins.size(), 8u);
  const DepthErrorStats& b0 = ev.bins[0];
  EXPECT_EQ(b0.pixels, 4u);
  EXPECT_EQ(b0.valid, 3u);
  EXPECT_DOUBLE_EQ(b0.invalid_fraction, 0.25);
  EXPECT_NEAR(b0.mean_signed, 2e-3 / 3, 1e-6);
  EXPECT_NEAR(b0.mean_abs, 2e-3, 1e-6);
  EXPECT_NEAR(b0.median_abs, 2e-3, 1e-6);
  EXPECT_NEAR(b0.rms, std::sqrt(14.0 / 3) * 1e-3, 1e-6);
  EXPECT_NEAR(b0.p95_abs, 3e-3, 1e-6);
  EXPECT_NEAR(b0.predicted, 0.325 * 0.325 / (0.05 * 732.5) * 0.5, 1e-12);
  EXPECT_EQ(ev.bins[4].pixels, 1u);
  EXPECT_NEAR(ev.bins[4].median_abs, 4e-3, 1e-6);
  EXPECT_EQ(ev.bins[1].pixels, 0u);
  EXPECT_EQ(ev.all.pixels, 5u);
  EXPECT_EQ(ev.all.valid, 4u);
}

}  // namespace
}  // namespace twinbench
