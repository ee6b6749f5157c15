// Off-screen stereo rendering against independent oracles: MuJoCo's ray casting and a
// textured box of known geometry for depth and labels, a raw MuJoCo render for the noise-free
// image, and the noise model's own statistics.
//
// Set TWINBENCH_RENDER_DUMP_DIR to a directory to also write the twin's left/right RGB, a
// depth visualisation and the label image as PNGs there (for looking at, not checked).
#include "sim/stereo_renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/mujoco_handles.hpp"
#include "test_paths.hpp"
#include "tools/image_io.hpp"

namespace twinbench {
namespace {

constexpr double kPi = 3.14159265358979323846;
// fovy of f = 732.5 px at H = 580 (tools/gen_models.py).
constexpr const char* kFovyDeg = "43.197665";

// A box whose front face is the plane y = 0.5 m in front of two cameras at height 1 m that
// look along +y, 0.05 m apart; behind it to the right a plate tilted about two axes. The box
// is off-centre vertically so that an image flipped upside down cannot pass. A sphere in
// geom group 3 (visible by default), one in group 4 and a site in front of the box (both
// never visible with the default background), and a joint whose decoration would show.
std::string TestMjcf(const std::string& cameras, int offwidth = 780, int offsamples = 0) {
  return std::string(R"(<mujoco model="stereo_renderer_test">
  <visual>
    <global offwidth=")") +
         std::to_string(offwidth) + R"(" offheight="580"/>
    <quality offsamples=")" +
         std::to_string(offsamples) + R"("/>
    <map znear="0.01" zfar="50"/>
  </visual>
  <statistic extent="1" center="0 0.5 1"/>
  <asset>
    <texture name="grid" type="cube" builtin="checker" mark="random" random="0.4"
             rgb1="0.8 0.8 0.8" rgb2="0.3 0.3 0.3" markrgb="0.9 0.1 0.1" width="64" height="64"/>
    <material name="grid" texture="grid"/>
  </asset>
  <worldbody>
    <light pos="0.3 0 2" dir="0 0.3 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
)" + cameras +
         R"(
    <site name="marker" pos="0.02 0.3 1.02" size="0.03" rgba="1 0 0 1"/>
    <body name="target" pos="0 0.6 1.03">
      <joint name="hinge" type="hinge" axis="0 0 1" pos="0 -0.2 0"/>
      <geom name="front" type="box" size="0.12 0.1 0.09" material="grid"/>
    </body>
    <body name="plate" pos="0.17 0.7 1" euler="20 0 -30">
      <geom name="tilted" type="box" size="0.08 0.005 0.15" material="grid"/>
    </body>
    <geom name="semi" type="sphere" pos="-0.18 0.45 0.92" size="0.02" group="3" rgba="0 0 1 1"/>
    <geom name="clutter" type="sphere" pos="-0.05 0.4 1.05" size="0.02" group="4" rgba="0 1 0 1"/>
  </worldbody>
</mujoco>
)";
}

std::string StereoCameras() {
  return std::string(R"(    <camera name="left" pos="-0.025 0 1" xyaxes="1 0 0 0 0 1" fovy=")") +
         kFovyDeg +
         R"("/>
    <camera name="right" pos="0.025 0 1" xyaxes="1 0 0 0 0 1" fovy=")" +
         kFovyDeg + R"("/>)";
}

std::string WriteTempMjcf(const std::string& name, const std::string& xml) {
  const std::string path = ::testing::TempDir() + "/" + name + ".xml";
  std::ofstream(path) << xml;
  return path;
}

struct Sim {
  MjModelPtr model;
  MjDataPtr data;
};

Sim LoadTestModel() {
  Sim s;
  s.model = LoadMjcf(WriteTempMjcf("stereo_renderer_test", TestMjcf(StereoCameras())));
  s.data = MakeData(s.model.get());
  mj_forward(s.model.get(), s.data.get());
  return s;
}

void ExpectNoMujocoWarnings(const mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) EXPECT_EQ(d->warning[i].number, 0) << "warning " << i;
}

