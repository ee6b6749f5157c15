#include "tools/engine/campaign_settings.hpp"

#include "tools/engine/schema.hpp"
#include "tools/outputs.hpp"

namespace twinbench {

CampaignSettings ResolveCampaignSettings(const std::string& scenario_file,
                                         const CampaignOverrides& o, const std::string& out_dir,
                                         const std::string& model_dir) {
  CampaignSettings s;
  s.scenario = LoadScenario(scenario_file);
  VerificationConfig& vc = s.scenario.verification;
  if (!o.methods.empty()) vc.methods = o.methods;
  if (o.target) vc.target = *o.target;
  if (o.bounds) vc.verdict.estimator = *o.bounds;
  if (o.poses > 0) vc.poses = o.poses;
  if (o.tolerance_t > 0.0) vc.verdict.bound_t = o.tolerance_t;
  if (o.tolerance_theta > 0.0) vc.verdict.bound_theta = o.tolerance_theta;
  if (!s.scenario.poses[0].T_sensor_tcp) {
    throw ScenarioError(s.scenario.path +
                        ": poses[0]: must be a tcp_in_sensor pose (the campaign's random poses "
                        "turn about it)");
  }
  s.out_dir = OutputDir(out_dir, scenario_file, "campaign");
  s.model_scenario = vc.model_from.empty() ? scenario_file : vc.model_from;
  s.model_dir = OutputDir(model_dir, s.model_scenario, "model_upright_fk-icp");
  s.model_dir_given = !model_dir.empty();
  return s;
}

nlohmann::json CampaignFingerprint(const CampaignSettings& s) {
  const VerificationConfig& vc = s.verification();
  std::vector<std::string> methods;
  for (RegistrationMethod m : vc.methods) methods.push_back(MethodName(m));
  nlohmann::json j = {
      {"schema_version", kSchemaVersion},
      // A pose design chooses the poses for the identification block's parameters.
      {"scenario", ResolvedScenarioYaml(s.scenario.path,
                                        /*without_identification=*/vc.design_candidates == 0)},
      {"methods", methods},
      {"target", RegistrationTargetName(vc.target)},
      {"model", std::filesystem::absolute(s.model_dir).string()}};
  // A replay's poses are its dataset's, not the twin's.
  if (!s.dataset.empty()) j["dataset"] = s.dataset;
  return j;
}

std::optional<std::string> FingerprintMismatch(const nlohmann::json& before,
                                               const nlohmann::json& now) {
  for (const auto& [key, value] : now.items()) {
    if (!before.is_object() || before.value(key, nlohmann::json()) != value) return key;
  }
  // A key only the earlier run had (a replayed dataset) differs too.
  for (const auto& [key, value] : before.items()) {
    if (!now.contains(key)) return key;
  }
  return std::nullopt;
}

}  // namespace twinbench
