// Recorded datasets (tools/engine/dataset): a sample written and read back is the same
// acquisition, bit for bit; every malformed dataset is an error naming the sample, the file
// and the problem.
#include "tools/engine/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "test_paths.hpp"
#include "tools/image_io.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

DatasetInfo SmallDataset(const std::string& name) {
  DatasetInfo info;
  info.dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(info.dir);
  info.source = "dataset_test";
  info.left.intrinsics = {64, 48, 60.0, 60.0, 31.5, 23.5};
  info.right = info.left;
  info.T_left_right.translation() = Eigen::Vector3d(0.05, 0, 0);
  info.urdf = test::TwinUrdf();
  info.stiffness_nominal << 20000, 20000, 12000, 12000, 6000, 5000, 5000;
  info.frames_per_sample = 2;
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.translation() = Eigen::Vector3d(0.01, 0.02, -0.15);
  b.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  info.tracker_calibration.emplace(a, b);
  WriteDatasetInfo(info);
  return info;
}

PoseAcquisition Acquisition(int pose, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PoseAcquisition a;
  a.pose = pose;
  a.payload = 2.5;
  a.design_candidate = 17;
  a.T_sensor_tcp_commanded.translation() = Eigen::Vector3d(0.01, 0.03, 0.45);
  HandView v;
  HeldPose& h = v.held;
  h.commanded.torso_yaw = 0.1;
  h.commanded.head = Eigen::Vector2d(0.05, 0.5);
  for (int k = 0; k < kArmDof; ++k) {
    h.commanded.arm[k] = u(rng);
    h.measured_motor_angles[k] = h.commanded.arm[k] + 1e-3 * u(rng);
    h.measured_torques[k] = 20 * u(rng);
  }
  h.truth = h.commanded;
  h.T_sensor_tcp_true = Eigen::Isometry3d::Identity();
  h.T_sensor_tcp_true.translation() = Eigen::Vector3d(0.011, 0.031, 0.452);
  for (int f = 0; f < 2; ++f) {
    v.frame.left_rgb = cv::Mat(48, 64, CV_8UC3);
    v.frame.right_rgb = cv::Mat(48, 64, CV_8UC3);
    cv::randu(v.frame.left_rgb, 0, 255);
    cv::randu(v.frame.right_rgb, 0, 255);
    a.frames.push_back(v);
  }
  TrackerErrorSample t;
  t.targets.ok = true;
  t.targets.head_cameras = 4;
  t.targets.hand_cameras = 3;
  t.targets.T_art_headtarget.translation() = Eigen::Vector3d(1, 2, 1.5);
  t.targets.T_art_handtarget.translation() = Eigen::Vector3d(1.2, 2.1, 1.1);
  t.held = h;
  t.T_J_tcp_true = Eigen::Isometry3d::Identity();
  a.tracker = t;
  return a;
}

TEST(Dataset, ASampleWrittenAndReadBackIsTheSameAcquisition) {
  const DatasetInfo written = SmallDataset("dataset_roundtrip");
  std::mt19937 rng(3);
  const PoseAcquisition a = Acquisition(7, rng);
  WriteDatasetSample(written, a, /*truth=*/true);
  const DatasetInfo info = ReadDatasetInfo(written.dir);
  EXPECT_EQ(info.poses, std::vector<int>{7});
  EXPECT_EQ(info.frames_per_sample, 2);
  EXPECT_EQ(info.stiffness_nominal, written.stiffness_nominal);
  ASSERT_TRUE(info.tracker_calibration.has_value());
  EXPECT_EQ(info.tracker_calibration->second.matrix(),
            written.tracker_calibration->second.matrix());
  const RobotKinematics nominal = DatasetNominal(info);
  bool truth = false;
  const PoseAcquisition b = ReadDatasetSample(info, 7, nominal, &truth);
  EXPECT_TRUE(truth);
  ASSERT_EQ(b.frames.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(cv::norm(a.frames[f].frame.left_rgb, b.frames[f].frame.left_rgb, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.frames[f].frame.right_rgb, b.frames[f].frame.right_rgb, cv::NORM_INF),
              0.0);
  }
  const HeldPose& h = b.frames.front().held;
  EXPECT_EQ(h.measured_motor_angles, a.frames[0].held.measured_motor_angles);
  EXPECT_EQ(h.measured_torques, a.frames[0].held.measured_torques);
  EXPECT_EQ(h.commanded.head, a.frames[0].held.commanded.head);
  EXPECT_EQ(h.truth.arm, a.frames[0].held.truth.arm);
  EXPECT_EQ(h.T_sensor_tcp_true.matrix(), a.frames[0].held.T_sensor_tcp_true.matrix());
  // The robot's own FK at theta_nom = delta + tau / K_nom.
  RobotConfiguration est = h.commanded;
  est.arm =
      FlexibleJointLinkAngles(h.measured_motor_angles, h.measured_torques, info.stiffness_nominal);
  EXPECT_EQ(h.T_sensor_tcp_fk.matrix(), ComputeFrames(nominal, est).T_sensor_tcp.matrix());
  EXPECT_EQ(b.payload, 2.5);
  EXPECT_EQ(b.design_candidate, std::optional<int>(17));
  ASSERT_TRUE(b.tracker.has_value());
  EXPECT_TRUE(b.tracker->ok);
  EXPECT_EQ(b.tracker->hand_cameras, 3);
  EXPECT_TRUE(b.tracker->has_truth);
  EXPECT_EQ(b.frames.front().baseline, 0.05);
}

