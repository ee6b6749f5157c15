// The twin and its renderer together, on the default scenario: what the cameras see must
// agree with the twin's true state.
#include <gtest/gtest.h>

#include <map>

#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

TEST(TwinRender, ProjectedTrueTcpFallsOnTheHand) {
  const Scenario scenario = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  Twin twin = MakeTwin(scenario);
  RenderSettings settings;
  settings.background = scenario.environment.background;
  StereoRenderer renderer(twin.model(), settings);
  const CameraIntrinsics k = renderer.intrinsics();
  std::mt19937 rng(1);
  const HeldPose held = twin.Hold(CommandedConfiguration(scenario, 0, twin.nominal()), rng);
  const StereoFrame frame = renderer.Render(twin.model(), twin.data(), 1);

  const int hand = mj_name2id(twin.model(), mjOBJ_BODY, "hand");
  auto is_hand = [&](int body) {
    if (body < 0) return false;
    const std::string name = mj_id2name(twin.model(), mjOBJ_BODY, body);
    return body == hand || name.rfind("finger_", 0) == 0;
  };
  // Left camera: the sensor frame itself. Right camera: the sensor shifted by the baseline.
  for (const bool left : {true, false}) {
    Eigen::Vector3d p = held.T_sensor_tcp_true.translation();
    if (!left) p.x() -= twin.true_kinematics().baseline;
    const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
    ASSERT_GT(u, 0);
    ASSERT_LT(u, k.width - 1);
    ASSERT_GT(v, 0);
    ASSERT_LT(v, k.height - 1);
    const cv::Mat& labels = left ? frame.left_labels : frame.right_labels;
    const cv::Mat& depth = left ? frame.left_depth : frame.right_depth;
    const int col = static_cast<int>(std::lround(u)), row = static_cast<int>(std::lround(v));
    EXPECT_TRUE(is_hand(labels.at<int>(row, col)))
        << (left ? "left" : "right") << " label at TCP pixel: " << labels.at<int>(row, col);
    // The TCP lies 1 mm off the palm surface, which is seen nearly head-on.
    EXPECT_NEAR(depth.at<float>(row, col), p.z(), 0.01);
    // The hand is a sizeable part of the image and lies where the TCP is.
    int hand_pixels = 0;
    for (int r = 0; r < labels.rows; ++r) {
      for (int c = 0; c < labels.cols; ++c) hand_pixels += is_hand(labels.at<int>(r, c));
    }
    EXPECT_GT(hand_pixels, 10000);
  }
}

TEST(TwinRender, InjectedExtrinsicErrorMovesTheImage) {
  // The renderer uses the twin's true cameras: an extrinsic error shifts what they see.
  Scenario scenario = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  scenario.errors = KinematicErrors{};
  scenario.stiffness.k_true = scenario.stiffness.k_nominal;
  scenario.sensor_noise = SensorNoiseConfig{};
  RenderSettings settings;
  settings.noise.read_sigma = settings.noise.shot_gain = 0.0;
  settings.render_labels = false;
  std::vector<cv::Mat> depths;
  for (double shift : {0.0, 0.005}) {
    scenario.errors.extrinsics = Eigen::Isometry3d::Identity();
    scenario.errors.extrinsics.translation().x() = shift;
    Twin twin = MakeTwin(scenario);
    StereoRenderer renderer(twin.model(), settings);
    std::mt19937 rng(1);
    const HeldPose h = twin.Hold(CommandedConfiguration(scenario, 0, twin.nominal()), rng);
    EXPECT_NEAR(h.T_sensor_tcp_true.translation().x() - h.T_sensor_tcp_fk.translation().x(), -shift,
                1e-6);
    depths.push_back(renderer.Render(twin.model(), twin.data(), 1).left_depth.clone());
  }
  EXPECT_GT(cv::norm(depths[0], depths[1], cv::NORM_L1), 1.0);
}

