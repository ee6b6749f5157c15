#pragma once
// twinbench study (issue 18): the runners over tools/engine/study_engine.hpp. The coordinator
// (the local run, or rank 0 of an MPI run) keeps the study's ledger: the fingerprint a resume
// is checked against, twins.jsonl (a line per finished twin, written as it finishes) and,
// at the end, study.json, the CSV files and the report. The MPI runner (study_mpi.cpp,
// built when CMake finds MPI) hands twins out to the ranks as they finish.

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tools/engine/pose_log.hpp"
#include "tools/engine/study_engine.hpp"

namespace twinbench {

struct StudyOptions {
  std::string study;
  std::string out_dir;    ///< empty = out/<study name>/study
  std::string model_dir;  ///< empty = the base scenario's model (built if missing)
  bool resume = false;
  int threads = 0;  ///< twins side by side on this process; 0 = the cores (1 per MPI rank)
};

/// How a study run went (not a result: it varies with the machine and the ranks).
struct StudyRunInfo {
  double wall_s = 0.0;
  int ranks = 1, threads = 1;
  int run_now = 0;  ///< twins run in this run (the rest were resumed)
  double twins_per_minute = 0.0;
  /// The coordinator's own time per twin (receiving, recording, handing out), ms; MPI only.
  double coordinator_ms_per_twin = 0.0;
};

class StudyLedger {
 public:
  /// Opens the study's folder: anew, or with `resume` after checking the fingerprint and
  /// reading the twins already done (a torn last line is cut off and its twin redone).
  StudyLedger(const StudySettings& settings, bool resume);

  /// The twins not done yet, in order.
  std::vector<int> Pending() const;
  /// Appends a finished twin's record (ToJson of its result, as the rank that ran it wrote
  /// it) and prints its line; thread-safe. The aggregation reads the record back from the
  /// JSON, as a resume does, so that a fresh, a resumed and an MPI study aggregate the same
  /// numbers. `where` names the record's origin for a record that does not read.
  void Record(const nlohmann::json& record, const std::string& where);
  /// Aggregates every twin and writes study.json, twins.csv, parameters.csv, report.html.
  StudySummary Finish(const StudyRunInfo& run);

 private:
  const StudySettings& settings_;
  std::unique_ptr<JsonLineLog> log_;
  std::map<int, TwinResult> done_;
  std::mutex mu_;
  int recorded_now_ = 0, pending_at_start_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

/// The report's page and plots (study_report.cpp).
void WriteStudyReport(const std::filesystem::path& out, const StudySummary& summary,
                      const std::vector<TwinResult>& twins, const StudyRunInfo& run);

/// The verb: under an MPI launcher (and built with MPI) the MPI runner, else twins on threads.
int RunStudy(const StudyOptions& options);

/// Every twin's numbers independent of the process's OpenMP threads (Eigen's products on
/// one thread); both runners call it first.
void FixStudyThreads();
/// Whether this process was started by an MPI launcher (mpirun, srun).
bool StartedByMpiLauncher();
/// The MPI runner; only in a build with MPI (TWINBENCH_HAVE_MPI).
int RunStudyMpi(const StudyOptions& options);

}  // namespace twinbench