// Distance along the optical axis to the surface MuJoCo's ray caster finds through the
// centre of pixel (u, v) (row 0 at the top) of camera `cam`, or -1; `geom` gets its id.
double RayDepth(const mjModel* m, const mjData* d, int cam, const CameraIntrinsics& k, double u,
                double v, const mjtByte* groups, int* geom) {
  // MuJoCo cameras look along their -z with +y up; the optical axis component is 1.
  const double dir_cam[3] = {(u - k.cx) / k.fx, -(v - k.cy) / k.fy, -1.0};
  const mjtNum* R = d->cam_xmat + 9 * cam;
  mjtNum dir_world[3];
  for (int i = 0; i < 3; ++i) {
    dir_world[i] = R[3 * i] * dir_cam[0] + R[3 * i + 1] * dir_cam[1] + R[3 * i + 2] * dir_cam[2];
  }
  return mj_ray(m, d, d->cam_xpos + 3 * cam, dir_world, groups, 1, -1, geom);
}

// Checks depth and labels of both cameras against mj_ray on a pixel grid. Pixels whose
// neighbours one pixel away see another geom are edges and skipped.
// Boxes and planes are rendered exactly: depth to `flat_tolerance` and the label, at every
// pixel. Spheres, capsules and cylinders are drawn as facets (28 slices, 16 stacks) inside
// the true surface. Where seen within ~70 deg of head-on (neighbouring rays differ < 3 mm in
// depth) their depth is 0-3% of the radius deeper than the ray caster's exact surface, and
// where two of them intersect the facets can move the visible one by a pixel; so a curved
// pixel passes if its label matches and its depth lies in [z - flat_tolerance, z + 5% r],
// and at most 1% of the curved pixels may fail.
struct RayCheck {
  int misses = 0, flat = 0, curved = 0, curved_failed = 0;
  std::map<int, int> per_geom;
};
RayCheck CheckAgainstRays(const mjModel* m, const mjData* d, const StereoFrame& frame,
                          const CameraIntrinsics& k, const mjtByte* groups, int step,
                          double flat_tolerance) {
  RayCheck check;
  const double zfar = m->vis.map.zfar * m->stat.extent;
  for (int side = 0; side < 2; ++side) {
    const int cam = RequireId(m, mjOBJ_CAMERA, side == 0 ? "left" : "right");
    const cv::Mat& depth = side == 0 ? frame.left_depth : frame.right_depth;
    const cv::Mat& labels = side == 0 ? frame.left_labels : frame.right_labels;
    for (int v = 1; v < k.height - 1; v += step) {
      for (int u = 1; u < k.width - 1; u += step) {
        int geom = -1;
        const double z = RayDepth(m, d, cam, k, u, v, groups, &geom);
        bool interior = true;
        double slope = 0.0;  // largest depth difference to a neighbour (m)
        for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
          int other = -1;
          const double z_other = RayDepth(m, d, cam, k, u + du, v + dv, groups, &other);
          interior = interior && other == geom;
          slope = std::max(slope, std::abs(z_other - z));
        }
        if (!interior) continue;
        const float rendered = depth.at<float>(v, u);
        const int label = labels.empty() ? -2 : labels.at<int>(v, u);
        const std::string where = "side " + std::to_string(side) + " pixel " + std::to_string(u) +
                                  "," + std::to_string(v) + " geom " + std::to_string(geom);
        if (geom < 0) {
          ++check.misses;
          EXPECT_GT(rendered, 0.999 * zfar) << where;
          if (!labels.empty()) {
            EXPECT_EQ(label, -1) << where;
          }
          continue;
        }
        const int body = m->geom_bodyid[geom];
        const int type = m->geom_type[geom];
        if (type == mjGEOM_BOX || type == mjGEOM_PLANE) {
          ++check.flat;
          ++check.per_geom[geom];
          EXPECT_NEAR(rendered, z, flat_tolerance) << where;
          if (!labels.empty()) {
            EXPECT_EQ(label, body) << where;
          }
          continue;
        }
        if (slope > 3e-3) continue;
        ++check.curved;
        ++check.per_geom[geom];
        const bool depth_ok =
            rendered > z - flat_tolerance && rendered < z + 0.05 * m->geom_size[3 * geom];
        check.curved_failed += !depth_ok || (!labels.empty() && label != body);
      }
    }
  }
  EXPECT_LE(check.curved_failed, 0.01 * check.curved)
      << check.curved_failed << " of " << check.curved << " curved pixels";
  return check;
}