TEST(TwinRender, PayloadLoadsTheJointsButLeavesTheImage) {
  // The payload is a mass, not a shape: at the same link angles (true = nominal stiffness)
  // every geom stays where it was and the cameras see the same images, while the torques
  // grow. (The compiler places geoms that sit at a link's centre of mass there; the payload
  // moves that centre.)
  Scenario scenario = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  scenario.errors = KinematicErrors{};
  scenario.stiffness.k_true = scenario.stiffness.k_nominal;
  Twin twin = MakeTwin(scenario);
  RenderSettings settings;
  settings.noise.read_sigma = settings.noise.shot_gain = 0.0;
  StereoRenderer renderer(twin.model(), settings);
  std::mt19937 rng(1);
  const RobotConfiguration q = CommandedConfiguration(scenario, 0, twin.nominal());
  const mjModel* m = twin.model();
  const ArmVector tau0 = twin.Hold(q, rng).torques;
  const std::vector<double> geoms0(twin.data()->geom_xpos, twin.data()->geom_xpos + 3 * m->ngeom);
  const StereoFrame a = renderer.Render(m, twin.data(), 1);
  twin.SetPayload(5.0);
  const ArmVector tau5 = twin.Hold(q, rng).torques;
  const StereoFrame b = renderer.Render(m, twin.data(), 1);
  for (int g = 0; g < m->ngeom; ++g) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(twin.data()->geom_xpos[3 * g + k], geoms0[3 * g + k], 1e-12) << "geom " << g;
    }
  }
  cv::Mat diff;
  cv::absdiff(a.left_depth, b.left_depth, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LT(max_diff, 1e-6);
  EXPECT_GT((tau5 - tau0).norm(), 5.0);
}

TEST(TwinRender, RaysThroughPixelCentresHitWhatTheRendererShows) {
  // The intrinsics' convention (pixel centres at integer coordinates, principal point at
  // (W/2 - 0.5, H/2 - 0.5)) against MuJoCo's own ray caster: a ray through each pixel
  // centre hits the body the label image shows there, with fewer mismatches than rays
  // shifted by half a pixel, and on the palm (a box, rendered exactly) at the rendered depth.
  Scenario scenario = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  Twin twin = MakeTwin(scenario);
  RenderSettings settings;
  settings.noise.read_sigma = settings.noise.shot_gain = 0.0;
  StereoRenderer renderer(twin.model(), settings);
  std::mt19937 rng(1);
  twin.Hold(CommandedConfiguration(scenario, 0, twin.nominal()), rng);
  const StereoFrame f = renderer.Render(twin.model(), twin.data(), 1);
  const CameraIntrinsics k = renderer.intrinsics();
  const mjModel* m = twin.model();
  const mjData* d = twin.data();
  const int cam = mj_name2id(m, mjOBJ_CAMERA, "left");
  const int palm = mj_name2id(m, mjOBJ_GEOM, "palm");
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->cam_xmat + 9 * cam);
  const Eigen::Vector3d origin(d->cam_xpos + 3 * cam);
  auto cast = [&](double u, double v, int* body, double* z) {
    // Optical (x right, y down, z forward) to MuJoCo's camera frame (y up, z backwards);
    // with a unit optical z the ray's length parameter is the depth.
    const Eigen::Vector3d dir = R * Eigen::Vector3d((u - k.cx) / k.fx, -(v - k.cy) / k.fy, -1.0);
    int geom = -1;
    *z = mj_ray(m, d, origin.data(), dir.data(), nullptr, 1, -1, &geom);
    *body = geom >= 0 ? m->geom_bodyid[geom] : -1;
    return geom;
  };
  std::map<std::pair<double, double>, int> mismatches;
  double palm_error = 0.0;
  int palm_pixels = 0;
  for (const double du : {-0.5, 0.0, 0.5}) {
    for (const double dv : {-0.5, 0.0, 0.5}) {
      int& n = mismatches[{du, dv}];
      for (int r = 0; r < k.height; r += 2) {
        for (int c = 0; c < k.width; c += 2) {
          int body = -1;
          double z = 0.0;
          const int geom = cast(c + du, r + dv, &body, &z);
          n += body != f.left_labels.at<int>(r, c);
          if (du == 0.0 && dv == 0.0 && geom == palm) {
            palm_error += std::abs(f.left_depth.at<float>(r, c) - z);
            ++palm_pixels;
          }
        }
      }
    }
  }
  const int centred = mismatches[{0.0, 0.0}];
  EXPECT_LT(centred, 0.002 * (k.width / 2) * (k.height / 2));
  for (const auto& [shift, n] : mismatches) {
    if (shift != std::make_pair(0.0, 0.0)) {
      EXPECT_LT(centred, n) << "shift " << shift.first << ", " << shift.second;
    }
  }
  ASSERT_GT(palm_pixels, 500);
  EXPECT_LT(palm_error / palm_pixels, 0.02e-3);  // m
}

}  // namespace
}  // namespace twinbench
