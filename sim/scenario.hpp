#pragma once
// A scenario: everything one run of the bench needs, parsed from YAML in one place
// (sim/scenario.cpp) into plain structs. The schema, with units and defaults, is
// documented in scenarios/README.md. Angles are in degrees and small lengths in mm in the
// YAML (the key names say so); these structs hold SI units (rad, m) only.

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/calibration/frame_estimation.hpp"
#include "core/identification/kinematic_identification.hpp"
#include "core/identification/recovery_verdict.hpp"
#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_kinematics.hpp"
#include "core/math/field_range.hpp"
#include "core/perception/hand_cloud.hpp"
#include "core/registration/pipeline.hpp"
#include "core/verification/method_verdict.hpp"
#include "sim/tracker.hpp"
#include "sim/yaml_reader.hpp"

namespace twinbench {

/// Any problem with a scenario file (sim/yaml_reader.hpp): the message names the file, the
/// key path (e.g. "errors.joint_offsets_deg[3]") and the problem.
using ScenarioError = YamlError;

enum class Background { kNone, kSemiCluttered, kCluttered };
inline constexpr Background kBackgrounds[] = {Background::kNone, Background::kSemiCluttered,
                                              Background::kCluttered};
/// none, semi-cluttered, cluttered (as in scenarios).
const char* BackgroundName(Background b);

struct EnvironmentConfig {
  Background background = Background::kSemiCluttered;
  double torso_yaw = 0.0;     ///< rad (YAML: torso_yaw_deg)
  double exposure_ms = 30.0;  ///< camera exposure (ms); image gain = exposure_ms / 30
  double light_scale = 1.0;   ///< multiplies every light's diffuse and specular colour
  bool shadows = true;

  /// The scenario keys (environment.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Name("background", background, kBackgrounds, &BackgroundName);
    f.Number("torso_yaw_deg", torso_yaw, Closed(-180, 180), kFieldRadPerDeg);
    f.Number("exposure_ms", exposure_ms, OpenClosed(0, 200));
    f.Number("light_scale", light_scale, Closed(0, 5));
    f.Bool("shadows", shadows);
  }
};

struct CameraNoiseConfig {
  double read_sigma = 1.0;  ///< read noise, standard deviation in 8-bit grey levels
  double shot_gain = 0.05;  ///< shot-noise variance per grey level of signal (levels)

  /// The scenario keys (camera_noise.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Number("read_sigma", read_sigma, Closed(0, 50));
    f.Number("shot_gain", shot_gain, Closed(0, 5));
  }
};

struct SensorNoiseConfig {
  double motor_angle_sigma = 0.0;  ///< rad (YAML: motor_angle_sigma_deg)
  double torque_sigma = 0.0;       ///< Nm

  /// The scenario keys (sensor_noise.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Number("motor_angle_sigma_deg", motor_angle_sigma, Closed(0, 1), kFieldRadPerDeg);
    f.Number("torque_sigma_nm", torque_sigma, Closed(0, 50));
  }
};

/// A verification campaign's defaults (YAML: verification.*): its poses, methods, the
/// volume random poses are drawn from (Eq. 6.10-6.16) and the verdict's tolerances. The
/// campaign's command-line options override them.
/// What a campaign registers the hand's cloud to.
enum class RegistrationTarget {
  kModel,   ///< the hand model built from views (Ch. 4, the thesis's)
  kDesign,  ///< the hand's design geometry build-model writes beside it
};
inline constexpr RegistrationTarget kRegistrationTargets[] = {RegistrationTarget::kModel,
                                                              RegistrationTarget::kDesign};
/// model, design (as in scenarios and on the command line).
const char* RegistrationTargetName(RegistrationTarget t);
/// model, max (as in scenarios and on the command line).
const char* BoundEstimatorName(BoundEstimator e);
inline constexpr BoundEstimator kBoundEstimators[] = {BoundEstimator::kModel, BoundEstimator::kMax};