// ---------------------------------------------------------------------------------------
// 1. Depth and labels against ray casting and the known geometry.
// ---------------------------------------------------------------------------------------
TEST(StereoRenderer, DepthAndLabelsMatchRayCasting) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  StereoRenderer renderer(m, RenderSettings{});
  const CameraIntrinsics k = renderer.intrinsics();
  const StereoFrame frame = renderer.Render(m, s.data.get(), 1);
  ExpectNoMujocoWarnings(s.data.get());
  ASSERT_EQ(frame.left_depth.type(), CV_32FC1);
  ASSERT_EQ(frame.left_labels.type(), CV_32SC1);
  ASSERT_EQ(frame.right_depth.size(), cv::Size(780, 580));

  // The default background shows groups 0-3: the site and the group-4 sphere must not show.
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 1, 0, 0};
  // Planes rendered at pixel centres agree with the ray caster to ~2e-6 m (MEASURED.md);
  // 0.1 mm would still catch a half-pixel shift on the tilted plate (0.3 mm).
  const RayCheck check = CheckAgainstRays(m, s.data.get(), frame, k, groups, 5, 1e-4);
  const int front = RequireId(m, mjOBJ_GEOM, "front");
  const int tilted = RequireId(m, mjOBJ_GEOM, "tilted");
  const int semi = RequireId(m, mjOBJ_GEOM, "semi");
  EXPECT_GT(check.per_geom.at(front), 2000);
  EXPECT_GT(check.per_geom.at(tilted), 500);
  EXPECT_GT(check.per_geom.at(semi), 2);
  EXPECT_GT(check.misses, 2000);

  // Known geometry, without the ray caster: the front face is the plane z = 0.5 m, spanning
  // x in [-0.12, 0.12] and height [0.94, 1.12] m; the left camera is at x = -0.025, the right
  // one at +0.025, both at height 1 m.
  const int target = RequireId(m, mjOBJ_BODY, "target");
  for (int side = 0; side < 2; ++side) {
    const double x_cam = side == 0 ? -0.025 : 0.025;
    const cv::Mat& depth = side == 0 ? frame.left_depth : frame.right_depth;
    const cv::Mat& labels = side == 0 ? frame.left_labels : frame.right_labels;
    const double u0 = k.cx + k.fx * (-0.12 - x_cam) / 0.5, u1 = k.cx + k.fx * (0.12 - x_cam) / 0.5;
    const double v0 = k.cy - k.fy * 0.12 / 0.5, v1 = k.cy + k.fy * 0.06 / 0.5;
    // Inside the face, clear of the group-3 sphere (lower left) and the site (never shown).
    int inside = 0;
    for (int v = static_cast<int>(v0) + 2; v < v1 - 2; v += 3) {
      for (int u = static_cast<int>(u0) + 2; u < u1 - 2; u += 3) {
        EXPECT_NEAR(depth.at<float>(v, u), 0.5, 1e-5) << "side " << side << " " << u << "," << v;
        EXPECT_EQ(labels.at<int>(v, u), target) << "side " << side << " " << u << "," << v;
        ++inside;
      }
    }
    EXPECT_GT(inside, 5000);
    // Two pixels outside each edge of the face, at mid-height and mid-width.
    const int v_mid = static_cast<int>((v0 + v1) / 2), u_mid = static_cast<int>((u0 + u1) / 2);
    EXPECT_NE(labels.at<int>(v_mid, static_cast<int>(std::floor(u0)) - 2), target);
    EXPECT_NE(labels.at<int>(v_mid, static_cast<int>(std::ceil(u1)) + 2), target);
    EXPECT_NE(labels.at<int>(static_cast<int>(std::floor(v0)) - 2, u_mid), target);
    EXPECT_NE(labels.at<int>(static_cast<int>(std::ceil(v1)) + 2, u_mid), target);
    EXPECT_EQ(labels.at<int>(v_mid, static_cast<int>(std::ceil(u0)) + 2), target);
    EXPECT_EQ(labels.at<int>(static_cast<int>(std::ceil(v1)) - 3, u_mid), target);
  }
}

