#pragma once
// The Monte Carlo study (issue 18) as library calls: a study file resolved and every twin's
// scenario checked (ResolveStudy), one twin's jobs run into its own folder (RunTwin: the
// campaign, the deflection recovery, the identification of a tracker log), its record to
// JSON and back (one line of twins.jsonl each), and the records aggregated (AggregateStudy):
// how often the verdicts are right, how far the bounds are off the truth, whether the
// identified parameters fall inside their 95 % intervals as often as they claim. The
// command line's local and MPI runners (tools/study_command.cpp) are front ends over these.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/verification/error_bounds.hpp"
#include "core/verification/method_verdict.hpp"
#include "sim/study_config.hpp"

namespace twinbench {

struct StudySettings {
  StudyConfig config;
  std::filesystem::path out_dir;    ///< the study's folder
  std::filesystem::path model_dir;  ///< the hand model every twin registers to
  bool model_dir_given = false;
};

/// Reads the study file, draws every twin and checks its scenario (a draw out of its key's
/// range is an error naming the study file, the twin and the key). `out_dir` empty:
/// out/<study name>; `model_dir` empty: the base scenario's model folder. Throws YamlError.
StudySettings ResolveStudy(const std::string& study_file, const std::string& out_dir = "",
                           const std::string& model_dir = "");

/// The registration target of every twin (building the model first when it is missing and
/// not given; `on_build` is told).
PointCloud LoadStudyTarget(const StudySettings& settings,
                           const std::function<void()>& on_build = {});

/// Twin k's folder: <out>/twins/<k, 4 digits>.
std::filesystem::path TwinDir(const StudySettings& settings, int twin);

/// One method of a twin's campaign, with and without the truth.
struct TwinMethodOutcome {
  std::string method;
  int kept = 0, rejected = 0;
  double success_percent = 0.0;
  ErrorBounds bounds;                       ///< Eq. 7.1 on the kept poses
  std::optional<ErrorBounds> model_bounds;  ///< the identified error model's
  /// The verdict judged with the truth: are the bounds right (within tolerance of the true
  /// ones) and the success rate enough.
  bool pass = false;
  std::vector<std::string> reasons;
  /// The verdict a real robot gets, without the truth (the tracker's bounds as reference).
  bool pass_without_truth = false;
  std::vector<std::string> reasons_without_truth;
};

/// One estimate beside its truth, in its report unit (deg, mm, Nm/rad).
struct TwinParameterOutcome {
  std::string name, unit;
  double estimate = 0.0, standard_error = 0.0, truth = 0.0;
  double tolerance = 0.0;  ///< 0: none
  /// Identifiable, with a truth, absorbing no other parameter: its interval can be checked.
  bool checked = false;
  /// Judged by the job's own rules (recover: determined and the model adequate).
  bool judged = false;
  bool within_tolerance = false;
};

struct TwinRecoverOutcome {
  std::string source;  ///< the judged source's name
  bool pass = false, pass_without_truth = false;
  std::vector<std::string> reasons, reasons_without_truth;
  bool adequate = true;
  double held_out_after_mm = 0.0;  ///< against the truth
  std::vector<TwinParameterOutcome> parameters;
};

struct TwinIdentifyOutcome {
  int samples = 0, hand_seen = 0;
  std::string rung;                          ///< the last rung's name: the parameters below are its
  double cv_rms_mm = 0.0, cv_rms_deg = 0.0;  ///< the hand target's cross-validated residual
  double urdf_check_mm = 0.0;
  std::vector<TwinParameterOutcome> parameters;
};

/// What one twin concluded (one line of twins.jsonl). Everything but `timing` depends only
/// on the study and k.
struct TwinResult {
  int twin = 0;
  unsigned scenario_seed = 0;
  std::vector<std::pair<std::string, std::vector<std::string>>> drawn;
  std::optional<std::string> failure;  ///< a job threw: its message (the rest is absent)
  int poses = 0;
  ErrorBounds true_bounds;
  std::vector<TwinMethodOutcome> methods;
  std::optional<TwinRecoverOutcome> recover;
  std::optional<TwinIdentifyOutcome> identify;
  struct Timing {
    double campaign_s = 0.0, recover_s = 0.0, identify_s = 0.0, total_s = 0.0;
    int rank = 0;
  } timing;
};

/// Runs twin k's jobs, on one thread, into TwinDir (its scenario.yaml, the campaign's
/// poses.jsonl and summary.json, recover.json, the tracker log): quiet. A job's failure is
/// the result's `failure`, not an exception.
TwinResult RunTwin(const StudySettings& settings, const PointCloud& target, int twin);

nlohmann::json ToJson(const TwinResult& r);
/// `where`: the file and line, for messages. Throws RecordError.
TwinResult TwinResultFromJson(const nlohmann::json& j, const std::string& where);

/// A distribution's summary.
struct SampleStats {
  int count = 0;
  double mean = 0.0, std = 0.0, min = 0.0, p05 = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
};
SampleStats StatsOf(std::vector<double> values);
/// The standard normal quantile of p in (0, 1) (the QQ plot's abscissa).
double NormalQuantile(double p);

/// How often a verdict is right: the verdict without the truth against the one with it.
struct VerdictConfusion {
  int pass_right = 0;  ///< passed, and the truth says pass
  int pass_wrong = 0;  ///< passed although the truth says fail
  int fail_right = 0;  ///< failed, and the truth says fail
  int fail_wrong = 0;  ///< failed although the truth says pass
  int total() const { return pass_right + pass_wrong + fail_right + fail_wrong; }
  double correct_fraction() const;
};

struct StudyMethodSummary {
  std::string method;
  /// Estimated minus true bound over the twins: translation (mm), rotation (deg).
  std::vector<double> max_dt_mm, max_dtheta_deg, model_dt_mm, model_dtheta_deg;
  SampleStats max_t, max_theta, model_t, model_theta, success_percent;
  std::vector<double> success;  ///< per twin, %
  int passed_with_truth = 0;
  VerdictConfusion confusion;
  /// Twins whose bounds lie within the verdict's tolerances of the true ones (both axes).
  int max_within = 0, model_within = 0;
};

struct StudyParameterSummary {
  std::string job, name, unit;
  std::vector<double> errors;  ///< estimate - truth, report unit, of the checked twins
  std::vector<double> z;       ///< (estimate - truth) / standard error
  SampleStats error;
  int checked = 0, covered = 0;  ///< |z| <= 1.96
  int judged = 0, within = 0;
  double coverage() const { return checked ? static_cast<double>(covered) / checked : 0.0; }
};

struct StudySummary {
  std::string study, base;
  unsigned seed = 0;
  VerdictTolerances tolerances;  ///< the base scenario's (verification.tolerance_*)
  int twins = 0, finished = 0, failed = 0;
  std::vector<std::pair<int, std::string>> failures;
  std::vector<StudyMethodSummary> methods;
  std::optional<VerdictConfusion> recover_confusion;
  int recover_passed_with_truth = 0, recover_twins = 0;
  std::vector<StudyParameterSummary> parameters;  ///< recover's, then identify's
  /// Every checked estimate of a job together: how many, how many covered (|z| <= 1.96).
  struct Pooled {
    std::string job;
    int checked = 0, covered = 0, judged = 0, within = 0;
  };
  std::vector<Pooled> pooled;
  SampleStats twin_seconds;
};

/// The records (any order, each twin once) aggregated; `tolerances` the verdict's (the base
/// scenario's), for the bounds' within-tolerance counts.
StudySummary AggregateStudy(const StudyConfig& config, const std::vector<TwinResult>& twins,
                            const VerdictTolerances& tolerances = {});
nlohmann::json ToJson(const StudySummary& s);

}  // namespace twinbench
