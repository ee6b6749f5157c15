#pragma once
// A Monte Carlo study over many twins (issue 18): a base scenario, distributions over what
// varies per twin (any scenario key: joint offsets, link, docking and extrinsic errors,
// stiffness, lateral compliance, camera and tracker noise, the environment), the jobs each
// twin runs, the number of twins and the study seed. Twin k's scenario is a pure function of
// the study seed and k (DrawTwin): the same on every rank, thread and resume. The file's
// keys, units and defaults are in scenarios/README.md ("Study files").

#include <string>
#include <utility>
#include <vector>

#include "core/registration/pipeline.hpp"
#include "sim/yaml_reader.hpp"

namespace twinbench {

/// How one varied key is drawn per twin; each element of a list key on its own.
struct StudyDistribution {
  enum class Kind { kNormal, kUniform, kLogUniform, kChoice };
  Kind kind = Kind::kNormal;
  double a = 0.0, b = 0.0;           ///< normal: mean, sigma; uniform, log_uniform: lo, hi
  std::vector<std::string> choices;  ///< choice: the values (as YAML scalars)
  /// Elements drawn: 0 = a scalar, n = a list of n; from the base's value unless `size:`.
  int size = 0;
  /// Another key of the base scenario (a list of as many numbers, or a number): each drawn
  /// element multiplies its element there (e.g. the true stiffness as a ratio of the nominal).
  std::string times;
};

struct StudyVariation {
  std::string key;  ///< the scenario key path, e.g. "errors.joint_offsets_deg"
  StudyDistribution distribution;
};

enum class StudyJob { kCampaign, kRecover, kIdentify };
/// campaign, recover, identify (as in study files).
const char* StudyJobName(StudyJob job);

struct StudyConfig {
  std::string path;  ///< the study file
  std::string base;  ///< the base scenario, absolute
  /// The base as read once at load: its `extends:` chain resolved, its files made absolute
  /// (YAML text). Every twin is drawn from it, so the twins cannot change with the file.
  std::string base_yaml;
  int twins = 0;
  unsigned seed = 1;
  /// Each twin its own scenario seed (its poses, noise and tracker draws); false: the base's.
  bool vary_seed = true;
  std::vector<StudyJob> jobs{StudyJob::kCampaign};
  int poses = 0;                            ///< per twin's campaign; 0: the base's
  std::vector<RegistrationMethod> methods;  ///< empty: the base's
  int identify_samples = 200;               ///< tracker-log configurations per twin
  int identify_frames = 10;                 ///< tracker frames averaged per configuration
  double identify_payload_kg = 20.0;        ///< tracker-log's payload, drawn in [0, this]
  std::vector<StudyVariation> vary;         ///< in the file's order (the order of the draws)

  bool Has(StudyJob job) const;
};

/// Reads and checks a study file. Throws YamlError naming the file, key and problem (an
/// unknown key, a distribution that is not one, a base that is not there, a varied key whose
/// size cannot be told, ...). The twins' scenarios are checked by the study engine.
StudyConfig LoadStudyConfig(const std::string& path);

/// Twin k's draws and its scenario as YAML text: the base scenario resolved (its `extends:`
/// chain, its files made absolute) with every varied key replaced by its draw.
struct TwinDraw {
  int twin = 0;
  unsigned scenario_seed = 0;
  /// Each varied key with its drawn values as written into the scenario, in the study's order.
  std::vector<std::pair<std::string, std::vector<std::string>>> values;
  std::string yaml;
};
/// Pure: the same study and k give the same draw (its own random stream per twin).
/// Throws YamlError naming the study file's key when a key cannot be set (e.g. its parent in
/// the base is not a map).
TwinDraw DrawTwin(const StudyConfig& config, int twin);

}  // namespace twinbench