TEST(StereoRenderer, BackgroundSelectsGeomGroups) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  const int semi = RequireId(m, mjOBJ_GEOM, "semi");
  for (const Background background :
       {Background::kNone, Background::kSemiCluttered, Background::kCluttered}) {
    RenderSettings settings;
    settings.background = background;
    StereoRenderer renderer(m, settings);
    const StereoFrame frame = renderer.Render(m, s.data.get(), 1);
    mjtByte groups[mjNGROUP] = {1, 1, 0, 0, 0, 0};
    if (background != Background::kNone) groups[2] = groups[3] = 1;
    if (background == Background::kCluttered) groups[4] = 1;
    const RayCheck check =
        CheckAgainstRays(m, s.data.get(), frame, renderer.intrinsics(), groups, 9, 1e-4);
    EXPECT_GT(check.flat + check.curved, 500) << BackgroundName(background);
    EXPECT_EQ(check.per_geom.count(semi) > 0, background != Background::kNone)
        << BackgroundName(background);
  }
}

// ---------------------------------------------------------------------------------------
// 2. Exposure and noise.
// ---------------------------------------------------------------------------------------
bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// A render with MuJoCo's calls alone in a context of its own, rows flipped to the top.
cv::Mat RawMujocoRender(const mjModel* m, mjData* d, int cam, bool shadows = true) {
  OsMesaContext gl(780, 580);
  mjvScene scn;
  mjv_defaultScene(&scn);
  mjv_makeScene(m, &scn, 1000);
  mjrContext con;
  mjr_defaultContext(&con);
  mjr_makeContext(m, &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  mjvOption opt;
  mjv_defaultOption(&opt);
  for (int g = 0; g < mjNGROUP; ++g) {
    opt.geomgroup[g] = g < 4;
    opt.sitegroup[g] = 0;
  }
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = cam;
  mjv_updateScene(m, d, &opt, nullptr, &camera, mjCAT_ALL, &scn);
  scn.flags[mjRND_SHADOW] = shadows;
  const mjrRect viewport = {0, 0, 780, 580};
  mjr_render(viewport, &scn, &con);
  cv::Mat bottom_up(580, 780, CV_8UC3), rgb;
  mjr_readPixels(bottom_up.data, nullptr, viewport, &con);
  cv::flip(bottom_up, rgb, 0);
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  return rgb;
}

RenderSettings NoiseFree() {
  RenderSettings s;
  s.noise.read_sigma = s.noise.shot_gain = 0.0;
  s.render_labels = false;
  return s;
}

TEST(StereoRenderer, NoiseFreeUnitGainEqualsRawMujocoRender) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  StereoRenderer renderer(m, NoiseFree());
  const StereoFrame frame = renderer.Render(m, s.data.get(), 1);
  // The renderer's own context is made current again after the other one was used.
  const cv::Mat raw_left = RawMujocoRender(m, s.data.get(), RequireId(m, mjOBJ_CAMERA, "left"));
  const cv::Mat raw_right = RawMujocoRender(m, s.data.get(), RequireId(m, mjOBJ_CAMERA, "right"));
  const StereoFrame again = renderer.Render(m, s.data.get(), 2);
  EXPECT_TRUE(Identical(frame.left_rgb, raw_left));
  EXPECT_TRUE(Identical(frame.right_rgb, raw_right));
  EXPECT_TRUE(Identical(again.left_rgb, raw_left));
  EXPECT_FALSE(Identical(raw_left, raw_right));  // the cameras see different images
  // Not a blank image: the textured box and the lights show.
  cv::Scalar mean, sd;
  cv::meanStdDev(frame.left_rgb, mean, sd);
  EXPECT_GT(sd[0], 10.0);

  // Without shadows.
  RenderSettings no_shadows = NoiseFree();
  no_shadows.shadows = false;
  StereoRenderer flat(m, no_shadows);
  const cv::Mat flat_left = flat.Render(m, s.data.get(), 1).left_rgb;
  const int left = RequireId(m, mjOBJ_CAMERA, "left");
  EXPECT_TRUE(Identical(flat_left, RawMujocoRender(m, s.data.get(), left, false)));
  EXPECT_FALSE(Identical(flat_left, raw_left));
}

