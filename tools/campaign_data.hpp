#pragma once
// Reading a campaign's per-pose records (poses.jsonl) back, and what the campaign and
// `recover` both compute from them: identification samples and the identified model's
// error bounds.

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/identification/kinematic_identification.hpp"
#include "core/verification/error_bounds.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

/// A campaign's poses.jsonl, one record per pose index (the lines are appended as the
/// parallel workers finish, in no fixed order). A line that cannot be read (cut short by an
/// interruption) is skipped with a message when `skip_unreadable`, else a
/// std::runtime_error naming the file and line. A missing file reads as no records.
std::map<int, nlohmann::json> ReadPoseRecords(const std::filesystem::path& jsonl,
                                              bool skip_unreadable);

/// The pose PoseJson wrote ({"matrix": row-major 4x4, ...}).
Eigen::Isometry3d PoseFromJson(const nlohmann::json& j);

/// A pose record's joint data (torso, head, measured motor angles and torques) with the
/// TCP measurement `T`. Throws nlohmann::json exceptions on a record without them.
IdentificationSample SampleOf(const nlohmann::json& pose, const Eigen::Isometry3d& T);

/// The identification settings of the scenario's `identification:` block.
IdentificationSettings SettingsOf(const IdentificationConfig& c);

/// A parameter's tolerance (identification.tolerance_*) in its report unit: deg for joint
/// offsets and rotations, mm for translations and link lengths; a stiffness's is the
/// tolerated fraction of `stiffness` (the truth for the verdict, 100 for percent).
double ParameterTolerance(const IdentificationConfig& c, const std::string& name, double stiffness);

/// Whether `recover` holds campaign pose `pose` out of the fit: every k-th pose by index
/// (identification.held_out_every; 0: none).
inline bool HeldOutPose(int pose, int every) { return every > 0 && pose % every == every - 1; }

/// The robot part of an estimate: the TCP-frame correction (the measurement's own bias) is
/// left out.
KinematicParameters RobotPart(const KinematicParameters& estimate);

/// The error tuples the identified robot predicts against FK at every pose record.
std::vector<PoseError> ModelErrors(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const KinematicParameters& robot,
                                   const std::vector<nlohmann::json>& poses);

/// Beside Eq. 7.1's max of noisy per-pose tuples: Eq. 7.1 on ModelErrors.
ErrorBounds ModelBounds(const RobotKinematics& nominal, const ArmVector& k_nominal,
                        const KinematicParameters& robot, const std::vector<nlohmann::json>& poses);

}  // namespace twinbench