struct VerificationConfig {
  int poses = 30;
  std::vector<RegistrationMethod> methods{RegistrationMethod::kFkIcp};
  RegistrationTarget target = RegistrationTarget::kModel;
  double z_min = 0.38, z_max = 0.52;        ///< m, along the line of sight
  double hand_margin = 0.08;                ///< m, the field of view shrunk by the hand
  double angle_min = -20.0 * M_PI / 180.0;  ///< rad, about the TCP z: the model's views
  double angle_max = 80.0 * M_PI / 180.0;
  /// The verdict (YAML: tolerance_mm 1, tolerance_deg 0.2, min_success_percent 90,
  /// bound_estimator: "model" (the identification's error model fitted to the kept poses,
  /// its tuples at every pose) or "max" (Eq. 7.1 on the measured tuples, the thesis).
  /// Both bounds are reported.
  VerdictTolerances verdict;
  /// Poses whose hand cloud has under this fraction of the median point count are rejected
  /// beside the fitness rejection (KeepByPointCount); 0: off (the thesis).
  double min_points_fraction = 0.25;
  /// The tracker's error tuple beside the registration's (Sec. 5.3): the targets are
  /// calibrated once per campaign at this many hand reference configurations.
  bool tracker = true;
  int tracker_hand_configurations = 3;
  /// The scenario whose hand model is registered to (its build-model folder, built when
  /// missing); empty: this one's. The thesis built one model for all its environments.
  std::string model_from;
  /// Half-ranges (rad) of random head pan and tilt about poses[0]'s, per pose; 0: the
  /// head stays (the thesis). A moving head separates docking from camera extrinsics.
  Eigen::Vector2d head_range = Eigen::Vector2d::Zero();
  /// Payload held in the hand per pose, drawn uniformly in [min, max] kg (a point mass at
  /// the TCP, not rendered); [0, 0]: none (the thesis). Varied loads make stiffness show.
  Eigen::Vector2d payload = Eigen::Vector2d::Zero();
  /// Where the payload's mass sits, in the TCP frame (m).
  Eigen::Vector3d payload_offset = Eigen::Vector3d::Zero();
  /// Stereo frames per pose (camera noise drawn anew), each registered, the registered
  /// TCPs averaged; 1: the thesis.
  int frames_per_pose = 1;
  /// Pose design for `recover` (core/identification/pose_design.hpp): > 0 draws this many
  /// candidate poses and takes the poses the identification fits (all but the held-out
  /// ones, identification.held_out_every) from them, chosen for the identification's
  /// parameters and tolerances; the held-out poses stay random. 0: every pose random.
  int design_candidates = 0;
  /// The registration's noise the design assumes, per axis in the TCP frame (m, rad): the
  /// recover scenarios' estimated noise.
  Eigen::Vector3d design_sigma_t = Eigen::Vector3d(0.02e-3, 0.12e-3, 0.16e-3);
  Eigen::Vector3d design_sigma_rot = Eigen::Vector3d(0.09, 0.03, 0.04) * M_PI / 180.0;

  /// The scenario keys (verification.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Scenario("model_from", model_from);
    f.Int("poses", poses, 1, 100000);
    f.Names("methods", methods, AllMethods(), &MethodName, "method");
    f.Name("target", target, kRegistrationTargets, &RegistrationTargetName);
    f.Interval("depth_range_m", z_min, z_max, Closed(0.1, 2.0), 1.0, /*strict=*/true);
    f.Number("hand_margin_m", hand_margin, Closed(0, 0.5));
    f.Interval("tcp_z_angle_range_deg", angle_min, angle_max, Closed(-360, 360), kFieldRadPerDeg,
               /*strict=*/false);
    f.Number("tolerance_mm", verdict.bound_t, OpenClosed(0, 100), kFieldMetrePerMm);
    f.Number("tolerance_deg", verdict.bound_theta, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Number("min_success_percent", verdict.min_success_percent, Closed(0, 100));
    f.Number("min_points_fraction", min_points_fraction, Closed(0, 1));
    f.Int("frames_per_pose", frames_per_pose, 1, 100);
    f.Name("bound_estimator", verdict.estimator, kBoundEstimators, &BoundEstimatorName);
    f.Numbers("head_range_deg", head_range, Closed(0, 90), kFieldRadPerDeg);
    f.Interval("payload_kg", payload[0], payload[1], Closed(0, 50), 1.0, /*strict=*/false);
    f.Numbers("payload_offset_m", payload_offset, Closed(-1, 1));
    f.Map("pose_design", [this](auto& g) {
      g.Int("candidates", design_candidates, 0, 100000);
      g.Numbers("sigma_mm", design_sigma_t, OpenClosed(0, 100), kFieldMetrePerMm);
      g.Numbers("sigma_deg", design_sigma_rot, OpenClosed(0, 90), kFieldRadPerDeg);
    });
    f.Bool("tracker", tracker);
    f.Int("tracker_hand_configurations", tracker_hand_configurations, 1, 20);
  }
};

