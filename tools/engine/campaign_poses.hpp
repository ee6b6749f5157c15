#pragma once
// Where a campaign's poses come from (tools/engine only): random poses in the verification
// volume (Eq. 6.10-6.16) and the pose design's choice among candidates.

#include <map>
#include <random>

#include "core/perception/camera.hpp"
#include "tools/engine/campaign_engine.hpp"

namespace twinbench {

/// Half the horizontal and vertical field of view (rad) the random poses are drawn in.
struct FieldOfView {
  double half_x = 0.0, half_y = 0.0;
};
/// The camera's: the half angles of the image's width and height at the focal lengths,
/// rounded to 0.1 deg (the volume's edge moves by under 0.3 mm at 0.5 m). The rounding
/// keeps the twin's random poses those of every campaign before the angles came from the
/// intrinsics (28.0 / 21.6 deg; exact: 28.03 / 21.60): without it the poses move by up to
/// 0.3 mm and the recover scenarios' seed-42 verdicts, which sit near their tolerances,
/// change (the closing note of issue 14).
FieldOfView FieldOfViewOf(const CameraIntrinsics& camera);

/// A random pose (Eq. 6.10-6.16): depth in the stable range, x / y inside the field of view
/// shrunk by the hand's size, the first pose's orientation turned about the TCP z within the
/// model's angle range, and a random null-space preference for the IK.
PoseConfig RandomPose(const Scenario& s, const RobotKinematics& nominal, const FieldOfView& fov,
                      std::mt19937& rng);

/// The payload (kg) a random pose holds: drawn from its own stream, only when the scenario
/// has a payload range (so that campaigns without one keep their poses).
double RandomPayload(const Scenario& s, int pose);

/// Pose design (verification.pose_design): candidates drawn like random campaign poses,
/// each on its own stream, reached by IK and held on a twin of its own for the joint data
/// the robot would report (motor angles and torques, with its payload); the
/// identification's parameters chosen among them for the poses it fits. Returns the
/// designed poses by campaign index and, in *report, what the design predicts beside
/// random poses. Throws ScenarioError when there are fewer candidates than poses to fit.
std::map<int, DesignedPose> DesignCampaignPoses(const Scenario& scenario, PoseDesignReport* report);

}  // namespace twinbench
