#pragma once
// Calibrating the twin's tracker targets to their joints (Sec. 5.2.4) and identifying TCP
// errors with the tracker (Sec. 5.3), run on the twin.
//
// Hand: the TCP is turned about its own z and x axes through an N x M grid of commanded
// poses (arm IK on the nominal model, position fixed), the tracker records the hand
// target, and Alg. 6 gives T_haT^tcp. The twin holds each pose with its true, flexible
// kinematics, so the circles are not perfect: this is the "internal error of the
// kinematic chain" behind Table 5.1. Head: pan and tilt through an N x M grid; the joint
// frame J has z along the pan axis and y along the tilt axis (the head frame h of Table
// 4.2 is J turned by Rx(-90 deg): T_h_J = Rx(+90 deg)).
//
// Error identification (Eq. 5.45-5.46): TCP_art = (T_art^heT T_heT^J)^-1 (T_art^haT
// T_haT^tcp) against TCP_fk = T_J_tcp by FK, dT = TCP_art^-1 TCP_fk; beside it the twin's
// true error for the same pose.

#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/calibration/frame_estimation.hpp"
#include "core/kinematics/robot_kinematics.hpp"
#include "core/math/pose.hpp"
#include "sim/tracker.hpp"
#include "sim/twin.hpp"

namespace twinbench {

/// T_h_J: the head frame h (Table 4.2) to the head's joint frame J of the calibration.
Eigen::Isometry3d HeadFrameToJointFrame();

struct TargetCalibrationSettings {
  int z_count = 5;      ///< N: circles, hand about x / head tilt, one per outer angle
  int inner_count = 5;  ///< M
  /// Hand: total sweep of the TCP's z (outer) and x (inner) angles, centred on the
  /// reference (rad). The thesis: 180 deg and 125 deg.
  double hand_z_range = M_PI;
  double hand_x_range = 125.0 * M_PI / 180.0;
  /// Head: pan sweep centred on 0 and the tilt angles' interval (rad), within the limits.
  double head_pan_range = 120.0 * M_PI / 180.0;
  double head_tilt_min = -20.0 * M_PI / 180.0;
  double head_tilt_max = 40.0 * M_PI / 180.0;
  int frames_per_pose = 10;  ///< tracker frames averaged per pose (0.1 s at 100 Hz)
  FrameEstimationSettings frame;
};

/// Why a target calibration failed.
enum class CalibrationFailure { kNone, kUnreachable, kNotSeen, kFit };

struct TargetCalibration {
  bool ok = false;
  std::string failure;  ///< why not ok: an unreachable grid pose or an unseen target
  CalibrationFailure failure_kind = CalibrationFailure::kNone;
  SphereJointGrid grid;
  FrameEstimationResult frame;
  Eigen::Isometry3d T_target_joint_true = Eigen::Isometry3d::Identity();
  /// Estimated vs true mounting: dT = T_est^-1 T_true (T = T_target_joint).
  PoseError error;
  int ik_failures = 0;
};

/// A reference configuration for the hand grid, as one would pose the arm for the tracker:
/// the TCP about 0.5 m in front of the torso at shoulder height (plus up to `jitter_m` per
/// axis), its x axis (the back of the hand, where the target sits) toward the mean of the
/// working tracker cameras, z (the fingers) up, then turned by up to `jitter_rad` about each
/// axis; nullopt when the IK finds no solution. Torso and head from `base`.
std::optional<RobotConfiguration> HandCalibrationReference(const RobotKinematics& nominal,
                                                           const TrackerSim& tracker,
                                                           const RobotConfiguration& base,
                                                           double jitter_m, double jitter_rad,
                                                           std::mt19937& rng);

/// The hand grid about the TCP pose of `reference` (torso, head and arm angles). The twin's
/// MuJoCo state is left at the last pose held. Never throws for an unreachable pose or an
/// unseen target: ok is false and failure says which grid point.
TargetCalibration CalibrateHandTarget(Twin& twin, const TrackerSim& tracker,
                                      const RobotConfiguration& reference,
                                      const TargetCalibrationSettings& settings, std::mt19937& rng,
                                      long* frame_counter);

/// A random pose near `base`: its TCP target T_sensor_tcp0 (nominal sensor frame) moved by
/// up to dx per axis (m) and turned by up to drot about each axis (rad), solved by IK on the
/// nominal model from base.arm; nullopt when unreachable. Torso and head from `base`.
std::optional<RobotConfiguration> RandomConfigurationNear(const RobotKinematics& nominal,
                                                          const RobotConfiguration& base,
                                                          const Eigen::Isometry3d& T_sensor_tcp0,
                                                          double dx, double drot,
                                                          std::mt19937& rng);

/// The arm hanging down beside the torso (TCP ~0.35 m above the floor), out of the way of
/// the tracker's view of the head: the arm pose for the head calibration.
ArmVector ParkedArm();

/// The head grid at the torso yaw and arm angles of `reference` (its head angles unused).
TargetCalibration CalibrateHeadTarget(Twin& twin, const TrackerSim& tracker,
                                      const RobotConfiguration& reference,
                                      const TargetCalibrationSettings& settings, std::mt19937& rng,
                                      long* frame_counter);

/// One tracker-based error identification (Eq. 5.45-5.46) at a held pose.
/// The tracker's measurement of both targets at a held pose, each the mean of its frames.
struct TrackerTargets {
  bool ok = false;                         ///< both targets seen in every frame averaged
  int head_cameras = 0, hand_cameras = 0;  ///< cameras seeing each target, first frame
  Eigen::Isometry3d T_art_headtarget = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_art_handtarget = Eigen::Isometry3d::Identity();
};

struct TrackerErrorSample {
  bool ok = false;          ///< both targets seen in every frame averaged
  PoseError tracker_error;  ///< TCP_art^-1 TCP_fk
  /// With the truth (the twin): TCP_true^-1 TCP_fk, and TCP_art against TCP_true (how far
  /// the tracker's TCP is from the truth).
  bool has_truth = false;
  PoseError true_error;
  PoseError tracker_vs_truth;
  Eigen::Isometry3d T_J_tcp_tracker = Eigen::Isometry3d::Identity();  ///< TCP_art (Eq. 5.45)
  int head_cameras = 0, hand_cameras = 0;  ///< cameras seeing each target, first frame
  /// What it was computed from: the targets, the robot's measurements at the tracker's hold
  /// (its own sensor noise), the true TCP in the head joint frame (the twin).
  TrackerTargets targets;
  HeldPose held;
  std::optional<Eigen::Isometry3d> T_J_tcp_true;
};

/// Eq. 5.45-5.46 from measured targets: TCP_art from the targets and the calibration's
/// estimates T_headtarget_J and T_handtarget_tcp, TCP_fk from the nominal model at the
/// robot's own estimate of its joints, and against the truth when it is given. The live
/// tracker (IdentifyTcpError) and a recorded one (a dataset's tracker.json) both come here.
TrackerErrorSample TcpErrorFromTargets(const TrackerTargets& targets,
                                       const Eigen::Isometry3d& T_headtarget_J,
                                       const Eigen::Isometry3d& T_handtarget_tcp,
                                       const RobotKinematics& nominal,
                                       const RobotConfiguration& nominal_estimate,
                                       const std::optional<Eigen::Isometry3d>& T_J_tcp_true);

/// Holds `commanded` and measures both targets, `frames_per_pose` frames each: the sample's
/// targets, held pose and true TCP, before any calibration (TcpErrorOfMeasured completes it).
TrackerErrorSample MeasureTrackerAtPose(Twin& twin, const TrackerSim& tracker,
                                        const RobotConfiguration& commanded, int frames_per_pose,
                                        std::mt19937& rng, long* frame_counter);

/// A sample of MeasureTrackerAtPose completed with the calibration's estimates (Eq.
/// 5.45-5.46, TcpErrorFromTargets at the robot's own estimate of its joints).
TrackerErrorSample TcpErrorOfMeasured(const TrackerErrorSample& measured,
                                      const Eigen::Isometry3d& T_headtarget_J,
                                      const Eigen::Isometry3d& T_handtarget_tcp,
                                      const RobotKinematics& nominal);

/// Holds `commanded`, measures both targets (settings.frames_per_pose frames each) and
/// compares with FK. T_headtarget_J and T_handtarget_tcp are the calibration's estimates.
/// The two calls above in turn.
TrackerErrorSample IdentifyTcpError(Twin& twin, const TrackerSim& tracker,
                                    const RobotConfiguration& commanded,
                                    const Eigen::Isometry3d& T_headtarget_J,
                                    const Eigen::Isometry3d& T_handtarget_tcp, int frames_per_pose,
                                    std::mt19937& rng, long* frame_counter);

}  // namespace twinbench