/// Where the TCP measurements `twinbench recover` identifies from come from.
enum class MeasurementSource { kRegistration, kTracker, kTruth };
/// registration, tracker, truth (as in scenarios).
const char* MeasurementSourceName(MeasurementSource s);
inline constexpr MeasurementSource kMeasurementSources[] = {
    MeasurementSource::kRegistration, MeasurementSource::kTracker, MeasurementSource::kTruth};

/// What `twinbench recover` identifies from a campaign and how it judges the result.
struct IdentificationConfig {
  /// The identification (YAML: parameters, sigma_mm, sigma_deg, noise, outlier_sigmas):
  /// every group, sigmas 0.3 mm / 0.1 deg per axis that only start an estimated noise
  /// (noise: estimated; "fixed": the sigmas weight the fit), gross outliers beyond 8 sigmas
  /// dropped (0: none).
  IdentificationSettings settings = [] {
    IdentificationSettings s;
    s.choice = IdentificationChoice::All();
    s.sigma_t = 0.3e-3;
    s.sigma_rot = 0.1 * M_PI / 180.0;
    s.estimate_noise = true;
    s.outlier_sigmas = 8.0;
    return s;
  }();
  /// The verdict (YAML: tolerance_offset_deg 0.02, tolerance_stiffness_percent 5,
  /// tolerance_mm 0.5 for docking, extrinsics and link lengths, tolerance_deg 0.05,
  /// max_held_out_error_mm 1, tracker_allowance_mm 0.5, max_unexplained_mm 0.05,
  /// max_unexplained_deg 0.01, expect: recovery or unexplained).
  RecoveryRules rules;
  MeasurementSource source = MeasurementSource::kRegistration;  ///< the verdict's
  /// The registration method; none: the campaign's first one by name.
  std::optional<RegistrationMethod> method;
  int held_out_every = 3;  ///< every k-th pose by index is held out (0: none)

  /// Whether `recover` holds campaign pose `pose` out of the fit (held_out_every).
  bool HeldOut(int pose) const {
    return held_out_every > 0 && pose % held_out_every == held_out_every - 1;
  }

