// The verbs on a user's own files, as a user runs them, on files the twin makes where the
// answer is known: `register` brings a rendered hand cloud's moved copy back by every kind
// of method; bad input exits with 2, a registration that does not converge with 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/math/pose.hpp"
#include "core/perception/rectification.hpp"
#include "test_paths.hpp"
#include "tools/cloud_io.hpp"
#include "tools/image_io.hpp"
#include "tools/run_twinbench.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
using test::RunTwinbench;

constexpr double kDeg = M_PI / 180.0;

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d MatrixFrom(const nlohmann::json& rows) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = rows[r][c].get<double>();
  }
  return T;
}

// A rendered hand cloud (build-model's first view, 8151 points in the sensor frame), moved
// by a known transform: registered back, the result is its inverse.
class RegisterCli : public ::testing::Test {
 protected:
  // Once per process (ctest runs each test in its own, two at a time): a folder of the
  // test's own, so that tests running side by side never share one.
  void SetUp() override {
    if (!dir_.empty()) return;
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("file_cli_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    ASSERT_EQ(RunTwinbench("build-model " + test::SourcePath("scenarios/default.yaml") + " --out " +
                           (dir_ / "model").string()),
              0);
    const PointCloud view = ReadCloud((dir_ / "model" / "views" / "view_00.pcd").string());
    moved_ = PoseFromXyzRpy(Eigen::Vector3d(0.012, -0.006, 0.009),
                            Eigen::Vector3d(3.0, -2.0, 4.0) * kDeg);
    WritePcd((dir_ / "moved.pcd").string(), Transformed(view, moved_), PcdData::kBinaryCompressed);
    WritePly((dir_ / "moved.ply").string(), Transformed(view, moved_), /*binary=*/true);
  }

  // The registration's error against the known answer: mm, deg.
  static std::pair<double, double> Error(const nlohmann::json& result) {
    const Eigen::Isometry3d d = MatrixFrom(result["T_target_source"]) * moved_;
    return {d.translation().norm() * 1e3, Eigen::AngleAxisd(d.linear()).angle() / kDeg};
  }

  static std::string Register(const std::string& args, const std::string& out) {
    return "register " + args + " --out " + (dir_ / out).string();
  }

  static inline fs::path dir_;
  static inline Eigen::Isometry3d moved_;
};

TEST_F(RegisterCli, EveryKindOfMethodBringsTheMovedCopyBack) {
  const std::string view = (dir_ / "model" / "views" / "view_00.pcd").string();
  const std::string moved = (dir_ / "moved.pcd").string();
  for (const char* method : {"fk-icp", "point-to-plane", "gicp", "fpfh"}) {
    std::string printed;
    ASSERT_EQ(RunTwinbench(Register(moved + " " + view + " --method " + method, method), &printed),
              0)
        << printed;
    const nlohmann::json r = ReadJson(dir_ / method / "result.json");
    const auto [t_mm, r_deg] = Error(r);
    RecordProperty(std::string(method) + "_error_mm", std::to_string(t_mm));
    EXPECT_LT(t_mm, 0.05) << method;
    EXPECT_LT(r_deg, 0.01) << method;
    EXPECT_TRUE(r["converged"].get<bool>());
    EXPECT_GT(r["inlier_fraction"].get<double>(), 0.99) << method;
    EXPECT_LT(r["inlier_rmse_m"].get<double>(), 1e-4) << method;
    EXPECT_EQ(r["source_points"], 9535);  // the build-model view of default.yaml
    // The aligned source lies on the target.
    const PointCloud aligned = ReadCloud((dir_ / method / "aligned.pcd").string());
    const PointCloud target = ReadCloud(view);
    ASSERT_EQ(aligned.size(), target.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < aligned.size(); ++i) {
      worst = std::max(worst, double((aligned.points[i] - target.points[i]).norm()));
    }
    EXPECT_LT(worst, 1e-4) << method;
  }
  // The known answer as --init (x y z m, r p y deg): the fine stage starts where it ends.
  const Eigen::Isometry3d inv = moved_.inverse();
  const Eigen::Vector3d rpy = RpyFromRotation(inv.linear()) / kDeg;
  std::string init;
  for (double v : {inv.translation().x(), inv.translation().y(), inv.translation().z(), rpy.x(),
                   rpy.y(), rpy.z()}) {
    init += " " + std::to_string(v);
  }
  ASSERT_EQ(
      RunTwinbench(Register((dir_ / "moved.ply").string() + " " + view + " --init" + init, "init")),
      0);
  const nlohmann::json r = ReadJson(dir_ / "init" / "result.json");
  EXPECT_LT(Error(r).first, 0.05);
  EXPECT_TRUE(fs::exists(dir_ / "init" / "aligned.ply"));  // the source's format
}

