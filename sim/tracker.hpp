#pragma once
// A simulated IR marker tracker (Ch. 5, ART-like): rigid marker targets on the robot's head
// and hand with mounting transforms the calibration must not read, six room cameras of
// which some may be disabled, visibility by ray casts against the robot's own geometry,
// 6-DOF noise, and 100 Hz timestamps.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <array>
#include <random>
#include <vector>

#include "core/math/field_range.hpp"

namespace twinbench {

inline constexpr int kTrackerCameras = 6;

struct TrackerConfig {
  /// The thesis's lab had 4 of its 6 cameras working: c1, c2, c4 and c6 (Sec. 5.3).
  std::array<bool, kTrackerCameras> camera_enabled = {true, true, false, true, false, true};
  double translation_sigma = 0.2e-3;           ///< m, per axis (YAML: translation_sigma_mm)
  double rotation_sigma = 0.1 * M_PI / 180.0;  ///< rad, per axis (YAML: rotation_sigma_deg)
  double rate_hz = 100.0;
  int min_cameras = 2;  ///< a pose is reported when at least this many see the target
  int min_markers = 3;  ///< a camera sees a target when it sees this many markers
  /// A marker is visible up to this angle from the target's normal: retro-reflective
  /// spheres are seen from nearly the whole half-space above their mounting plate.
  double max_view_angle = 85.0 * M_PI / 180.0;
  /// The tracker's own base frame in the room, which is the world at the default robot
  /// placement (unknown to the bench).
  Eigen::Isometry3d T_world_tracker = Eigen::Isometry3d::Identity();
  /// Mounting of the targets (truth; YAML: tracker.head_target / tracker.hand_target).
  Eigen::Isometry3d T_head_target = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_tcp_target = Eigen::Isometry3d::Identity();

  /// The twin's default mounting: head target on top of the head, hand target on the back
  /// of the hand, tracker base offset and turned in the room.
  static TrackerConfig Default();

  /// The scenario keys (tracker.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    const FieldRange offset_mm = AbsAtMost(500);
    f.Bools("cameras_enabled", camera_enabled);
    f.Number("translation_sigma_mm", translation_sigma, Closed(0, 20), kFieldMetrePerMm);
    f.Number("rotation_sigma_deg", rotation_sigma, Closed(0, 10), kFieldRadPerDeg);
    f.Number("rate_hz", rate_hz, OpenClosed(0, 10000));
    f.Int("min_cameras", min_cameras, 1, kTrackerCameras);
    f.Pose("head_target", T_head_target, "xyz_mm", kFieldMetrePerMm,
           {offset_mm, offset_mm, offset_mm}, Closed(-180, 180), /*required=*/true);
    f.Pose("hand_target", T_tcp_target, "xyz_mm", kFieldMetrePerMm,
           {offset_mm, offset_mm, offset_mm}, Closed(-180, 180), /*required=*/true);
  }
};

enum class TrackerTarget { kHead, kHand };

struct TrackerMeasurement {
  double timestamp = 0.0;  ///< s, frame index / rate
  bool valid = false;      ///< false when fewer than min_cameras cameras see the target
  int cameras_seeing = 0;
  Eigen::Isometry3d T_tracker_target = Eigen::Isometry3d::Identity();  ///< noisy
};

class TrackerSim {
 public:
  /// `model` must be the twin's (bodies "head" and the tcp site's body). Throws
  /// std::invalid_argument on a bad configuration.
  TrackerSim(const mjModel* model, const TrackerConfig& config);

  /// Measures a target at the state in `data` (positions computed) for frame `frame`.
  TrackerMeasurement Measure(const mjData* data, TrackerTarget target, long frame,
                             std::mt19937& rng) const;

  /// The true pose of a target in the tracker frame (no noise, no occlusion).
  Eigen::Isometry3d TrueTargetPose(const mjData* data, TrackerTarget target) const;

  /// Moves the robot in the room (the thesis's robot positions, Table 5.3): the cameras and
  /// the tracker's frame stay in the room, the robot's world frame is placed at
  /// T_room_world. Identity (the default) is the room frame of the configuration.
  void SetRobotPlacement(const Eigen::Isometry3d& T_room_world);

  /// World positions of the six tracker cameras.
  const std::array<Eigen::Vector3d, kTrackerCameras>& camera_positions() const { return cameras_; }
  const TrackerConfig& config() const { return config_; }

 private:
  Eigen::Isometry3d TargetInWorld(const mjData* data, TrackerTarget target) const;
  int CamerasSeeing(const mjData* data, const Eigen::Isometry3d& T_world_target,
                    int exclude_body) const;

  const mjModel* model_;
  TrackerConfig config_;
  std::array<Eigen::Vector3d, kTrackerCameras> cameras_room_;
  std::array<Eigen::Vector3d, kTrackerCameras> cameras_;  ///< in the world, after placement
  Eigen::Isometry3d T_world_tracker_ = Eigen::Isometry3d::Identity();  ///< after placement
  std::vector<Eigen::Vector3d> markers_target_;  ///< marker centres in the target frame
  int head_body_ = -1, tcp_site_ = -1;
};

}  // namespace twinbench
