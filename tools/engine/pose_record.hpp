#pragma once
// What a campaign measured at one pose (one line of poses.jsonl): the commanded, FK and true
// TCPs with the true error tuple, each method's registration with its error tuple against
// FK and its own error against the truth, the robot's joint data and payload, the tracker's
// measurement, and the times. Serialised by tools/engine/schema.hpp.
//
// A record holds exactly what its log line holds, in the units its field names say (mm and
// deg for error tuples and joint angles, as a robot's logs have them; poses as matrices in
// m): a record read back is bit for bit the one written, so a resumed campaign evaluates the
// numbers a fresh one did. ToPoseError() and SampleOf() give the SI values.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "core/identification/kinematic_identification.hpp"
#include "core/math/pose.hpp"
#include "core/registration/pipeline.hpp"

namespace twinbench {

/// An error tuple dT = T_est^-1 T_fk (Eq. 5.46) as logged.
struct ErrorRecord {
  double e_t_mm = 0.0, e_theta_deg = 0.0;
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();       ///< of dT
  Eigen::Vector3d rotation_vector_deg = Eigen::Vector3d::Zero();  ///< of dT
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                ///< dT's rotation axis

  static ErrorRecord Of(const PoseError& e);
  /// In SI units: e_t (m), e_theta (rad), dT, axis.
  PoseError ToPoseError() const;
};

/// A method's registered TCP, when any frame registered.
struct RegisteredTcp {
  Eigen::Isometry3d T_sensor_tcp = Eigen::Isometry3d::Identity();  ///< frames averaged
  ErrorRecord error;               ///< dT = T_reg^-1 T_fk (Eq. 5.46): the estimated error tuple
  ErrorRecord registration_error;  ///< against the true TCP (only the twin knows it)
};

struct MethodRecord {
  RegistrationMethod method = RegistrationMethod::kFkIcp;
  bool converged = false;  ///< every frame's registration converged
  /// Mean fitness of the registered frames (m^2); -1 when none registered.
  double fitness = -1.0;
  int iterations = 0;  ///< summed over the frames
  int frames_registered = 0;
  std::optional<RegisteredTcp> registered;
  double ms = 0.0;  ///< wall time of all frames' registrations
};

/// What the robot reports at the pose, for the identification.
struct JointRecord {
  double torso_deg = 0.0;                              ///< commanded
  Eigen::Vector2d head_deg = Eigen::Vector2d::Zero();  ///< pan, tilt, commanded
  ArmVector commanded_deg = ArmVector::Zero();         ///< the controller's arm targets
  ArmVector motor_deg = ArmVector::Zero();             ///< measured motor angles delta
  ArmVector torque_nm = ArmVector::Zero();             ///< measured torques tau
  ArmVector true_link_deg = ArmVector::Zero();         ///< the twin's true link angles
  double payload_kg = 0.0;                             ///< held at the pose
};

/// The IR tracker's TCP error at the pose (Sec. 5.3, Eq. 5.45-5.46, head joint frame).
struct TrackerTcpRecord {
  ErrorRecord error;                  ///< TCP_art^-1 TCP_fk
  ErrorRecord vs_truth;               ///< TCP_art against the true TCP
  ErrorRecord true_error_head_frame;  ///< TCP_true^-1 TCP_fk in the head joint frame
  /// The tracker's TCP in the nominal sensor frame (it cannot see the camera's extrinsic
  /// error).
  Eigen::Isometry3d T_sensor_tcp = Eigen::Isometry3d::Identity();
};

struct TrackerRecord {
  bool seen = false;  ///< both targets seen in every frame
  int head_cameras = 0, hand_cameras = 0;
  std::optional<TrackerTcpRecord> measurement;  ///< when seen
};

struct PoseRecord {
  int pose = 0;  ///< the campaign's pose index
  /// The twin's truth is in the record: T_sensor_tcp_true, true_error, the joints' true link
  /// angles, each method's registration_error, the tracker's vs_truth and
  /// true_error_head_frame. A replayed recording without truth.json (a real robot's) has
  /// none, and its JSON none of those keys.
  bool truth = true;
  /// The design's candidate the pose is (verification.pose_design); none: a random pose.
  std::optional<int> design_candidate;
  Eigen::Isometry3d T_sensor_tcp_commanded = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_sensor_tcp_fk = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_sensor_tcp_true = Eigen::Isometry3d::Identity();
  ErrorRecord true_error;             ///< TCP_true^-1 TCP_fk, each in its own sensor frame
  int hand_points = 0;                ///< the first frame's hand cloud
  int frames = 1;                     ///< stereo frames registered and averaged
  std::vector<MethodRecord> methods;  ///< look one up with Method()
  JointRecord joints;
  std::optional<TrackerRecord> tracker;  ///< when the campaign used the tracker
  double perception_ms = 0.0, pose_ms = 0.0;

  /// The record of `method`; nullptr when the pose has none.
  const MethodRecord* Method(RegistrationMethod method) const;
};

/// The identification sample (SI) of a pose's joint data with the TCP measurement `T`.
IdentificationSample SampleOf(const PoseRecord& pose, const Eigen::Isometry3d& T);

}  // namespace twinbench