TEST(StereoRenderer, ExposureGainScalesAndClips) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  StereoRenderer unit(m, NoiseFree());
  RenderSettings doubled_settings = NoiseFree();
  doubled_settings.exposure_ms = 60.0;
  StereoRenderer doubled(m, doubled_settings);
  const StereoFrame a = unit.Render(m, s.data.get(), 1);
  const StereoFrame b = doubled.Render(m, s.data.get(), 1);
  cv::Mat expected;
  a.left_rgb.convertTo(expected, CV_8U, 2.0);  // saturates at 255
  EXPECT_TRUE(Identical(b.left_rgb, expected));
  EXPECT_GT(cv::countNonZero(b.left_rgb.reshape(1) == 255), 1000);  // some pixels clip
}

TEST(StereoRenderer, LightScaleDimsTheSceneNotTheModel) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  const float diffuse = m->light_diffuse[0];
  RenderSettings dim_settings = NoiseFree();
  dim_settings.light_scale = 0.5;
  StereoRenderer bright(m, NoiseFree()), dim(m, dim_settings);
  const double bright_mean = cv::mean(bright.Render(m, s.data.get(), 1).left_rgb)[0];
  const double dim_mean = cv::mean(dim.Render(m, s.data.get(), 1).left_rgb)[0];
  EXPECT_LT(dim_mean, 0.75 * bright_mean);
  EXPECT_GT(dim_mean, 0.2 * bright_mean);  // the headlight's ambient part stays
  EXPECT_EQ(m->light_diffuse[0], diffuse);
  // A second render with the same settings is not dimmed twice.
  EXPECT_DOUBLE_EQ(cv::mean(dim.Render(m, s.data.get(), 1).left_rgb)[0], dim_mean);
}

TEST(StereoRenderer, NoiseIsSeededAndFollowsTheCameraModel) {
  Sim s = LoadTestModel();
  const mjModel* m = s.model.get();
  RenderSettings settings = NoiseFree();
  settings.noise.read_sigma = 2.0;
  settings.noise.shot_gain = 0.2;
  StereoRenderer noisy(m, settings), clean(m, NoiseFree());
  const StereoFrame a = noisy.Render(m, s.data.get(), 7);
  const StereoFrame b = noisy.Render(m, s.data.get(), 7);
  const StereoFrame c = noisy.Render(m, s.data.get(), 8);
  const StereoFrame truth = clean.Render(m, s.data.get(), 7);
  EXPECT_TRUE(Identical(a.left_rgb, b.left_rgb));
  EXPECT_TRUE(Identical(a.right_rgb, b.right_rgb));
  const int n = static_cast<int>(a.left_rgb.total() * 3);
  EXPECT_GT(cv::countNonZero(a.left_rgb.reshape(1) != c.left_rgb.reshape(1)), n / 2);
  EXPECT_GT(cv::countNonZero(a.right_rgb.reshape(1) != c.right_rgb.reshape(1)), n / 2);
  // Depth is not noisy.
  EXPECT_TRUE(Identical(a.left_depth, truth.left_depth));

  // Residuals normalised by the model's standard deviation at each pixel's clean grey level
  // (shot_gain * level + read_sigma^2, plus 1/12 from rounding to integers) have mean 0 and
  // variance 1, in dark and in bright pixels alike; levels near clipping are left out.
  cv::Mat res_left, res_right;
  cv::subtract(a.left_rgb, truth.left_rgb, res_left, cv::noArray(), CV_32S);
  cv::subtract(a.right_rgb, truth.right_rgb, res_right, cv::noArray(), CV_32S);
  double sum[2] = {0, 0}, sum2[2] = {0, 0}, count[2] = {0, 0};
  for (const auto& [res, img] :
       {std::pair{&res_left, &truth.left_rgb}, {&res_right, &truth.right_rgb}}) {
    const cv::Mat r1 = res->reshape(1), i1 = img->reshape(1);
    for (int y = 0; y < r1.rows; ++y) {
      for (int x = 0; x < r1.cols; ++x) {
        const int level = i1.at<unsigned char>(y, x);
        if (level < 20 || level >= 220) continue;
        const int bin = level < 100 ? 0 : 1;
        const double e = r1.at<int>(y, x) / std::sqrt(0.2 * level + 4.0 + 1.0 / 12.0);
        sum[bin] += e;
        sum2[bin] += e * e;
        ++count[bin];
      }
    }
  }
  for (int bin = 0; bin < 2; ++bin) {
    ASSERT_GT(count[bin], 20000) << "bin " << bin;
    const double mean = sum[bin] / count[bin];
    EXPECT_NEAR(mean, 0.0, 0.02) << "bin " << bin;
    EXPECT_NEAR(sum2[bin] / count[bin] - mean * mean, 1.0, 0.03) << "bin " << bin;
  }

  // Left and right draw from different streams: their residuals are uncorrelated.
  cv::Mat fl, fr;
  res_left.reshape(1).convertTo(fl, CV_64F);
  res_right.reshape(1).convertTo(fr, CV_64F);
  cv::Scalar ml, sl, mr, sr;
  cv::meanStdDev(fl, ml, sl);
  cv::meanStdDev(fr, mr, sr);
  const double corr = (fl - ml[0]).dot(fr - mr[0]) / (fl.total() * sl[0] * sr[0]);
  EXPECT_LT(std::abs(corr), 0.02);
}