TEST_F(RegisterCli, NotConvergedExitsThreeAndBadInputTwo) {
  const std::string view = (dir_ / "model" / "views" / "view_00.pcd").string();
  const std::string moved = (dir_ / "moved.pcd").string();
  std::ofstream(dir_ / "one_iteration.yaml") << "registration:\n  fine:\n    max_iterations: 1\n";
  std::string printed;
  EXPECT_EQ(RunTwinbench(
                Register(moved + " " + view + " --config " + (dir_ / "one_iteration.yaml").string(),
                         "one"),
                &printed),
            3)
      << printed;
  EXPECT_NE(printed.find("NOT converged"), std::string::npos) << printed;
  EXPECT_FALSE(ReadJson(dir_ / "one" / "result.json")["converged"].get<bool>());
  // Bad input: each names what is wrong.
  std::ofstream(dir_ / "typo.yaml") << "registration:\n  fine:\n    max_iteration: 5\n";
  std::ofstream(dir_ / "cut.pcd") << "VERSION 0.7\nFIELDS x y z\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {moved + " " + (dir_ / "cut.pcd").string(), "cut.pcd: no DATA line"},
      {moved + " " + view + " --method icp", "--method icp: expected one of fk-icp, sift"},
      {moved + " " + view + " --init 1 0 0 0 0 2 0 0 0 0 1 0 0 0 0 1",
       "--init: the matrix's rotation is not a rotation"},
      {moved + " " + view + " --config " + (dir_ / "typo.yaml").string(),
       "registration.fine.max_iteration: unknown key"},
      {moved + " " + (dir_ / "nothing.pcd").string(), "nothing.pcd: no such file"},
  };
  for (const auto& [args, why] : cases) {
    EXPECT_EQ(RunTwinbench(Register(args, "bad"), &printed), 2) << args;
    EXPECT_NE(printed.find(why), std::string::npos) << printed;
  }
}

// A pair `render` writes (the default scenario's first pose) with its true depth: the
// stereo verb's cloud lies on the truth, and so does it from the same pair through
// distorted lenses, declared in the camera file and rectified first.
class StereoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / "stereo_cli";
    fs::remove_all(dir_);
    ASSERT_EQ(RunTwinbench("render " + test::SourcePath("scenarios/default.yaml") +
                           " --pose 0 --no-labels --out " + (dir_ / "render").string()),
              0);
    const nlohmann::json j = ReadJson(dir_ / "render" / "pose_000.json");
    camera_.fx = j["intrinsics"]["fx"];
    camera_.fy = j["intrinsics"]["fy"];
    camera_.cx = j["intrinsics"]["cx"];
    camera_.cy = j["intrinsics"]["cy"];
    camera_.width = j["intrinsics"]["width"];
    camera_.height = j["intrinsics"]["height"];
    baseline_ = j["baseline_m"];
    truth_ = ReadImageFile((dir_ / "render" / "pose_000_depth_left.png").string());
    ASSERT_EQ(truth_.type(), CV_16UC1);
  }

  std::string CameraFile(const std::string& name, const std::vector<double>& distortion) const {
    auto camera = [&] {
      std::string c = "{fx: " + std::to_string(camera_.fx) + ", fy: " + std::to_string(camera_.fy) +
                      ", cx: " + std::to_string(camera_.cx) + ", cy: " + std::to_string(camera_.cy);
      if (!distortion.empty()) {
        c += ", distortion_model: plumb_bob, distortion: [";
        for (std::size_t k = 0; k < distortion.size(); ++k) {
          c += (k ? ", " : "") + std::to_string(distortion[k]);
        }
        c += "]";
      }
      return c + "}";
    };
    const fs::path file = dir_ / name;
    std::ofstream(file) << "image_size: [" << camera_.width << ", " << camera_.height
                        << "]\ncameras:\n  left: " << camera() << "\n  right: " << camera()
                        << "\n  right_in_left: {xyz_m: [" << baseline_
                        << ", 0, 0], rpy_deg: [0, 0, 0]}\n  rectified: "
                        << (distortion.empty() ? "true" : "false") << "\n";
    return file.string();
  }

  // |z - z_true| (mm) of every cloud point that projects onto the truth's valid near pixels.
  std::vector<double> DepthErrors(const fs::path& cloud_file) const {
    std::vector<double> e;
    for (const Eigen::Vector3f& p : ReadCloud(cloud_file.string()).points) {
      const int u = static_cast<int>(std::lround(camera_.fx * p.x() / p.z() + camera_.cx));
      const int v = static_cast<int>(std::lround(camera_.fy * p.y() / p.z() + camera_.cy));
      if (u < 0 || v < 0 || u >= truth_.cols || v >= truth_.rows) continue;
      const double z = truth_.at<std::uint16_t>(v, u) * 1e-4;
      if (z > 0.3 && z < 0.7) e.push_back(std::abs(p.z() - z) * 1e3);
    }
    std::sort(e.begin(), e.end());
    return e;
  }

  fs::path dir_;
  PinholeCamera camera_;
  double baseline_ = 0.0;
  cv::Mat truth_;
};

