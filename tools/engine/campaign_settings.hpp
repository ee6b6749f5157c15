#pragma once
// Everything a campaign reads, resolved once: the scenario with the command line's
// overrides applied to its verification block (the one copy every stage reads), where its
// results and its hand model are, and the fingerprint a resume is checked against.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/kinematics/robot_kinematics.hpp"
#include "sim/scenario.hpp"

namespace twinbench {

/// The command line's overrides of the scenario's verification block (empty / 0: the
/// scenario's).
struct CampaignOverrides {
  std::vector<RegistrationMethod> methods;
  std::optional<RegistrationTarget> target;
  std::optional<BoundEstimator> bounds;
  int poses = 0;
  double tolerance_t = 0.0;      ///< m
  double tolerance_theta = 0.0;  ///< rad
};

struct CampaignSettings {
  /// The scenario as read, with the overrides in its verification block.
  Scenario scenario;
  std::filesystem::path out_dir;
  /// The build-model folder holding model_tcp.pcd (and design_tcp.pcd): the one given, or
  /// out/<model scenario>/model_upright_fk-icp of verification.model_from (or this scenario).
  std::filesystem::path model_dir;
  bool model_dir_given = false;  ///< a given folder without a model is an error, not built
  std::string model_scenario;    ///< the scenario the model is built from when missing
  /// A replayed dataset's folder (absolute); empty: the twin renders the poses.
  std::string dataset;
  /// A replay's robot (its dataset's URDF, UseDatasetRobot): the nominal model the
  /// evaluation uses; none: the scenario's URDF.
  std::optional<RobotKinematics> robot;

  const VerificationConfig& verification() const { return scenario.verification; }
};

/// Loads the scenario (ScenarioError on a bad one), applies the overrides and checks that
/// the campaign can run: poses[0] must be a tcp_in_sensor pose (the random poses turn
/// about it). `out_dir` / `model_dir` empty: the defaults under out/<scenario name>/.
CampaignSettings ResolveCampaignSettings(const std::string& scenario_file,
                                         const CampaignOverrides& overrides,
                                         const std::string& out_dir = "",
                                         const std::string& model_dir = "");

/// What the poses depend on (campaign.json): the scenario as read (but for its
/// identification block, which only `recover` reads, unless a pose design chose the poses
/// for it), the methods, the target, the model folder and the schema. A resume against a
/// different one would mix poses of two campaigns.
nlohmann::json CampaignFingerprint(const CampaignSettings& settings);

/// The first key in which `before` (a campaign.json) differs from `now`; nullopt when none.
std::optional<std::string> FingerprintMismatch(const nlohmann::json& before,
                                               const nlohmann::json& now);

}  // namespace twinbench