// ---------------------------------------------------------------------------------------
// 3. The twin with the hand in view.
// ---------------------------------------------------------------------------------------
void SetJoint(const mjModel* m, mjData* d, const std::string& name, double deg) {
  d->qpos[m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, name)]] = deg * kPi / 180.0;
}

void DumpPngs(const StereoFrame& f, const std::string& dir) {
  cv::Mat bgr;
  cv::cvtColor(f.left_rgb, bgr, cv::COLOR_RGB2BGR);
  WritePng(dir + "/twin_left.png", bgr);
  cv::cvtColor(f.right_rgb, bgr, cv::COLOR_RGB2BGR);
  WritePng(dir + "/twin_right.png", bgr);
  // Depth 0.3-1.5 m as a colour map, farther in dark red.
  cv::Mat depth8, depth_colour;
  cv::Mat clipped = cv::min(cv::max(f.left_depth, 0.3), 1.5);
  clipped.convertTo(depth8, CV_8U, 255.0 / 1.2, -0.3 * 255.0 / 1.2);
  cv::applyColorMap(depth8, depth_colour, cv::COLORMAP_JET);
  WritePng(dir + "/twin_left_depth.png", depth_colour);
  cv::Mat labels8(f.left_labels.size(), CV_8UC3);
  for (int r = 0; r < labels8.rows; ++r) {
    for (int c = 0; c < labels8.cols; ++c) {
      const int b = f.left_labels.at<int>(r, c);
      labels8.at<cv::Vec3b>(r, c) =
          b < 0 ? cv::Vec3b(0, 0, 0)
                : cv::Vec3b((b * 67) % 256, (b * 131) % 256, (b * 29 + 80) % 256);
    }
  }
  WritePng(dir + "/twin_left_labels.png", labels8);
}

// The twin with its hand about 0.45 m in front of the head, palm turned half toward the
// cameras (found by a random search over the joint ranges; head tilt > 0 looks down).
struct HandInView {
  MjModelPtr model = LoadMjcf(test::TwinMjcf());
  MjDataPtr data = MakeData(model.get());
  const mjModel* m = model.get();
  mjData* d = data.get();
  HandInView() {
    const double arm_deg[7] = {2, -65, -91, 88, 42, 64, 127};
    for (int i = 0; i < 7; ++i) SetJoint(m, d, "arm" + std::to_string(i + 1), arm_deg[i]);
    SetJoint(m, d, "head_pan", 0);
    SetJoint(m, d, "head_tilt", 25);
    mj_forward(m, d);
  }
};