TEST_F(StereoCli, TheCloudOfARenderedPairLiesOnTheTruthWithAndWithoutDistortion) {
  const std::string left = (dir_ / "render" / "pose_000_left.png").string();
  const std::string right = (dir_ / "render" / "pose_000_right.png").string();
  std::string printed;
  ASSERT_EQ(RunTwinbench("stereo " + left + " " + right + " --camera " +
                             CameraFile("cam.yaml", {}) + " --out " + (dir_ / "ideal").string(),
                         &printed),
            0)
      << printed;
  for (const char* f : {"disparity.png", "depth.png", "disparity_preview.png", "depth_preview.png",
                        "cloud.pcd", "cloud.ply", "cloud_filtered.pcd", "stereo.json"}) {
    EXPECT_TRUE(fs::exists(dir_ / "ideal" / f)) << f;
  }
  const std::vector<double> ideal = DepthErrors(dir_ / "ideal" / "cloud.pcd");
  ASSERT_GT(ideal.size(), 50000u);
  const double ideal_median = ideal[ideal.size() / 2];
  RecordProperty("ideal_median_mm", std::to_string(ideal_median));
  EXPECT_LT(ideal_median, 1.0);
  // depth.png is the left camera's depth: against the truth pixel by pixel.
  const cv::Mat depth = ReadImageFile((dir_ / "ideal" / "depth.png").string());
  std::vector<double> pixel;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.at<std::uint16_t>(v, u) * 1e-4,
                   t = truth_.at<std::uint16_t>(v, u) * 1e-4;
      if (z > 0.0 && t > 0.3 && t < 0.7) pixel.push_back(std::abs(z - t) * 1e3);
    }
  }
  std::sort(pixel.begin(), pixel.end());
  EXPECT_LT(pixel[pixel.size() / 2], 1.0);

  // The same pair through distorting lenses, declared: rectified back first.
  const std::vector<double> k = {-0.12, 0.08, 4e-4, -3e-4, -0.01};
  const DistortionMap map =
      MakeDistortionMap(camera_, CalibratedCamera{camera_, k}, Eigen::Matrix3d::Identity());
  WritePng((dir_ / "left_d.png").string(), DistortImage(ReadImageFile(left), map));
  WritePng((dir_ / "right_d.png").string(), DistortImage(ReadImageFile(right), map));
  ASSERT_EQ(
      RunTwinbench("stereo " + (dir_ / "left_d.png").string() + " " +
                       (dir_ / "right_d.png").string() + " --camera " +
                       CameraFile("cam_d.yaml", k) + " --out " + (dir_ / "distorted").string(),
                   &printed),
      0)
      << printed;
  EXPECT_NE(printed.find("rectified (distortion plumb_bob / plumb_bob)"), std::string::npos)
      << printed;
  const std::vector<double> distorted = DepthErrors(dir_ / "distorted" / "cloud.pcd");
  ASSERT_GT(distorted.size(), 0.8 * ideal.size());
  const double distorted_median = distorted[distorted.size() / 2];
  RecordProperty("distorted_median_mm", std::to_string(distorted_median));
  EXPECT_LT(distorted_median, 1.1 * ideal_median + 0.1);
  const nlohmann::json j = ReadJson(dir_ / "distorted" / "stereo.json");
  EXPECT_LT(j["rectification"]["row_offset_after_px"][0].get<double>(), 0.5);

  // Bad input: exit 2 naming the file and the problem.
  std::ofstream(dir_ / "no_right.yaml") << "image_size: [780, 580]\ncameras:\n  left: {fx: 700, "
                                           "fy: 700, cx: 390, cy: 290}\n  right_in_left: {xyz_m: "
                                           "[0.05, 0, 0], rpy_deg: [0, 0, 0]}\n";
  std::ofstream(dir_ / "small.yaml") << "image_size: [640, 480]\ncameras:\n  left: {fx: 700, "
                                        "fy: 700, cx: 320, cy: 240}\n  right: {fx: 700, fy: 700, "
                                        "cx: 320, cy: 240}\n  right_in_left: {xyz_m: [0.05, 0, 0], "
                                        "rpy_deg: [0, 0, 0]}\n";
  std::ofstream(dir_ / "broken.png") << "not an image";
  const std::string cam = CameraFile("cam.yaml", {});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {left + " " + right + " --camera " + (dir_ / "no_right.yaml").string(),
       "cameras.right: missing required key"},
      {left + " " + right + " --camera " + (dir_ / "small.yaml").string(),
       "left.png: 780x580 pixels, but the declared image_size is 640x480"},
      {(dir_ / "broken.png").string() + " " + right + " --camera " + cam,
       "broken.png: not a PNG or JPEG image"},
  };
  for (const auto& [args, why] : cases) {
    EXPECT_EQ(RunTwinbench("stereo " + args + " --out " + (dir_ / "bad").string(), &printed), 2)
        << args;
    EXPECT_NE(printed.find(why), std::string::npos) << printed;
  }
}