  /// The scenario keys (identification.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    std::vector<ParameterGroup> groups;
    if (f.Names("parameters", groups, AllParameterGroups(), &ParameterGroupName,
                "parameter group")) {
      settings.choice = IdentificationChoice::None();
      for (ParameterGroup g : groups) settings.choice.Set(g, true);
    }
    f.Name("source", source, kMeasurementSources, &MeasurementSourceName);
    RegistrationMethod m = RegistrationMethod::kFkIcp;
    if (f.Name("method", m, AllMethods(), &MethodName)) method = m;
    f.Int("held_out_every", held_out_every, 0, 1000);
    f.Number("sigma_mm", settings.sigma_t, OpenClosed(0, 100), kFieldMetrePerMm);
    f.Number("sigma_deg", settings.sigma_rot, OpenClosed(0, 90), kFieldRadPerDeg);
    if (f.Number("outlier_sigmas", settings.outlier_sigmas, Closed(0, 1000))) {
      f.CheckKey("outlier_sigmas", settings.outlier_sigmas == 0.0 || settings.outlier_sigmas >= 4.0,
                 "expected 0 (off) or at least 4 (sigmas of a 6-D residual)");
    }
    f.Flag("noise", settings.estimate_noise, "estimated", "fixed");
    ParameterTolerances& tol = rules.tolerances;
    f.Number("tolerance_offset_deg", tol.joint_angle, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Number("tolerance_stiffness_percent", tol.stiffness_fraction, OpenClosed(0, 1000), 0.01);
    f.Number("tolerance_mm", tol.translation, OpenClosed(0, 100), kFieldMetrePerMm);
    f.Number("tolerance_deg", tol.rotation, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Number("max_held_out_error_mm", rules.max_held_out_error, OpenClosed(0, 1000),
             kFieldMetrePerMm);
    f.Number("tracker_allowance_mm", rules.tracker_allowance, Closed(0, 100), kFieldMetrePerMm);
    f.Number("max_unexplained_mm", rules.max_unexplained_t, OpenClosed(0, 100), kFieldMetrePerMm);
    f.Number("max_unexplained_deg", rules.max_unexplained_rot, OpenClosed(0, 90), kFieldRadPerDeg);
    f.Flag("expect", rules.expect_recovery, "recovery", "unexplained");
  }
};

/// One commanded pose: either arm joint angles, or a TCP pose solved by IK on the nominal
/// model. The head is always given by angles.
struct PoseConfig {
  Eigen::Vector2d head = Eigen::Vector2d::Zero();  ///< pan, tilt (rad; YAML: head_deg)
  std::optional<ArmVector> arm;                    ///< link angles (rad; YAML: arm_deg)
  /// TCP target in the nominal sensor frame (YAML: tcp_in_sensor: {xyz_m, rpy_deg}).
  std::optional<Eigen::Isometry3d> T_sensor_tcp;
  /// Preferred null-space configuration for the IK (rad; YAML: ik_preferred_deg);
  /// absent = drawn from the scenario's seed.
  std::optional<ArmVector> ik_preferred;
};

struct Scenario {
  std::string path;       ///< the scenario file itself
  std::string mjcf_path;  ///< resolved relative to the scenario file (YAML: model.mjcf)
  std::string urdf_path;  ///< (YAML: model.urdf)
  unsigned seed = 1;
  EnvironmentConfig environment;
  CameraNoiseConfig camera_noise;
  SensorNoiseConfig sensor_noise;
  KinematicErrors errors;         ///< YAML: errors.{joint_offsets_deg, link_d_errors_mm, ...}
  JointStiffness stiffness;       ///< YAML: errors.{stiffness_nominal, stiffness_true, ...}
  std::vector<PoseConfig> poses;  ///< at least one
  /// The perception chain, stereo to the hand's points (YAML: perception.*); the defaults
  /// are the thesis's where it gives them.
  HandCloudSettings perception;
  /// Every registration parameter (YAML: registration.{fine, sift, fpfh, shot, cshot});
  /// the defaults are the thesis's.
  RegistrationPipelineSettings registration;
  /// The tracker target calibration's estimators (YAML: calibration.*, Sec. 5.2): the
  /// campaign's own calibration and calibrate-target's.
  FrameEstimationSettings calibration;
  VerificationConfig verification;      ///< YAML: verification.*
  IdentificationConfig identification;  ///< YAML: identification.*
  /// The simulated IR tracker (YAML: tracker.*); defaults in TrackerConfig::Default().
  TrackerConfig tracker = TrackerConfig::Default();

  /// The blocks below the top level, each filled by its struct's own field list (the
  /// top-level seed, model and poses are read by LoadScenario).
  template <class Fields>
  void VisitBlocks(Fields& f) {
    f.Map("environment", environment);
    f.Map("camera_noise", camera_noise);
    f.Map("sensor_noise", sensor_noise);
    f.Map("errors", [this](auto& g) {
      errors.VisitFields(g);
      stiffness.VisitFields(g);
    });
    f.Map("perception", perception);
    f.Map("registration", registration);
    f.Map("calibration", calibration);
    f.Map("tracker", tracker);
    f.Map("verification", verification);
    f.Map("identification", identification);
  }
};

/// The scenario file as LoadScenario reads it (its `extends:` chain overlaid), as YAML text;
/// optionally without its `identification` block (which no campaign pose depends on).
std::string ResolvedScenarioYaml(const std::string& path, bool without_identification = false);

/// The settings of the verbs on a user's own files (register, stereo, calibrate-target): a
/// YAML file's `registration:`, `perception:` and `calibration:` blocks, with the scenario's
/// keys and defaults. A
/// scenario file is one too (read whole and checked; its other blocks unused); any other
/// file may hold only those blocks. Throws ScenarioError naming the file and key.
struct CoreSettings {
  RegistrationPipelineSettings registration;
  HandCloudSettings perception;
  FrameEstimationSettings calibration;
};
CoreSettings LoadCoreSettings(const std::string& path);

/// Parses and validates a scenario file. Throws ScenarioError naming the file, key path and
/// problem on: unreadable or malformed YAML, unknown key, wrong type, wrong list length,
/// out-of-range value, missing required key, or a referenced file that does not exist.
Scenario LoadScenario(const std::string& path);

}  // namespace twinbench