TEST(StereoRenderer, TwinHandInViewIsLabelledAndDepthMatchesRays) {
  const HandInView twin;
  const mjModel* m = twin.m;
  mjData* d = twin.d;

  StereoRenderer renderer(m, RenderSettings{});
  const CameraIntrinsics k = renderer.intrinsics();
  const StereoFrame frame = renderer.Render(m, d, 3);
  ExpectNoMujocoWarnings(d);
  if (const char* dir = std::getenv("TWINBENCH_RENDER_DUMP_DIR")) DumpPngs(frame, dir);

  const int hand = RequireId(m, mjOBJ_BODY, "hand");
  const double zfar = m->vis.map.zfar * m->stat.extent;
  for (const auto& [labels, depth] : {std::pair{&frame.left_labels, &frame.left_depth},
                                      {&frame.right_labels, &frame.right_depth}}) {
    int hand_pixels = 0, far_pixels = 0;
    for (int r = 0; r < labels->rows; ++r) {
      for (int c = 0; c < labels->cols; ++c) {
        const int body = labels->at<int>(r, c);
        const float z = depth->at<float>(r, c);
        ASSERT_GE(body, -1);
        ASSERT_LT(body, m->nbody);
        if (body < 0) {
          ++far_pixels;
          EXPECT_GT(z, 0.999 * zfar);
          continue;
        }
        // Inside the room: nothing is farther than its farthest corner from the head (4.6 m).
        EXPECT_GT(z, 0.05f);
        EXPECT_LT(z, 4.6f);
        if (body == hand) {
          ++hand_pixels;
          EXPECT_LT(z, 1.0f);
        }
      }
    }
    EXPECT_GT(hand_pixels, 5000);
    EXPECT_EQ(far_pixels, 0);  // floor and walls enclose the room: no background
  }
  // Depth and labels against the ray caster on the full twin (groups 0-3 by default).
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 1, 0, 0};
  const RayCheck check = CheckAgainstRays(m, d, frame, k, groups, 11, 1e-4);
  EXPECT_GT(check.flat, 3000);
  EXPECT_GT(check.curved, 500);
  int hand_checked = 0;
  for (const auto& [geom, n] : check.per_geom) hand_checked += m->geom_bodyid[geom] == hand ? n : 0;
  EXPECT_GT(hand_checked, 50);
}

TEST(StereoRenderer, TwinIntrinsicsFromFovy) {
  MjModelPtr m = LoadMjcf(test::TwinMjcf());
  StereoRenderer renderer(m.get(), RenderSettings{});
  const CameraIntrinsics k = renderer.intrinsics();
  EXPECT_EQ(k.width, 780);
  EXPECT_EQ(k.height, 580);
  EXPECT_NEAR(k.fx, 732.5, 1e-4);
  EXPECT_EQ(k.fx, k.fy);
  EXPECT_EQ(k.cx, 389.5);
  EXPECT_EQ(k.cy, 289.5);
}