// The twin's own target calibration grids written as logs: calibrate-target gives the
// twin's calibration again, against the true mountings; a broken log exits with 2.
TEST(TargetCli, TheTwinsRecordingsCalibrateToTheTwinsMountings) {
  const fs::path dir = fs::path(::testing::TempDir()) / "target_cli";
  fs::remove_all(dir);
  ASSERT_EQ(RunTwinbench("target-log " + test::SourcePath("scenarios/default.yaml") + " --out " +
                         dir.string()),
            0);
  const nlohmann::json truth = ReadJson(dir / "truth.json");
  struct Case {
    const char* frame;
    const char* joints;
    const char* axis;
  };
  for (const Case& c :
       {Case{"hand_target", "tcp_z tcp_x", "x"}, Case{"head_target", "head_pan head_tilt", "y"}}) {
    std::string printed;
    ASSERT_EQ(RunTwinbench("calibrate-target " + (dir / (std::string(c.frame) + ".csv")).string() +
                               " --frame " + c.frame + " --joints " + c.joints + " --inner-axis " +
                               c.axis + " --truth " + (dir / "truth.json").string() + " --out " +
                               (dir / c.frame).string(),
                           &printed),
              0)
        << printed;
    const nlohmann::json r = ReadJson(dir / c.frame / "calibration.json");
    for (const char* m : {"HSE", "HSA", "SFE", "SFA"}) {
      EXPECT_TRUE(r["center_of_rotation"].contains(m)) << m;
    }
    EXPECT_EQ(r["grid"], nlohmann::json({5, 5}));
    // The same calibration as the twin's own, from the written log.
    const nlohmann::json& twin = truth[c.frame]["twin_vs_truth"];
    EXPECT_NEAR(r["vs_truth"]["e_t_mm"].get<double>(), twin["e_t_mm"].get<double>(), 1e-6)
        << c.frame;
    EXPECT_NEAR(r["vs_truth"]["e_theta_deg"].get<double>(), twin["e_theta_deg"].get<double>(),
                1e-6);
    RecordProperty(std::string(c.frame) + "_vs_truth_mm",
                   std::to_string(r["vs_truth"]["e_t_mm"].get<double>()));
    EXPECT_LT(r["vs_truth"]["e_t_mm"].get<double>(), 1.0) << c.frame;
    EXPECT_LT(r["vs_truth"]["e_theta_deg"].get<double>(), 0.3) << c.frame;
    EXPECT_NEAR(r["axes_angle_deg"].get<double>(), 90.0, 1.0);
  }
  // One joint: the head's pan alone (the grid's poses at its first tilt) is a hinge whose
  // axis is the grid's AoR_z.
  {
    std::ifstream head(dir / "head_target.csv");
    std::vector<std::string> rows;
    for (std::string l; std::getline(head, l);) rows.push_back(l);
    auto tilt = [](const std::string& row) {
      const std::size_t a = row.find(',', row.find(',') + 1);
      return row.substr(a + 1, row.find(',', a + 1) - a - 1);
    };
    std::ofstream pan(dir / "pan.csv");
    pan << rows[0] << "\n";
    int kept = 0;
    for (std::size_t k = 1; k < rows.size(); ++k) {
      if (tilt(rows[k]) == tilt(rows[1])) {
        pan << rows[k] << "\n";
        ++kept;
      }
    }
    pan.close();
    ASSERT_EQ(kept, 5);
    std::string printed;
    ASSERT_EQ(
        RunTwinbench("calibrate-target " + (dir / "pan.csv").string() +
                         " --frame head_target --joints head_pan --out " + (dir / "pan").string(),
                     &printed),
        0)
        << printed;
    const nlohmann::json h = ReadJson(dir / "pan" / "calibration.json")["hinge"];
    const nlohmann::json g = ReadJson(dir / "head_target" / "calibration.json")["aor_z"]["axis"];
    Eigen::Vector3d a, b;
    for (int k = 0; k < 3; ++k) {
      a[k] = h["axis"][k].get<double>();
      b[k] = g[k].get<double>();
    }
    const double angle = std::acos(std::min(1.0, a.normalized().dot(b.normalized()))) / kDeg;
    RecordProperty("pan_axis_vs_grid_deg", std::to_string(angle));
    EXPECT_LT(angle, 0.2);
    EXPECT_NEAR(h["swept_deg"].get<double>(), 120.0, 1e-9);
    EXPECT_LT(h["radial_rms_m"].get<double>(), 0.5e-3);
  }
  // The calibration's settings from a YAML with the scenario's keys: the frame on HSA.
  {
    std::ofstream(dir / "hsa.yaml") << "calibration:\n  cor_method: HSA\n";
    ASSERT_EQ(RunTwinbench("calibrate-target " + (dir / "hand_target.csv").string() +
                           " --frame hand_target --joints tcp_z tcp_x --config " +
                           (dir / "hsa.yaml").string() + " --out " + (dir / "hsa").string()),
              0);
    EXPECT_EQ(ReadJson(dir / "hsa" / "calibration.json")["cor_method"], "HSA");
    std::ofstream(dir / "typo.yaml") << "calibration:\n  cor_methd: HSA\n";
    std::string printed;
    EXPECT_EQ(RunTwinbench("calibrate-target " + (dir / "hand_target.csv").string() +
                               " --frame hand_target --joints tcp_z tcp_x --config " +
                               (dir / "typo.yaml").string() + " --out " + (dir / "bad").string(),
                           &printed),
              2);
    EXPECT_NE(printed.find("calibration.cor_methd: unknown key"), std::string::npos) << printed;
  }
  // Broken logs.
  std::ifstream in(dir / "hand_target.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  auto write = [&](const std::string& name, std::vector<std::string> ls) {
    std::ofstream out(dir / name);
    for (const std::string& l : ls) out << l << "\n";
    return (dir / name).string();
  };
  std::vector<std::string> short_grid = lines;
  short_grid.pop_back();
  std::vector<std::string> nan_cell = lines, empty_cell = lines;
  nan_cell[3].replace(nan_cell[3].rfind(','), std::string::npos, ",nan");
  empty_cell[4].replace(empty_cell[4].rfind(','), std::string::npos, ",");
  const std::string hand = (dir / "hand_target.csv").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {hand + " --frame hand --joints tcp_z tcp_x", "no column 'hand.x' (frames: hand_target"},
      {hand + " --frame hand_target --joints tcp_z wrist", "no column 'wrist'"},
      {write("short.csv", short_grid) + " --frame hand_target --joints tcp_z tcp_x",
       "24 rows, but 5 x 5 distinct angles make a grid of 25 poses"},
      {write("nan.csv", nan_cell) + " --frame hand_target --joints tcp_z tcp_x",
       "line 4, column 10 (hand_target.qw): 'nan' is not a finite number"},
      {write("empty.csv", empty_cell) + " --frame hand_target --joints tcp_z tcp_x",
       "line 5, column 10 (hand_target.qw): empty"},
      {hand + " --frame hand_target --joints tcp_z tcp_x --method XYZ",
       "--method XYZ: expected HSE"},
  };
  for (const auto& [args, why] : cases) {
    std::string printed;
    EXPECT_EQ(
        RunTwinbench("calibrate-target " + args + " --out " + (dir / "bad").string(), &printed), 2)
        << args;
    EXPECT_NE(printed.find(why), std::string::npos) << printed;
  }
}

}  // namespace
}  // namespace twinbench