TEST(Dataset, EveryMalformedDatasetNamesTheSampleTheFileAndTheProblem) {
  const DatasetInfo written = SmallDataset("dataset_bad");
  std::mt19937 rng(4);
  WriteDatasetSample(written, Acquisition(0, rng), true);
  const fs::path sample = SampleDir(written, 0);
  const fs::path keep = written.dir.string() + "_keep";
  fs::remove_all(keep);
  fs::copy(written.dir, keep, fs::copy_options::recursive);
  auto restore = [&] {
    fs::remove_all(written.dir);
    fs::copy(keep, written.dir, fs::copy_options::recursive);
  };
  auto error = [&]() -> std::string {
    try {
      const DatasetInfo info = ReadDatasetInfo(written.dir);
      ReadDatasetSample(info, info.poses.front(), DatasetNominal(info));
    } catch (const DatasetError& e) {
      return e.what();
    }
    return "(no error)";
  };
  auto replace = [](const fs::path& file, const std::string& from, const std::string& to) {
    std::ifstream in(file);
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    std::ofstream(file) << s;
  };
  struct Case {
    std::string name;
    std::function<void()> edit;
    std::string expected;
  };
  const std::string where = written.dir.string() + ": sample pose_00000: ";
  const std::vector<Case> cases = {
      {"missing image", [&] { fs::remove(sample / "right_1.png"); },
       where + "right_1.png: missing"},
      {"wrong size",
       [&] { WritePng((sample / "left.png").string(), cv::Mat(10, 20, CV_8UC3, cv::Scalar(9))); },
       where + "left.png: 20x10 pixels, but the declared image_size is 64x48"},
      {"unreadable image", [&] { std::ofstream(sample / "left.png") << "not a png"; },
       where + "left.png: not a PNG or JPEG image"},
      {"truncated image",
       [&] { fs::resize_file(sample / "left.png", fs::file_size(sample / "left.png") / 2); },
       where + "left.png: not a readable PNG image"},
      {"empty image", [&] { std::ofstream(sample / "left.png"); },
       where + "left.png: not a PNG or JPEG image (the bench reads those two; the file is empty)"},
      {"no joints", [&] { fs::remove(sample / "joints.json"); }, where + "joints.json: missing"},
      {"unknown joint", [&] { replace(sample / "joints.json", "\"arm3\"", "\"arm9\""); },
       "joints.json: commanded.arm9: 'arm9' is no joint of the dataset's robot"},
      {"NaN",
       [&] { replace(sample / "joints.json", "\"payload_kg\": 2.5", "\"payload_kg\": NaN"); },
       "joints.json: not JSON"},
      {"null joint",
       [&] { replace(sample / "joints.json", "\"arm2\":", "\"arm2\": null, \"x\":"); },
       "joints.json: "},
      {"bad pose", [&] { replace(sample / "truth.json", "\"matrix\": [", "\"matrix\": [2, "); },
       where + "truth.json: T_sensor_tcp_true.matrix: expected 16 numbers"},
      {"not a sample", [&] { fs::create_directories(written.dir / "samples" / "extra"); },
       "samples/extra: not a sample (samples/ holds folders pose_NNNNN)"},
      {"bad key",
       [&] { replace(written.dir / "dataset.yaml", "frames_per_sample", "frames_per_pose"); },
       "dataset.yaml: frames_per_pose: unknown key"},
      {"bad distortion",
       [&] {
         replace(written.dir / "dataset.yaml", "distortion_model: none",
                 "distortion_model: fisheye");
       },
       "dataset.yaml: cameras.left.distortion_model: expected none, plumb_bob or rational"},
      {"no dataset.yaml", [&] { fs::remove(written.dir / "dataset.yaml"); },
       "dataset.yaml: missing (a dataset folder holds dataset.yaml)"},
  };
  EXPECT_EQ(error(), "(no error)");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    c.edit();
    const std::string e = error();
    EXPECT_NE(e.find(c.expected), std::string::npos) << e;
    restore();
  }
}

}  // namespace
}  // namespace twinbench
