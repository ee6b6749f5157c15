#pragma once
// The joint deflection recovery (issue 7, the thesis's Ch. 8) as a library call: from a
// campaign's records, identify the scenario's chosen parameters from the kept registrations,
// the tracker and the twin's truth in turn (core/identification), judge each against the
// injected truth, check the correction on held-out poses, attribute the errors to joints.

#include <string>
#include <vector>

#include "tools/engine/campaign_result.hpp"
#include "tools/engine/pose_record.hpp"
#include "tools/engine/recover_result.hpp"

namespace twinbench {

/// `poses` by pose index (ReadPoseLog's order) and `campaign` their evaluation (which
/// poses the rejection kept); the scenario's identification block says what to identify
/// and how to judge it. `campaign_dir` is only recorded. `robot`: the robot's nominal model
/// (a replayed dataset's, UseDatasetRobot); nullptr: the scenario's URDF. Throws
/// std::runtime_error when the campaign lacks the identification's method.
RecoverResult Recover(const std::vector<PoseRecord>& poses, const CampaignResult& campaign,
                      const Scenario& scenario, const std::string& campaign_dir,
                      const RobotKinematics* robot = nullptr);

/// The registration method recover identifies from: identification.method, or the first
/// of the campaign's methods by name.
RegistrationMethod RecoverMethod(const CampaignResult& campaign, const Scenario& scenario);

}  // namespace twinbench