// ---------------------------------------------------------------------------------------
// 4. Input contracts.
// ---------------------------------------------------------------------------------------
template <typename Exception, typename F>
void ExpectThrowsMentioning(F&& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << text << "'";
  } catch (const Exception& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(StereoRenderer, MissingCameraIsNamed) {
  const std::string only_left =
      std::string(R"(<camera name="left" pos="0 0 1" xyaxes="1 0 0 0 0 1"/>)");
  const std::string none = R"(<camera name="centre" pos="0 0 1" xyaxes="1 0 0 0 0 1"/>)";
  MjModelPtr a = LoadMjcf(WriteTempMjcf("only_left", TestMjcf(only_left)));
  MjModelPtr b = LoadMjcf(WriteTempMjcf("no_stereo", TestMjcf(none)));
  ExpectThrowsMentioning<std::runtime_error>([&] { StereoRenderer r(a.get(), {}); }, "'right'");
  ExpectThrowsMentioning<std::runtime_error>([&] { StereoRenderer r(b.get(), {}); }, "'left'");
}

TEST(StereoRenderer, SmallOffscreenBufferThrows) {
  MjModelPtr m = LoadMjcf(WriteTempMjcf("small_buffer", TestMjcf(StereoCameras(), 640)));
  ExpectThrowsMentioning<std::runtime_error>([&] { StereoRenderer r(m.get(), {}); }, "640x580");
}

TEST(StereoRenderer, LabelsNeedNoMultisampling) {
  MjModelPtr m = LoadMjcf(WriteTempMjcf("msaa", TestMjcf(StereoCameras(), 780, 4)));
  ExpectThrowsMentioning<std::runtime_error>([&] { StereoRenderer r(m.get(), {}); }, "offsamples");
  RenderSettings no_labels;
  no_labels.render_labels = false;
  EXPECT_NO_THROW([&] { StereoRenderer r(m.get(), no_labels); }());
}

TEST(StereoRenderer, InvalidSettingsAreNamed) {
  Sim s = LoadTestModel();
  RenderSettings a, b, c, d;
  a.exposure_ms = 0.0;
  b.noise.read_sigma = -1.0;
  c.noise.shot_gain = std::nan("");
  d.light_scale = -0.5;
  const mjModel* m = s.model.get();
  ExpectThrowsMentioning<std::invalid_argument>([&] { StereoRenderer r(m, a); }, "exposure_ms");
  ExpectThrowsMentioning<std::invalid_argument>([&] { StereoRenderer r(m, b); }, "read_sigma");
  ExpectThrowsMentioning<std::invalid_argument>([&] { StereoRenderer r(m, c); }, "shot_gain");
  ExpectThrowsMentioning<std::invalid_argument>([&] { StereoRenderer r(m, d); }, "light_scale");
  ExpectThrowsMentioning<std::invalid_argument>([&] { StereoRenderer r(nullptr, {}); }, "null");
}

TEST(StereoRenderer, RenderChecksItsInputs) {
  Sim s = LoadTestModel();
  RenderSettings settings;
  settings.render_labels = false;
  StereoRenderer renderer(s.model.get(), settings);
  ExpectThrowsMentioning<std::invalid_argument>([&] { renderer.Render(s.model.get(), nullptr, 1); },
                                                "null");
  MjModelPtr twin = LoadMjcf(test::TwinMjcf());
  MjDataPtr twin_data = MakeData(twin.get());
  ExpectThrowsMentioning<std::invalid_argument>(
      [&] { renderer.Render(twin.get(), twin_data.get(), 1); }, "made for");
  // Without labels the label images stay empty.
  const StereoFrame frame = renderer.Render(s.model.get(), s.data.get(), 1);
  EXPECT_TRUE(frame.left_labels.empty());
  EXPECT_TRUE(frame.right_labels.empty());
  EXPECT_FALSE(frame.left_rgb.empty());
}

// A region renders its pixels (and 2 px around them) byte for byte as the whole image does,
// colour, depth and noise, on both cameras; outside, the frame just beyond the near plane.
TEST(StereoRenderer, ARegionRendersItsPixelsAsTheWholeImageDoes) {
  const HandInView twin;
  const mjModel* m = twin.m;
  mjData* d = twin.d;
  StereoRenderer renderer(m, RenderSettings{});
  const StereoFrame whole = renderer.Render(m, d, 3);
  const cv::Rect region(211, 143, 301, 207);
  const StereoFrame framed = renderer.Render(m, d, 3, region);
  const double znear = m->vis.map.znear * m->stat.extent;
  const cv::Rect kept(region.x - 2, region.y - 2, region.width + 4, region.height + 4);
  for (const auto& [a, b] : {std::pair{&whole.left_rgb, &framed.left_rgb},
                             {&whole.right_rgb, &framed.right_rgb},
                             {&whole.left_depth, &framed.left_depth},
                             {&whole.right_depth, &framed.right_depth}}) {
    cv::Mat differ;
    cv::compare(a->reshape(1), b->reshape(1), differ, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(differ.reshape(a->channels())(kept).reshape(1)), 0);
    // Outside, the frame: every pixel two or more beyond the kept band shows it.
    const int outside = cv::countNonZero(differ) / a->channels();
    EXPECT_GT(outside, (a->total() - kept.area()) / 2);
  }
  const cv::Mat outside_depth = framed.left_depth(cv::Rect(0, 0, framed.left_depth.cols, 100));
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(outside_depth, &lo, &hi);
  EXPECT_NEAR(lo, 1.5 * znear, 0.01 * znear);
  EXPECT_NEAR(hi, 1.5 * znear, 0.01 * znear);
  // The labels are the whole image's: the frame is not in their pass.
  EXPECT_EQ(cv::countNonZero(whole.left_labels != framed.left_labels), 0);
  // The whole image as a region is the whole render.
  const StereoFrame all =
      renderer.Render(m, d, 3, cv::Rect(0, 0, whole.left_rgb.cols, whole.left_rgb.rows));
  EXPECT_EQ(cv::countNonZero(all.left_rgb.reshape(1) != whole.left_rgb.reshape(1)), 0);
  ExpectThrowsMentioning<std::invalid_argument>(
      [&] { renderer.Render(m, d, 3, cv::Rect(700, 500, 100, 100)); }, "not inside");
}

}  // namespace
}  // namespace twinbench
