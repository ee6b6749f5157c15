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

#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_kinematics.hpp"
#include "core/perception/hand_cloud.hpp"
#include "core/registration/pipeline.hpp"
#include "sim/tracker.hpp"

namespace twinbench {

/// Any problem with a scenario file. The message names the file, the key path
/// (e.g. "errors.joint_offsets_deg[3]") and the problem.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Background { kNone, kSemiCluttered, kCluttered };

struct EnvironmentConfig {
  Background background = Background::kSemiCluttered;
  double torso_yaw = 0.0;     ///< rad (YAML: torso_yaw_deg)
  double exposure_ms = 30.0;  ///< camera exposure (ms); image gain = exposure_ms / 30
  double light_scale = 1.0;   ///< multiplies every light's diffuse and specular colour
  bool shadows = true;
};

struct CameraNoiseConfig {
  double read_sigma = 1.0;  ///< read noise, standard deviation in 8-bit grey levels
  double shot_gain = 0.05;  ///< shot-noise variance per grey level of signal (levels)
};

struct SensorNoiseConfig {
  double motor_angle_sigma = 0.0;  ///< rad (YAML: motor_angle_sigma_deg)
  double torque_sigma = 0.0;       ///< Nm
};

/// A verification campaign's defaults (YAML: verification.*): its poses, methods, the
/// volume random poses are drawn from (Eq. 6.10-6.16) and the verdict's tolerances. The
/// campaign's command-line options override them.
struct VerificationConfig {
  int poses = 30;
  std::vector<std::string> methods{"fk-icp"};  ///< names as MethodName gives them
  std::string target = "model";                ///< "model" or "design"
  double z_min = 0.38, z_max = 0.52;           ///< m, along the line of sight
  double hand_margin = 0.08;                   ///< m, the field of view shrunk by the hand
  double angle_min = -20.0 * M_PI / 180.0;     ///< rad, about the TCP z: the model's views
  double angle_max = 80.0 * M_PI / 180.0;
  double tolerance_t = 1e-3;                    ///< m, estimated vs true bound
  double tolerance_theta = 0.2 * M_PI / 180.0;  ///< rad
  double min_success_percent = 90.0;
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
  /// Which bounds the verdict judges: "model" (the identification's error model fitted to
  /// the kept poses, its tuples at every pose) or "max" (Eq. 7.1 on the measured tuples,
  /// the thesis). Both are reported.
  std::string bound_estimator = "model";
  /// Pose design for `recover` (core/identification/pose_design.hpp): > 0 draws this many
  /// candidate poses and takes the poses the identification fits (all but the held-out
  /// ones, identification.held_out_every) from them, chosen for the identification's
  /// parameters and tolerances; the held-out poses stay random. 0: every pose random.
  int design_candidates = 0;
  /// The registration's noise the design assumes, per axis in the TCP frame (m, rad): the
  /// recover scenarios' estimated noise.
  Eigen::Vector3d design_sigma_t = Eigen::Vector3d(0.02e-3, 0.12e-3, 0.16e-3);
  Eigen::Vector3d design_sigma_rot = Eigen::Vector3d(0.09, 0.03, 0.04) * M_PI / 180.0;
};

/// What `twinbench recover` identifies from a campaign and how it judges the result.
struct IdentificationConfig {
  bool joint_offsets = true, stiffness = true, docking = true, extrinsics = true,
       link_lengths = true, tcp = true;
  std::string source = "registration";  ///< registration, tracker or truth: the verdict's
  std::string method;                   ///< registration method; empty: the first one
  int held_out_every = 3;               ///< every k-th kept pose is held out (0: none)
  double sigma_t = 0.3e-3;              ///< m, residual scaling per axis
  double sigma_rot = 0.1 * M_PI / 180.0;
  /// "estimated": the residual covariance is estimated from the fit and the fit redone
  /// whitened by it (the sigmas only start it); "fixed": the sigmas weight the fit.
  std::string noise = "estimated";
  /// Registered poses whose whitened residual exceeds this many sigmas are dropped as gross
  /// outliers and reported (0: none dropped).
  double outlier_sigmas = 8.0;
  double tolerance_offset = 0.02 * M_PI / 180.0;  ///< rad
  double tolerance_stiffness = 0.05;              ///< fraction of the true stiffness
  double tolerance_t = 0.5e-3;                    ///< m: docking, extrinsics, link lengths
  double tolerance_rot = 0.05 * M_PI / 180.0;     ///< rad: docking, extrinsics
  double max_held_out_error = 1e-3;               ///< m: mean |e_t| on held-out poses after
  /// Model adequacy: the chosen parameters fitted to the true TCPs may leave at most this
  /// RMS residual, else the errors hold what the model cannot express.
  double max_unexplained_t = 0.05e-3;                ///< m
  double max_unexplained_rot = 0.01 * M_PI / 180.0;  ///< rad
  /// "recovery": the injected errors are the chosen parameters' (judge the estimates);
  /// "unexplained": they are not (e.g. lateral compliance), the bench must say so.
  std::string expect = "recovery";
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
  VerificationConfig verification;      ///< YAML: verification.*
  IdentificationConfig identification;  ///< YAML: identification.*
  /// The simulated IR tracker (YAML: tracker.*); defaults in TrackerConfig::Default().
  TrackerConfig tracker = TrackerConfig::Default();
};

/// The scenario file as LoadScenario reads it (its `extends:` chain overlaid), as YAML text;
/// optionally without its `identification` block (which no campaign pose depends on).
std::string ResolvedScenarioYaml(const std::string& path, bool without_identification = false);

/// Parses and validates a scenario file. Throws ScenarioError naming the file, key path and
/// problem on: unreadable or malformed YAML, unknown key, wrong type, wrong list length,
/// out-of-range value, missing required key, or a referenced file that does not exist.
Scenario LoadScenario(const std::string& path);

const char* BackgroundName(Background b);

}  // namespace twinbench
