#include "sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/math/pose.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

// Writes a scenario into the test's temporary folder and returns its path.
std::string WriteScenario(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream out(path);
  out << text;
  return path;
}

// The model block with the real model files by absolute path.
std::string Model() {
  return "model:\n  mjcf: " + test::TwinMjcf() + "\n  urdf: " + test::TwinUrdf() + "\n";
}

const char* const kArmPose = "poses:\n  - head_deg: [0, 30]\n    arm_deg: [0, 0, 0, 0, 0, 0, 0]\n";

// The message of the ScenarioError that loading `path` throws ("" and a failure if none).
std::string LoadError(const std::string& path) {
  try {
    LoadScenario(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError for " << path;
  return "";
}

// Loads a scenario written from `text` and expects "<file>: <key_path>: " and `problem`.
void ExpectError(const std::string& name, const std::string& text, const std::string& key_path,
                 const std::string& problem) {
  const std::string path = WriteScenario(name, text);
  const std::string message = LoadError(path);
  EXPECT_NE(message.find(path + ": " + key_path + ": "), std::string::npos) << message;
  EXPECT_NE(message.find(problem), std::string::npos) << message;
}

TEST(Scenario, DefaultParsesToSiUnits) {
  const Scenario s = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  EXPECT_EQ(s.seed, 42u);
  // Model paths are resolved against scenarios/, not the working directory.
  EXPECT_EQ(std::filesystem::path(s.mjcf_path),
            std::filesystem::path(test::TwinMjcf()).lexically_normal());
  EXPECT_EQ(std::filesystem::path(s.urdf_path),
            std::filesystem::path(test::TwinUrdf()).lexically_normal());
  EXPECT_EQ(s.environment.background, Background::kSemiCluttered);
  EXPECT_DOUBLE_EQ(s.environment.exposure_ms, 30.0);
  EXPECT_FALSE(s.environment.shadows);

  // deg -> rad and mm -> m.
  EXPECT_DOUBLE_EQ(s.errors.joint_offsets[0], 0.15 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.errors.joint_offsets[1], -0.1 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.errors.d_errors[2], 0.8e-3);
  EXPECT_DOUBLE_EQ(s.errors.a_errors[6], -0.6e-3);
  EXPECT_DOUBLE_EQ(s.sensor_noise.motor_angle_sigma, 0.001 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.sensor_noise.torque_sigma, 0.05);
  const Eigen::Isometry3d docking = PoseFromXyzRpy(
      {1.0e-3, -0.8e-3, 0.6e-3}, {0.1 * kRadPerDeg, -0.08 * kRadPerDeg, 0.12 * kRadPerDeg});
  EXPECT_TRUE(s.errors.docking.isApprox(docking, 1e-15));
  EXPECT_NEAR(s.errors.extrinsics.translation().x(), 0.5e-3, 1e-15);
  EXPECT_NEAR(RotationAngle(s.errors.extrinsics.linear()),
              RotationAngle(PoseFromXyzRpy(Eigen::Vector3d::Zero(),
                                           kRadPerDeg * Eigen::Vector3d(0.05, -0.04, 0.05))
                                .linear()),
              1e-15);

  // Stiffness is already SI (Nm/rad).
  EXPECT_DOUBLE_EQ(s.stiffness.k_nominal[0], 20000.0);
  EXPECT_DOUBLE_EQ(s.stiffness.k_nominal[6], 5000.0);
  for (int i = 0; i < kArmDof; ++i) {
    const double ratio = s.stiffness.k_true[i] / s.stiffness.k_nominal[i];
    EXPECT_GE(std::abs(ratio - 1.0), 0.099) << "joint " << i;
    EXPECT_LE(std::abs(ratio - 1.0), 0.201) << "joint " << i;
  }
  EXPECT_TRUE(s.stiffness.k_lateral.isZero(0.0));

  ASSERT_EQ(s.poses.size(), 1u);
  const PoseConfig& p = s.poses[0];
  EXPECT_DOUBLE_EQ(p.head[0], 0.0);
  EXPECT_DOUBLE_EQ(p.head[1], 30.0 * kRadPerDeg);
  EXPECT_FALSE(p.arm.has_value());
  EXPECT_FALSE(p.ik_preferred.has_value());
  ASSERT_TRUE(p.T_sensor_tcp.has_value());
  EXPECT_TRUE(p.T_sensor_tcp->translation().isApprox(Eigen::Vector3d(0.0, 0.03, 0.45), 1e-15));
  const Eigen::Matrix3d expected =
      PoseFromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(30, -70, 0) * M_PI / 180.0).linear();
  EXPECT_TRUE(p.T_sensor_tcp->linear().isApprox(expected, 1e-15));
}

TEST(Scenario, DefaultsApplyWhenOptionalKeysAreMissing) {
  const std::string path =
      WriteScenario("minimal.yaml", Model() +
                                        "errors:\n  stiffness_nominal: [1000, 2000, 3000, "
                                        "4000, 5000, 6000, 7000]\n" +
                                        kArmPose);
  const Scenario s = LoadScenario(path);
  const Scenario d;  // the struct defaults
  EXPECT_EQ(s.path, path);
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_EQ(s.environment.background, d.environment.background);
  EXPECT_EQ(s.environment.torso_yaw, d.environment.torso_yaw);
  EXPECT_EQ(s.environment.exposure_ms, d.environment.exposure_ms);
  EXPECT_EQ(s.environment.light_scale, d.environment.light_scale);
  EXPECT_EQ(s.environment.shadows, d.environment.shadows);
  EXPECT_EQ(s.camera_noise.read_sigma, d.camera_noise.read_sigma);
  EXPECT_EQ(s.camera_noise.shot_gain, d.camera_noise.shot_gain);
  EXPECT_EQ(s.sensor_noise.motor_angle_sigma, d.sensor_noise.motor_angle_sigma);
  EXPECT_EQ(s.sensor_noise.torque_sigma, d.sensor_noise.torque_sigma);
  EXPECT_TRUE(s.errors.joint_offsets.isZero(0.0));
  EXPECT_TRUE(s.errors.d_errors.isZero(0.0));
  EXPECT_TRUE(s.errors.a_errors.isZero(0.0));
  EXPECT_TRUE(s.errors.docking.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  EXPECT_TRUE(s.errors.extrinsics.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  EXPECT_TRUE(s.stiffness.k_lateral.isZero(0.0));
  // stiffness_true absent: the twin has the nominal stiffness.
  EXPECT_EQ(s.stiffness.k_nominal[3], 4000.0);
  EXPECT_EQ(s.stiffness.k_true, s.stiffness.k_nominal);
  ASSERT_EQ(s.poses.size(), 1u);
  ASSERT_TRUE(s.poses[0].arm.has_value());
  EXPECT_TRUE(s.poses[0].arm->isZero(0.0));
  EXPECT_FALSE(s.poses[0].T_sensor_tcp.has_value());
}

TEST(Scenario, RelativeModelPathsStartAtTheScenarioFolder) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "scenario_relative" / "sub";
  fs::create_directories(dir);
  fs::copy_file(test::TwinUrdf(), dir.parent_path() / "nominal.urdf",
                fs::copy_options::overwrite_existing);
  const std::string path =
      WriteScenario("scenario_relative/sub/s.yaml", "model:\n  mjcf: " + test::TwinMjcf() +
                                                        "\n  urdf: ../nominal.urdf\n" + kArmPose);
  const Scenario s = LoadScenario(path);
  EXPECT_EQ(fs::path(s.urdf_path),
            fs::absolute(dir.parent_path() / "nominal.urdf").lexically_normal());
}

TEST(Scenario, ArmPoseTcpPoseAndLateralStiffness) {
  const Scenario s = LoadScenario(WriteScenario(
      "poses.yaml", Model() + "errors:\n  lateral_stiffness: [0, 100, 1e8, 0, 5e5, 0, 0]\n"
                              "poses:\n"
                              "  - head_deg: [-90, -20]\n    arm_deg: [210, -210, 90, 0, 0, 0, 1]\n"
                              "  - head_deg: [90, 40]\n"
                              "    tcp_in_sensor: {xyz_m: [0.1, -0.2, 1.5], rpy_deg: [90, 0, 0]}\n"
                              "    ik_preferred_deg: [0, 10, 0, 20, 0, 30, 0]\n"));
  EXPECT_DOUBLE_EQ(s.stiffness.k_lateral[2], 1e8);
  EXPECT_DOUBLE_EQ(s.stiffness.k_lateral[4], 5e5);
  ASSERT_EQ(s.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(s.poses[0].head[0], -M_PI_2);
  EXPECT_DOUBLE_EQ((*s.poses[0].arm)[1], -210.0 * kRadPerDeg);
  ASSERT_TRUE(s.poses[1].T_sensor_tcp.has_value());
  // Roll of 90 deg: the TCP's y axis is the sensor's z axis.
  EXPECT_TRUE(s.poses[1].T_sensor_tcp->linear().col(1).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  ASSERT_TRUE(s.poses[1].ik_preferred.has_value());
  EXPECT_DOUBLE_EQ((*s.poses[1].ik_preferred)[5], 30.0 * kRadPerDeg);
}

TEST(Scenario, BackgroundNamesRoundTrip) {
  for (const Background b :
       {Background::kNone, Background::kSemiCluttered, Background::kCluttered}) {
    const Scenario s = LoadScenario(WriteScenario(
        "bg.yaml", Model() + "environment:\n  background: " + BackgroundName(b) + "\n" + kArmPose));
    EXPECT_EQ(s.environment.background, b);
  }
}

// One test per kind of error.

TEST(ScenarioError, MissingFile) {
  const std::string path = ::testing::TempDir() + "/does_not_exist.yaml";
  const std::string message = LoadError(path);
  EXPECT_NE(message.find(path + ": cannot open"), std::string::npos) << message;
}

TEST(ScenarioError, MalformedYaml) {
  const std::string path =
      WriteScenario("malformed.yaml", Model() + "environment: {background: none\n" + kArmPose);
  const std::string message = LoadError(path);
  EXPECT_NE(message.find(path + ": line "), std::string::npos) << message;
  EXPECT_NE(message.find("malformed YAML"), std::string::npos) << message;
}

// Found by fuzzing (tests/fuzz/regressions/scenario/): yaml-cpp 0.7's LoadAll never returned on
// a line starting with a stray ','. The reader counts the documents itself and parses one.
TEST(ScenarioError, StrayCommaIsAnErrorNotAHang) {
  const std::string path = WriteScenario("stray_comma.yaml", ", stiffness, tcp]\n  expect: x\n");
  EXPECT_NE(LoadError(path).find(path + ": "), std::string::npos);
  const std::string leading = WriteScenario("leading_comma.yaml", ",\n");
  EXPECT_NE(LoadError(leading).find(leading + ": "), std::string::npos);
}

TEST(ScenarioError, MoreThanOneDocumentOrANulByte) {
  const std::string two = WriteScenario(
      "two_documents.yaml", "# a comment\n---\n" + Model() + kArmPose + "---\nseed: 3\n");
  EXPECT_NE(LoadError(two).find(two + ": expected one YAML document, got 2"), std::string::npos);
  const std::string ended = WriteScenario("ended.yaml", Model() + kArmPose + "...\nseed: 3\n");
  EXPECT_NE(LoadError(ended).find("expected one YAML document, got 2"), std::string::npos);
  // One document between its markers, a directive and a comment after it: one.
  const std::string one =
      WriteScenario("one_document.yaml", "%YAML 1.2\n---\n" + Model() + kArmPose + "...\n# end\n");
  EXPECT_NO_THROW(LoadScenario(one));
  const std::string nul = WriteScenario("nul.yaml", Model() + std::string("seed: 1\0\n", 9));
  EXPECT_NE(LoadError(nul).find(nul + ": byte "), std::string::npos);
  EXPECT_NE(LoadError(nul).find("is a NUL: not a YAML text file"), std::string::npos);
}

TEST(ScenarioError, UnknownTopLevelKey) {
  ExpectError("unknown_top.yaml", Model() + "colour: red\n" + kArmPose, "colour",
              "unknown key; allowed keys: seed, model, environment, camera_noise, "
              "sensor_noise, errors, perception, registration, calibration, tracker, verification, "
              "identification, "
              "poses");
}

TEST(ScenarioError, UnknownNestedKey) {
  ExpectError(
      "unknown_nested.yaml",
      Model() + "errors:\n  docking:\n    xyz_mm: [0, 0, 0]\n    rpy: [0, 0, 0]\n" + kArmPose,
      "errors.docking.rpy", "unknown key; allowed keys: xyz_mm, rpy_deg");
}

TEST(ScenarioError, WrongType) {
  ExpectError("wrong_type.yaml",
              Model() + "errors:\n  joint_offsets_deg: [0, 0, 0, abc, 0, 0, 0]\n" + kArmPose,
              "errors.joint_offsets_deg[3]", "expected a number, got 'abc'");
}

TEST(ScenarioError, MapWhereListExpected) {
  ExpectError("map_for_list.yaml", Model() + "errors:\n  link_a_errors_mm: {a: 1}\n" + kArmPose,
              "errors.link_a_errors_mm", "expected a list of 7 numbers, got a map");
}

TEST(ScenarioError, QuotedNumberIsAString) {
  ExpectError("quoted.yaml", Model() + "seed: \"7\"\n" + kArmPose, "seed",
              "expected an unsigned integer, got '7' (a quoted string)");
}

TEST(ScenarioError, WrongListLength) {
  ExpectError("wrong_length.yaml",
              Model() + "errors:\n  link_d_errors_mm: [0, 0, 0, 0, 0, 0]\n" + kArmPose,
              "errors.link_d_errors_mm", "expected a list of 7 numbers, got 6");
}

TEST(ScenarioError, OutOfRange) {
  ExpectError("out_of_range.yaml", Model() + "environment:\n  exposure_ms: 0\n" + kArmPose,
              "environment.exposure_ms", "expected a number in (0, 200], got '0'");
  ExpectError("out_of_range_tilt.yaml",
              Model() + "poses:\n  - head_deg: [0, 41]\n    arm_deg: [0, 0, 0, 0, 0, 0, 0]\n",
              "poses[0].head_deg[1]", "expected a number in [-20, 40], got '41'");
  ExpectError("out_of_range_lateral.yaml",
              Model() + "errors:\n  lateral_stiffness: [0, 0, 0, 0, 0, 50, 0]\n" + kArmPose,
              "errors.lateral_stiffness[5]", "expected 0 or a number in [100, 1e8], got '50'");
}

TEST(ScenarioError, NaN) {
  ExpectError(
      "nan.yaml",
      Model() + "errors:\n  docking: {xyz_mm: [0, 0, 0], rpy_deg: [0, .nan, 0]}\n" + kArmPose,
      "errors.docking.rpy_deg[1]", "expected a number in [-10, 10], got '.nan'");
}

TEST(ScenarioError, MissingRequiredKey) {
  ExpectError("missing_key.yaml", "model:\n  mjcf: " + test::TwinMjcf() + "\n" + kArmPose,
              "model.urdf", "missing required key");
}

TEST(ScenarioError, BothArmAndTcp) {
  ExpectError("both.yaml",
              Model() + kArmPose +
                  "  - head_deg: [0, 30]\n    arm_deg: [0, 0, 0, 0, 0, 0, 0]\n"
                  "    tcp_in_sensor: {xyz_m: [0, 0, 0.5], rpy_deg: [0, 0, 0]}\n",
              "poses[1]", "give exactly one of arm_deg or tcp_in_sensor");
}

TEST(ScenarioError, NeitherArmNorTcp) {
  ExpectError("neither.yaml", Model() + "poses:\n  - head_deg: [0, 30]\n", "poses[0]",
              "give exactly one of arm_deg or tcp_in_sensor");
}

TEST(ScenarioError, IkPreferredWithoutTcp) {
  ExpectError("ik_without_tcp.yaml",
              Model() + kArmPose + "    ik_preferred_deg: [0, 0, 0, 0, 0, 0, 0]\n",
              "poses[0].ik_preferred_deg", "only allowed together with tcp_in_sensor");
}

TEST(ScenarioError, MissingModelFile) {
  const std::string resolved = ::testing::TempDir() + "/no_such_model.xml";
  ExpectError("missing_model.yaml",
              "model:\n  mjcf: no_such_model.xml\n  urdf: " + test::TwinUrdf() + "\n" + kArmPose,
              "model.mjcf",
              "file not found: " + std::filesystem::absolute(resolved).lexically_normal().string());
}

TEST(ScenarioError, EmptyPosesList) {
  ExpectError("empty_poses.yaml", Model() + "poses: []\n", "poses",
              "expected at least one pose, got an empty list");
}

}  // namespace
}  // namespace twinbench

namespace twinbench {
namespace {

TEST(Scenario, RegistrationSettingsDefaultToTheThesisAndCanBeSet) {
  const Scenario d = LoadScenario(WriteScenario("reg_default.yaml", Model() + kArmPose));
  EXPECT_EQ(d.registration.fine.residual, FineResidual::kPointToPoint);
  EXPECT_DOUBLE_EQ(d.registration.fine.max_correspondence_distance, 1.0);  // Sec. 3.2
  EXPECT_DOUBLE_EQ(d.registration.fpfh.feature_radius, 0.02);              // Sec. 3.1.2
  EXPECT_DOUBLE_EQ(d.registration.shot.feature_radius, 0.03);
  EXPECT_EQ(d.registration.cshot.descriptor, Descriptor::kCshot);
  EXPECT_EQ(d.registration.sift.octaves, 4);  // Table 3.1
  EXPECT_DOUBLE_EQ(d.registration.sift.min_contrast, 5.0);

  const Scenario s = LoadScenario(WriteScenario(
      "reg_set.yaml", Model() + kArmPose +
                          "registration:\n"
                          "  fine: {residual: gicp, max_correspondence_distance_m: 0.05,\n"
                          "         rotation_tolerance_deg: 0.001, gicp_epsilon: 0.001,\n"
                          "         refine_distance_m: 0.002}\n"
                          "  sift: {octaves: 3, min_contrast: 2.5}\n"
                          "  shot: {feature_radius_m: 0.04, max_iterations: 200,\n"
                          "         voxel_leaf_m: 0.0015, keypoint_spacing_m: 0}\n"));
  EXPECT_EQ(s.registration.fine.residual, FineResidual::kGeneralized);
  EXPECT_DOUBLE_EQ(s.registration.fine.max_correspondence_distance, 0.05);
  EXPECT_DOUBLE_EQ(s.registration.fine.rotation_tolerance, 0.001 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(s.registration.fine.gicp_epsilon, 0.001);
  EXPECT_DOUBLE_EQ(s.registration.fine.refine_distance, 0.002);
  EXPECT_DOUBLE_EQ(d.registration.fine.refine_distance, 0.0);
  EXPECT_EQ(s.registration.sift.octaves, 3);
  EXPECT_DOUBLE_EQ(s.registration.shot.feature_radius, 0.04);
  EXPECT_EQ(s.registration.shot.max_iterations, 200);
  EXPECT_DOUBLE_EQ(s.registration.shot.voxel_leaf, 0.0015);
  EXPECT_DOUBLE_EQ(s.registration.shot.keypoint_spacing, 0.0);
  EXPECT_DOUBLE_EQ(s.registration.fpfh.feature_radius, 0.02);  // untouched
}

TEST(ScenarioError, RegistrationKeys) {
  ExpectError("reg_residual.yaml", Model() + kArmPose + "registration:\n  fine: {residual: icp}\n",
              "registration.fine.residual",
              "expected one of point-to-point, point-to-plane, gicp, got 'icp'");
  ExpectError("reg_int.yaml", Model() + kArmPose + "registration:\n  sift: {octaves: 2.5}\n",
              "registration.sift.octaves", "expected an integer, got '2.5'");
  ExpectError("reg_unknown.yaml", Model() + kArmPose + "registration:\n  ndt: {}\n",
              "registration.ndt", "unknown key; allowed keys: fine, sift, fpfh, shot, cshot");
}

}  // namespace
}  // namespace twinbench

namespace twinbench {
namespace {

TEST(Scenario, TrackerKeys) {
  const Scenario s = LoadScenario(WriteScenario(
      "tracker.yaml", Model() + kArmPose +
                          "tracker:\n"
                          "  cameras_enabled: [true, false, true, false, true, false]\n"
                          "  translation_sigma_mm: 2.5\n  rotation_sigma_deg: 2\n"
                          "  hand_target: {xyz_mm: [40, 0, -50], rpy_deg: [0, 90, 0]}\n"));
  EXPECT_FALSE(s.tracker.camera_enabled[1]);
  EXPECT_TRUE(s.tracker.camera_enabled[4]);
  EXPECT_DOUBLE_EQ(s.tracker.translation_sigma, 2.5e-3);
  EXPECT_DOUBLE_EQ(s.tracker.rotation_sigma, 2.0 * kRadPerDeg);
  EXPECT_TRUE(s.tracker.T_tcp_target.translation().isApprox(Eigen::Vector3d(0.04, 0, -0.05)));
  ExpectError("tracker_cams.yaml",
              Model() + kArmPose + "tracker:\n  cameras_enabled: [true, true]\n",
              "tracker.cameras_enabled", "expected a list of 6 booleans, got 2");
}

}  // namespace
}  // namespace twinbench

namespace twinbench {
namespace {

TEST(Scenario, PerceptionKeysDefaultToTheThesisAndCanBeSet) {
  const Scenario d = LoadScenario(WriteScenario("perc_default.yaml", Model() + kArmPose));
  EXPECT_EQ(d.perception.stereo.mode, StereoMode::kSgbm3Way);
  EXPECT_DOUBLE_EQ(d.perception.pass_through.max, 0.7);  // Sec. 2.2
  EXPECT_DOUBLE_EQ(d.perception.voxel_leaf, 0.002);      // Sec. 6.4
  EXPECT_TRUE(d.perception.remove_outliers);
  EXPECT_EQ(d.perception.outliers.k, 20);
  EXPECT_EQ(d.registration.fine.anderson_depth, 5);
  EXPECT_EQ(d.registration.fine.warm_up_points, 1000);

  const Scenario s = LoadScenario(WriteScenario(
      "perc_set.yaml",
      Model() + kArmPose +
          "perception:\n"
          "  stereo: {mode: census-sgm, min_depth_m: 0.3, max_depth_m: 0.8, block_size: 7,\n"
          "           subpixel_radius_px: 4, subpixel_iterations: 2}\n"
          "  pass_through_max_m: 0.65\n"
          "  voxel_leaf_m: 0\n"
          "  outlier_removal: {enabled: false, k: 30, d_thres: 2, two_sided: true}\n"
          "  segmentation: {box_min_m: [-0.1, -0.1, -0.1], box_max_m: [0.1, 0.1, 0.2],\n"
          "                 cluster_tolerance_m: 0.004, keep_radius_m: 0.05}\n"
          "registration:\n  fine: {anderson_depth: 0, warm_up_points: 0}\n"));
  EXPECT_EQ(s.perception.stereo.mode, StereoMode::kCensusSgm);
  EXPECT_DOUBLE_EQ(s.perception.stereo.min_depth, 0.3);
  EXPECT_DOUBLE_EQ(s.perception.stereo.max_depth, 0.8);
  EXPECT_EQ(s.perception.stereo.block_size, 7);
  EXPECT_EQ(s.perception.stereo.subpixel_radius, 4);
  EXPECT_EQ(s.perception.stereo.subpixel_iterations, 2);
  EXPECT_EQ(d.perception.stereo.subpixel_radius, 0);
  EXPECT_DOUBLE_EQ(s.perception.pass_through.max, 0.65);
  EXPECT_DOUBLE_EQ(s.perception.voxel_leaf, 0.0);
  EXPECT_FALSE(s.perception.remove_outliers);
  EXPECT_EQ(s.perception.outliers.k, 30);
  EXPECT_DOUBLE_EQ(s.perception.outliers.d_thres, 2.0);
  EXPECT_TRUE(s.perception.outliers.two_sided);
  EXPECT_TRUE(s.perception.segmentation.box_max.isApprox(Eigen::Vector3d(0.1, 0.1, 0.2)));
  EXPECT_DOUBLE_EQ(s.perception.segmentation.cluster_tolerance, 0.004);
  EXPECT_DOUBLE_EQ(s.perception.segmentation.keep_radius, 0.05);
  EXPECT_EQ(s.registration.fine.anderson_depth, 0);
  EXPECT_EQ(s.registration.fine.warm_up_points, 0);
}

TEST(ScenarioError, PerceptionKeys) {
  ExpectError("perc_subpixel.yaml",
              Model() + kArmPose + "perception:\n  stereo: {subpixel_radius_px: 11}\n",
              "perception.stereo.subpixel_radius_px", "11");
  ExpectError("perc_mode.yaml", Model() + kArmPose + "perception:\n  stereo: {mode: bm}\n",
              "perception.stereo.mode",
              "expected one of sgbm-3way, sgbm, hh, census-sgm, got 'bm'");
  ExpectError("perc_depths.yaml",
              Model() + kArmPose + "perception:\n  stereo: {min_depth_m: 0.8, max_depth_m: 0.5}\n",
              "perception.stereo", "min_depth_m (0.8) must be below max_depth_m (0.5)");
  ExpectError("perc_symmetric.yaml",
              Model() + kArmPose + "perception:\n  stereo: {subpixel_symmetric: true}\n",
              "perception.stereo",
              "subpixel_symmetric needs the window refinement (subpixel_radius_px > 0, "
              "subpixel_method window or quadric)");
  ExpectError("perc_block.yaml", Model() + kArmPose + "perception:\n  stereo: {block_size: 4}\n",
              "perception.stereo.block_size", "expected an odd integer, got '4'");
  ExpectError("perc_leaf.yaml", Model() + kArmPose + "perception:\n  voxel_leaf_m: -0.001\n",
              "perception.voxel_leaf_m", "expected 0 or a number in [0.0001, 0.05], got '-0.001'");
  ExpectError("perc_box.yaml",
              Model() + kArmPose + "perception:\n  segmentation: {box_min_m: [0.2, 0, 0]}\n",
              "perception.segmentation",
              "box_min_m must lie below box_max_m on every axis, not on axis 0");
}

}  // namespace
}  // namespace twinbench

namespace twinbench {
namespace {

TEST(Scenario, VerificationKeys) {
  const Scenario d = LoadScenario(WriteScenario("verif_default.yaml", Model() + kArmPose));
  EXPECT_EQ(d.verification.poses, 30);
  EXPECT_EQ(d.verification.methods, (std::vector<RegistrationMethod>{RegistrationMethod::kFkIcp}));
  const Scenario s = LoadScenario(WriteScenario(
      "verif.yaml",
      Model() + kArmPose +
          "verification:\n  poses: 8\n  methods: [fk-icp, fpfh]\n  target: design\n"
          "  depth_range_m: [0.4, 0.5]\n  tolerance_mm: 1.5\n  tolerance_deg: 0.3\n"));
  EXPECT_EQ(s.verification.poses, 8);
  EXPECT_EQ(s.verification.methods, (std::vector<RegistrationMethod>{RegistrationMethod::kFkIcp,
                                                                     RegistrationMethod::kFpfh}));
  EXPECT_EQ(s.verification.target, RegistrationTarget::kDesign);
  EXPECT_DOUBLE_EQ(s.verification.z_max, 0.5);
  EXPECT_DOUBLE_EQ(s.verification.verdict.bound_t, 1.5e-3);
  EXPECT_DOUBLE_EQ(s.verification.verdict.bound_theta, 0.3 * kRadPerDeg);
  ExpectError("verif_method.yaml", Model() + kArmPose + "verification:\n  methods: [icp]\n",
              "verification.methods[0]",
              "expected one of fk-icp, sift, fpfh, shot, cshot, got 'icp'");
  ExpectError("verif_range.yaml",
              Model() + kArmPose + "verification:\n  depth_range_m: [0.5, 0.4]\n",
              "verification.depth_range_m", "expected [min, max] with min < max");
}

TEST(Scenario, VerificationTrackerAndModelFrom) {
  const Scenario d = LoadScenario(WriteScenario("verif_tracker_default.yaml", Model() + kArmPose));
  EXPECT_TRUE(d.verification.tracker);
  EXPECT_EQ(d.verification.tracker_hand_configurations, 3);
  EXPECT_TRUE(d.verification.model_from.empty());
  WriteScenario("verif_model_base.yaml", Model() + kArmPose);
  const Scenario s = LoadScenario(
      WriteScenario("verif_tracker.yaml",
                    Model() + kArmPose +
                        "verification:\n  tracker: false\n  tracker_hand_configurations: 5\n"
                        "  model_from: verif_model_base.yaml\n"));
  EXPECT_FALSE(s.verification.tracker);
  EXPECT_EQ(s.verification.tracker_hand_configurations, 5);
  EXPECT_TRUE(std::filesystem::equivalent(s.verification.model_from,
                                          ::testing::TempDir() + "/verif_model_base.yaml"));
  ExpectError("verif_model_missing.yaml",
              Model() + kArmPose + "verification:\n  model_from: nowhere.yaml\n",
              "verification.model_from", "no such scenario");
}

// `extends:` overlays a scenario on a base in the same folder: maps merge key by key,
// lists and scalars replace; the base's own keys stay.
TEST(Scenario, ExtendsOverlaysTheBase) {
  WriteScenario("ext_base.yaml", "seed: 5\n" + Model() +
                                     "environment:\n  exposure_ms: 30\n  torso_yaw_deg: 10\n"
                                     "errors:\n  joint_offsets_deg: [1, 2, 3, 4, 5, 6, 7]\n" +
                                     kArmPose);
  WriteScenario("ext_mid.yaml", "extends: ext_base.yaml\nenvironment:\n  exposure_ms: 15\n");
  const Scenario s =
      LoadScenario(WriteScenario("ext_top.yaml",
                                 "extends: ext_mid.yaml\nseed: 9\n"
                                 "errors:\n  joint_offsets_deg: [0, 0, 0, 0, 0, 0, 1]\n"));
  EXPECT_EQ(s.seed, 9u);
  EXPECT_DOUBLE_EQ(s.environment.exposure_ms, 15.0);
  EXPECT_NEAR(s.environment.torso_yaw, 10.0 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(s.errors.joint_offsets[6], kRadPerDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.errors.joint_offsets[0], 0.0);
  ASSERT_EQ(s.poses.size(), 1u);
  EXPECT_NE(ResolvedScenarioYaml(::testing::TempDir() + "/ext_top.yaml").find("exposure_ms: 15"),
            std::string::npos);
  // The environment scenarios of Table 6.2 extend the default.
  const Scenario env3 = LoadScenario(test::SourcePath("scenarios/table6_2_env3.yaml"));
  EXPECT_DOUBLE_EQ(env3.environment.exposure_ms, 15.0);
  EXPECT_NEAR(env3.environment.torso_yaw, 90.0 * kRadPerDeg, 1e-12);
  EXPECT_EQ(env3.verification.poses, 30);
  ExpectError("ext_missing.yaml", "extends: nowhere.yaml\n", "extends", "no such scenario");
  ExpectError("ext_path.yaml", "extends: ../x.yaml\n", "extends",
              "expected the name of a scenario in the same folder");
  EXPECT_NE(LoadError(WriteScenario("ext_cycle.yaml", "extends: ext_cycle.yaml\n"))
                .find("ext_cycle.yaml: extends: more than 8 levels of extends"),
            std::string::npos);
  // Found by fuzzing (tests/fuzz/regressions/scenario/complex_key_over_a_base.yaml): a key
  // that is a map (`? {a: b}`), overlaid on the base, escaped as yaml-cpp's BadConversion.
  ExpectError("ext_complex_key.yaml", "extends: ext_base.yaml\n? {a: b}\n: 1\n", "(root)",
              "expected names as keys, got a key that is a map");
  ExpectError("ext_complex_nested.yaml", "extends: ext_base.yaml\nenvironment:\n  ? [1]\n  : 2\n",
              "environment", "expected names as keys, got a key that is a list");
}

TEST(Scenario, IdentificationKeys) {
  const Scenario d = LoadScenario(WriteScenario("ident_default.yaml", Model() + kArmPose));
  EXPECT_EQ(d.identification.settings.choice, IdentificationChoice::All());
  EXPECT_EQ(d.verification.verdict.estimator, BoundEstimator::kModel);
  EXPECT_EQ(d.identification.source, MeasurementSource::kRegistration);
  EXPECT_TRUE(d.identification.settings.estimate_noise);
  EXPECT_TRUE(d.identification.rules.expect_recovery);
  EXPECT_NEAR(d.identification.rules.max_unexplained_t, 0.05e-3, 1e-15);
  EXPECT_NEAR(d.identification.rules.max_unexplained_rot, 0.01 * kRadPerDeg, 1e-15);
  EXPECT_EQ(d.verification.head_range, Eigen::Vector2d::Zero());
  const Scenario s = LoadScenario(WriteScenario(
      "ident.yaml", Model() + kArmPose +
                        "verification:\n  head_range_deg: [20, 10]\n  payload_kg: [1, 4]\n"
                        "  payload_offset_m: [0, 0, 0.1]\n"
                        "  pose_design:\n    candidates: 250\n    sigma_mm: [0.1, 0.2, 0.3]\n"
                        "    sigma_deg: [0.04, 0.05, 0.06]\n"
                        "identification:\n  parameters: [docking, extrinsics, tcp]\n"
                        "  source: truth\n  method: fpfh\n  held_out_every: 4\n"
                        "  tolerance_offset_deg: 0.05\n  tolerance_stiffness_percent: 10\n"
                        "  noise: fixed\n  expect: unexplained\n  max_unexplained_mm: 0.1\n"
                        "  max_unexplained_deg: 0.02\n  outlier_sigmas: 12\n"));
  EXPECT_DOUBLE_EQ(s.identification.settings.outlier_sigmas, 12.0);
  EXPECT_DOUBLE_EQ(d.identification.settings.outlier_sigmas, 8.0);
  EXPECT_FALSE(s.identification.settings.estimate_noise);
  EXPECT_FALSE(s.identification.rules.expect_recovery);
  EXPECT_NEAR(s.identification.rules.max_unexplained_t, 0.1e-3, 1e-15);
  EXPECT_NEAR(s.identification.rules.max_unexplained_rot, 0.02 * kRadPerDeg, 1e-15);
  // Campaign poses do not depend on the identification block: its fingerprint leaves it out.
  const std::string ident = ::testing::TempDir() + "/ident.yaml";
  EXPECT_NE(ResolvedScenarioYaml(ident).find("max_unexplained_mm"), std::string::npos);
  EXPECT_EQ(ResolvedScenarioYaml(ident, true).find("identification"), std::string::npos);
  EXPECT_NE(ResolvedScenarioYaml(ident, true).find("head_range_deg"), std::string::npos);
  EXPECT_EQ(s.identification.settings.choice,
            (IdentificationChoice{ParameterGroup::kDocking, ParameterGroup::kExtrinsics,
                                  ParameterGroup::kTcp}));
  EXPECT_EQ(s.identification.source, MeasurementSource::kTruth);
  EXPECT_EQ(s.identification.method, RegistrationMethod::kFpfh);
  EXPECT_EQ(s.identification.held_out_every, 4);
  EXPECT_NEAR(s.identification.rules.tolerances.joint_angle, 0.05 * kRadPerDeg, 1e-15);
  EXPECT_DOUBLE_EQ(s.identification.rules.tolerances.stiffness_fraction, 0.1);
  EXPECT_NEAR(s.verification.head_range[1], 10 * kRadPerDeg, 1e-15);
  EXPECT_EQ(s.verification.payload, Eigen::Vector2d(1, 4));
  EXPECT_EQ(s.verification.payload_offset, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_EQ(d.verification.payload, Eigen::Vector2d::Zero());
  EXPECT_EQ(s.verification.design_candidates, 250);
  EXPECT_NEAR(s.verification.design_sigma_t[2], 0.3e-3, 1e-15);
  EXPECT_NEAR(s.verification.design_sigma_rot[0], 0.04 * kRadPerDeg, 1e-15);
  EXPECT_EQ(d.verification.design_candidates, 0);
  EXPECT_NEAR(d.verification.design_sigma_t[1], 0.12e-3, 1e-15);
  ExpectError("design.yaml",
              Model() + kArmPose + "verification:\n  pose_design:\n    candidates: -5\n",
              "verification.pose_design.candidates", "expected");
  ExpectError("design_sigma.yaml",
              Model() + kArmPose + "verification:\n  pose_design:\n    sigma_mm: [0.1, 0, 0.1]\n",
              "verification.pose_design.sigma_mm[1]", "expected");
  ExpectError("payload.yaml", Model() + kArmPose + "verification:\n  payload_kg: [4, 1]\n",
              "verification.payload_kg", "min <= max");
  ExpectError("ident_param.yaml", Model() + kArmPose + "identification:\n  parameters: [offsets]\n",
              "identification.parameters[0]", "expected one of joint_offsets, stiffness");
  ExpectError("ident_source.yaml", Model() + kArmPose + "identification:\n  source: camera\n",
              "identification.source", "expected one of registration, tracker, truth");
  ExpectError("ident_noise.yaml", Model() + kArmPose + "identification:\n  noise: guessed\n",
              "identification.noise", "expected estimated or fixed");
  ExpectError("ident_expect.yaml", Model() + kArmPose + "identification:\n  expect: nothing\n",
              "identification.expect", "expected recovery or unexplained");
  ExpectError("ident_outlier.yaml", Model() + kArmPose + "identification:\n  outlier_sigmas: 2\n",
              "identification.outlier_sigmas", "expected 0 (off) or at least 4");
  ExpectError("ident_unexpl.yaml",
              Model() + kArmPose + "identification:\n  max_unexplained_mm: 0\n",
              "identification.max_unexplained_mm", "expected");
}

}  // namespace
}  // namespace twinbench
