#pragma once
// Recorded datasets (README "Datasets"): what a robot's campaign acquires, on disk, so that
// the same pipeline runs on the twin live and on a recording (the twin's own, written by
// `twinbench record`, or a real robot's). A folder holds dataset.yaml (cameras, robot, hand
// model, tracker calibration) and samples/pose_NNNNN/ with left.png, right.png (more
// frames: left_1.png, right_1.png, ...), joints.json, optionally tracker.json and, for the
// twin only, truth.json. Angles in rad, lengths in m, torques in Nm; poses as row-major
// 4x4 matrices written to 17 significant digits, so that a recording replays bit for bit.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/kinematics/robot_kinematics.hpp"
#include "core/perception/camera.hpp"
#include "core/perception/rectification.hpp"
#include "tools/engine/campaign_engine.hpp"

namespace twinbench {

/// A dataset that cannot be read: the message names the dataset, the sample, the file and
/// the problem. Exit code 2.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DatasetCamera {
  PinholeCamera intrinsics;
  /// none, plumb_bob (k1 k2 p1 p2 k3) or rational (k1 k2 p1 p2 k3 k4 k5 k6): OpenCV's.
  std::string distortion_model = "none";
  std::vector<double> distortion;
};

struct DatasetInfo {
  std::filesystem::path dir;
  std::string source;    ///< what wrote it
  std::string scenario;  ///< the scenario it was recorded from ("" for a real robot)
  DatasetCamera left, right;
  Eigen::Isometry3d T_left_right =
      Eigen::Isometry3d::Identity();  ///< the right camera in the left's frame
  /// The images are undistorted and rectified (a pinhole pair, the right camera along the
  /// left's x): the twin's. Else the pipeline rectifies them first.
  bool rectified = true;
  std::string urdf;  ///< resolved against the dataset folder
  std::string camera_link = "sensor", tcp_link = "tcp";
  /// The robot's joints by role: the torso yaw, head pan and tilt, the 7 arm joints.
  std::string torso_joint = "torso_yaw";
  std::vector<std::string> head_joints = {"head_pan", "head_tilt"};
  std::vector<std::string> arm_joints = {"arm1", "arm2", "arm3", "arm4", "arm5", "arm6", "arm7"};
  /// The robot's own flexible-joint model (Eq. 4.6: theta = delta + tau / K_nom).
  ArmVector stiffness_nominal = ArmVector::Constant(1e4);
  std::string hand_model;  ///< the hand model or design geometry the recording used ("" none)
  int frames_per_sample = 1;
  /// The tracker targets' calibration (Sec. 5.2.4): T_headtarget_J, T_handtarget_tcp.
  std::optional<std::pair<Eigen::Isometry3d, Eigen::Isometry3d>> tracker_calibration;
  /// The samples by pose index (from the folder names), in order.
  std::vector<int> poses;
};

/// The dataset a recording of the twin's campaign is: its rectified pinhole rig (the right
/// camera along the left's x by the baseline), the scenario's URDF and nominal stiffness,
/// the campaign's hand model, frames per pose and tracker calibration. Not written.
DatasetInfo TwinDatasetInfo(const CampaignContext& context, const std::filesystem::path& dir,
                            const std::string& source);

/// Reads dataset.yaml and lists the samples. Throws DatasetError (a bad or missing file,
/// key or value, with the key's path).
DatasetInfo ReadDatasetInfo(const std::filesystem::path& dir);
/// Writes dataset.yaml (the samples are the folders).
void WriteDatasetInfo(const DatasetInfo& info);

/// The folder of pose `pose`'s sample.
std::filesystem::path SampleDir(const DatasetInfo& info, int pose);

/// Writes one acquisition as a sample: its frames' images, joints.json, tracker.json (when
/// the tracker measured), truth.json (with `truth`: the twin). Each file through a
/// temporary name and a rename.
void WriteDatasetSample(const DatasetInfo& info, const PoseAcquisition& acquisition, bool truth);

/// The rectification of the dataset's cameras; nullopt when they are rectified already and
/// undistorted (the twin's). Throws DatasetError for cameras that cannot be rectified.
std::optional<StereoRectification> DatasetRectification(const DatasetInfo& info);

/// Reads pose `pose`'s sample as an acquisition: the images (8- or 16-bit, grey or colour,
/// as 8-bit RGB; undistorted and rectified by `rectification` when given), the joints, the
/// robot's FK at its own estimate of them (`nominal`, the dataset's stiffness), the
/// tracker's measurement, the truth when the sample has it (`has_truth` tells). Throws
/// DatasetError naming the sample and the file.
PoseAcquisition ReadDatasetSample(const DatasetInfo& info, int pose, const RobotKinematics& nominal,
                                  bool* has_truth = nullptr,
                                  const StereoRectification* rectification = nullptr);

/// What CheckDatasetSamples found.
struct DatasetCheck {
  int with_truth = 0;                  ///< samples with the truth (of those kept)
  std::vector<SkippedSample> skipped;  ///< by pose; empty unless skip_bad
};

/// Every sample's files checked before a replay writes anything: the JSON files read and
/// checked, the images there (their pixels are read, and checked, as the replay goes).
/// Throws DatasetError as ReadDatasetSample. With `skip_bad` a bad sample is no error: it
/// is taken out of info.poses and listed, and the images are decoded and checked too, so
/// that no sample fails during the replay; DatasetError when no sample is left.
DatasetCheck CheckDatasetSamples(DatasetInfo& info, const RobotKinematics& nominal,
                                 bool skip_bad = false);

/// The rectification's check on the first sample's first frame: its rows' offsets before
/// (the images as recorded) and after rectifying.
struct RectificationCheck {
  int pose = 0;
  RectificationError before, after;
};
RectificationCheck CheckDatasetRectification(const DatasetInfo& info,
                                             const StereoRectification& rectification);

/// The nominal kinematics of the dataset's robot: its URDF read by the roles of dataset.yaml
/// (robot.*: RobotKinematicsFromTree), any robot of the bench's structure with its own
/// dimensions and link names. The twin's own URDF gives the twin's model exactly as the
/// live campaign has it (bit for bit, so that a recording replays to the live records).
/// Throws DatasetError naming dataset.yaml, the URDF and what does not fit.
RobotKinematics DatasetNominal(const DatasetInfo& info);

/// What a replay's evaluation (and recover) take from the dataset rather than the
/// scenario: the robot's URDF and nominal stiffness into `scenario`, its nominal model
/// (DatasetNominal) into `robot`.
void UseDatasetRobot(const DatasetInfo& info, Scenario& scenario,
                     std::optional<RobotKinematics>& robot);

/// A stereo rig's camera file (`twinbench stereo`): `image_size` and `cameras` as in
/// dataset.yaml (left, right, right_in_left, rectified). A DatasetInfo with only its
/// cameras read. Throws DatasetError naming the file and key.
DatasetInfo ReadCameraFile(const std::filesystem::path& file);
/// An image of the rig's size as 8-bit RGB (8- or 16-bit, grey or colour, as a dataset's).
/// Throws DatasetError naming the file: missing, unreadable, of another size.
cv::Mat ReadRigImage(const std::filesystem::path& path, const DatasetInfo& rig);

/// A replay's sources: each worker reads the samples (no twin, no rendering).
PoseSourceFactory DatasetSources(const DatasetInfo& info);

}  // namespace twinbench
