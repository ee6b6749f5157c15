// twinbench study: the ledger and the local runner (twins side by side on threads); the MPI
// runner is in study_mpi.cpp.
#include <Eigen/Core>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "sim/scenario.hpp"
#include "tools/engine/campaign_settings.hpp"
#include "tools/engine/schema.hpp"
#include "tools/outputs.hpp"
#include "tools/study_run.hpp"
#include "tools/timing.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

// What the twins depend on: the study file as read, the base scenario as resolved, the
// model. A resume against a different one would mix twins of two studies.
nlohmann::json StudyFingerprint(const StudySettings& s) {
  YAML::Emitter e;
  e << LoadYamlDocument(s.config.path);
  return {{"schema_version", kSchemaVersion},
          {"study", e.c_str()},
          {"base", s.config.base_yaml},
          {"model", fs::absolute(s.model_dir).lexically_normal().string()}};
}

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void WriteText(const fs::path& file, const std::string& text) { WriteFileAtomically(file, text); }

// twins.csv: a row per twin and method; parameters.csv: a row per twin and estimate.
void WriteStudyCsv(const fs::path& out, const std::vector<TwinResult>& twins) {
  std::string t =
      "twin,scenario_seed,method,success_percent,max_e_t_mm,true_max_e_t_mm,max_e_theta_deg,"
      "true_max_e_theta_deg,model_max_e_t_mm,model_max_e_theta_deg,pass,pass_without_truth,"
      "recover_pass,recover_pass_without_truth,seconds,failure\n";
  std::string p =
      "twin,job,name,unit,estimate,standard_error,true,error,z,tolerance,checked,judged,"
      "within_tolerance\n";
  constexpr double kDeg = M_PI / 180.0;
  for (const TwinResult& r : twins) {
    const std::string head = std::to_string(r.twin) + "," + std::to_string(r.scenario_seed) + ",";
    const std::string rec = r.recover ? std::string(r.recover->pass ? "1," : "0,") +
                                            (r.recover->pass_without_truth ? "1," : "0,")
                                      : std::string(",,");
    if (r.failure) {
      t += head + ",,,,,,,,,,," + rec + Num(r.timing.total_s) + "," + Csv(*r.failure) + "\n";
      continue;
    }
    for (const TwinMethodOutcome& m : r.methods) {
      t += head + m.method + "," + Num(m.success_percent) + "," + Num(m.bounds.max_e_t * 1e3) +
           "," + Num(r.true_bounds.max_e_t * 1e3) + "," + Num(m.bounds.max_e_theta / kDeg) + "," +
           Num(r.true_bounds.max_e_theta / kDeg) + "," +
           (m.model_bounds ? Num(m.model_bounds->max_e_t * 1e3) : "") + "," +
           (m.model_bounds ? Num(m.model_bounds->max_e_theta / kDeg) : "") + "," +
           (m.pass ? "1" : "0") + "," + (m.pass_without_truth ? "1" : "0") + "," + rec +
           Num(r.timing.total_s) + ",\n";
    }
    auto rows = [&](const char* job, const std::vector<TwinParameterOutcome>& v) {
      for (const TwinParameterOutcome& q : v) {
        const bool z = q.checked && q.standard_error > 0;
        p += std::to_string(r.twin) + "," + job + "," + q.name + "," + Csv(q.unit) + "," +
             Num(q.estimate) + "," + Num(q.standard_error) + "," + Num(q.truth) + "," +
             Num(q.estimate - q.truth) + "," +
             (z ? Num((q.estimate - q.truth) / q.standard_error) : "") + "," + Num(q.tolerance) +
             "," + (q.checked ? "1" : "0") + "," + (q.judged ? "1" : "0") + "," +
             (q.within_tolerance ? "1" : "0") + "\n";
      }
    };
    if (r.recover) rows("recover", r.recover->parameters);
    if (r.identify) rows("identify", r.identify->parameters);
  }
  WriteText(out / "twins.csv", t);
  WriteText(out / "parameters.csv", p);
}

std::string Verdicts(const TwinResult& r) {
  if (r.failure) return "FAILED: " + *r.failure;
  std::string s;
  for (const TwinMethodOutcome& m : r.methods) {
    s += m.method + " " + (m.pass ? "pass" : "fail") + " (without the truth " +
         (m.pass_without_truth ? "pass" : "fail") + ") ";
  }
  if (r.recover) {
    s += std::string("recover ") + (r.recover->pass ? "pass" : "fail") + " (without the truth " +
         (r.recover->pass_without_truth ? "pass" : "fail") + ") ";
  }
  if (r.identify) s += "identify " + r.identify->rung + " cv " + Num(r.identify->cv_rms_mm) + " mm";
  return s;
}

}  // namespace

StudyLedger::StudyLedger(const StudySettings& s, bool resume)
    : settings_(s), t0_(std::chrono::steady_clock::now()) {
  fs::create_directories(s.out_dir);
  const fs::path fingerprint_file = s.out_dir / "fingerprint.json";
  const fs::path jsonl = s.out_dir / "twins.jsonl";
  const nlohmann::json fingerprint = StudyFingerprint(s);
  if (resume && fs::exists(fingerprint_file)) {
    const nlohmann::json before = ParseJsonFile(fingerprint_file.string());
    if (const auto key = FingerprintMismatch(before, fingerprint)) {
      throw std::runtime_error(s.out_dir.string() + ": its twins were made with another " + *key +
                               " than this run's; run without --resume to start again (or use "
                               "another --out)");
    }
  } else if (resume && fs::exists(jsonl)) {
    throw std::runtime_error(s.out_dir.string() +
                             ": twins.jsonl without a fingerprint.json: run without --resume");
  }
  WriteJsonFile(fingerprint_file, fingerprint);
  log_ = std::make_unique<JsonLineLog>(jsonl, resume);
  if (log_->torn_bytes() > 0) {
    std::printf("resume: cut off a torn last line of %s (%zu bytes); its twin is redone\n",
                jsonl.string().c_str(), log_->torn_bytes());
  }
  if (resume) {
    ForEachJsonLine(jsonl, false, [&](const nlohmann::json& j, const std::string& where) {
      TwinResult r = TwinResultFromJson(j, where);
      if (r.twin >= s.config.twins) {
        throw RecordError(where + ": twin " + std::to_string(r.twin) + " is not of this study (" +
                          std::to_string(s.config.twins) + " twins)");
      }
      if (done_.count(r.twin))
        throw RecordError(where + ": twin " + std::to_string(r.twin) + " again");
      done_.emplace(r.twin, std::move(r));
    });
    std::printf("resume: %zu of %d twins already done\n", done_.size(), s.config.twins);
  }
  pending_at_start_ = s.config.twins - static_cast<int>(done_.size());
  // study.json says the study is finished (Finish writes it last): a run with twins to do
  // removes it before the first, so that a run killed on the way leaves none.
  if (pending_at_start_ > 0) fs::remove(s.out_dir / "study.json");
}

std::vector<int> StudyLedger::Pending() const {
  std::vector<int> p;
  for (int k = 0; k < settings_.config.twins; ++k) {
    if (!done_.count(k)) p.push_back(k);
  }
  return p;
}

void StudyLedger::Record(const nlohmann::json& record, const std::string& where) {
  TwinResult r = TwinResultFromJson(record, where);
  std::lock_guard<std::mutex> lock(mu_);
  if (r.twin < 0 || r.twin >= settings_.config.twins || done_.count(r.twin)) {
    throw RecordError(where + ": twin " + std::to_string(r.twin) +
                      " is not one this study is waiting for");
  }
  log_->Append(record);
  done_[r.twin] = r;
  ++recorded_now_;
  const double elapsed = SecondsSince(t0_);
  const double eta = elapsed / recorded_now_ * (pending_at_start_ - recorded_now_);
  std::printf("  twin %4d done (%d/%d, rank %d, %.1f s; %.0f s elapsed, ~%.0f s to go): %s\n",
              r.twin, static_cast<int>(done_.size()), settings_.config.twins, r.timing.rank,
              r.timing.total_s, elapsed, eta, Verdicts(r).c_str());
  std::fflush(stdout);
}

StudySummary StudyLedger::Finish(const StudyRunInfo& run) {
  std::vector<TwinResult> twins;
  for (const auto& [k, r] : done_) twins.push_back(r);
  const StudySummary summary = AggregateStudy(
      settings_.config, twins, LoadScenario(settings_.config.base).verification.verdict);
  nlohmann::json j = ToJson(summary);
  // A resume with nothing left to run keeps the run that did the work.
  const fs::path previous = settings_.out_dir / "study.json";
  if (run.run_now == 0 && fs::exists(previous)) {
    try {
      const nlohmann::json before = ParseJsonFile(previous.string());
      if (before.contains("run")) j["run"] = before["run"];
    } catch (const RecordError&) {
      // An unreadable study.json is simply written anew.
    }
  }
  if (!j.contains("run"))
    j["run"] = {{"wall_s", run.wall_s},
                {"ranks", run.ranks},
                {"threads_per_rank", run.threads},
                {"twins_run_now", run.run_now},
                {"twins_per_minute", run.twins_per_minute},
                {"coordinator_ms_per_twin", run.coordinator_ms_per_twin}};
  WriteStudyCsv(settings_.out_dir, twins);
  WriteStudyReport(settings_.out_dir, summary, twins, run);
  WriteJsonFile(settings_.out_dir / "study.json", j);
  // The summary printed.
  std::printf("\nstudy %s: %d twins (%d failed)\n", settings_.config.path.c_str(), summary.finished,
              summary.failed);
  for (const StudyMethodSummary& m : summary.methods) {
    const VerdictConfusion& c = m.confusion;
    std::printf(
        "  %s: passed with the truth %d/%d; verdict without the truth right %d/%d (passed "
        "although wrong %d, failed although right %d); bounds within tolerance of the true: "
        "Eq. 7.1 %d, model-based %d\n"
        "    Eq. 7.1 bound - true: t %+.3f mm (sd %.3f), theta %+.4f deg (sd %.4f); model-based: "
        "t %+.3f mm (sd %.3f), theta %+.4f deg (sd %.4f)\n",
        m.method.c_str(), m.passed_with_truth, c.total(), c.pass_right + c.fail_right, c.total(),
        c.pass_wrong, c.fail_wrong, m.max_within, m.model_within, m.max_t.mean, m.max_t.std,
        m.max_theta.mean, m.max_theta.std, m.model_t.mean, m.model_t.std, m.model_theta.mean,
        m.model_theta.std);
  }
  if (summary.recover_confusion) {
    const VerdictConfusion& c = *summary.recover_confusion;
    std::printf("  recover: passed with the truth %d/%d; without the truth right %d/%d\n",
                summary.recover_passed_with_truth, summary.recover_twins,
                c.pass_right + c.fail_right, c.total());
  }
  for (const StudyParameterSummary& p : summary.parameters) {
    if (p.checked == 0) continue;
    std::printf("  %-8s %-24s error %+.4g (sd %.4g) %s; 95%% interval covers %d/%d (%.0f %%)",
                p.job.c_str(), p.name.c_str(), p.error.mean, p.error.std, p.unit.c_str(), p.covered,
                p.checked, 100.0 * p.coverage());
    if (p.judged) std::printf("; within tolerance %d/%d", p.within, p.judged);
    std::printf("\n");
  }
  for (const StudySummary::Pooled& p : summary.pooled) {
    std::printf(
        "  %s, every estimate together: 95%% interval covers %d/%d (%.1f %%); within "
        "tolerance %d/%d\n",
        p.job.c_str(), p.covered, p.checked, p.checked ? 100.0 * p.covered / p.checked : 0.0,
        p.within, p.judged);
  }
  std::printf("%d twins run now in %.1f s on %d rank%s x %d thread%s: %.2f twins/min\n",
              run.run_now, run.wall_s, run.ranks, run.ranks == 1 ? "" : "s", run.threads,
              run.threads == 1 ? "" : "s", run.twins_per_minute);
  std::printf("results in %s (study.json, twins.jsonl, twins.csv, parameters.csv, report.html)\n",
              settings_.out_dir.string().c_str());
  return summary;
}

bool StartedByMpiLauncher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

void FixStudyThreads() {
  // Eigen's products split over OpenMP's threads, and an MPI launcher binds each rank to a
  // core (one OpenMP thread): the identification's standard errors then differ in their last
  // digits from a run on threads. One thread per product makes every twin's record the same
  // however the study runs (the twins themselves are the parallelism).
  Eigen::setNbThreads(1);
}

int RunStudy(const StudyOptions& o) {
  FixStudyThreads();
  if (StartedByMpiLauncher()) {
#ifdef TWINBENCH_HAVE_MPI
    return RunStudyMpi(o);
#else
    std::fprintf(stderr,
                 "warning: started by an MPI launcher, but this build has no MPI (install "
                 "libopenmpi-dev and rebuild): every rank would run the whole study, so only "
                 "this one runs it on threads\n");
#endif
  }
  const auto t0 = std::chrono::steady_clock::now();
  const StudySettings settings = ResolveStudy(o.study, o.out_dir, o.model_dir);
  std::printf("twinbench study %s -> %s: %d twins of %s (jobs", settings.config.path.c_str(),
              settings.out_dir.string().c_str(), settings.config.twins,
              settings.config.base.c_str());
  for (StudyJob j : settings.config.jobs) std::printf(" %s", StudyJobName(j));
  std::printf(")\n");
  const PointCloud target = LoadStudyTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  StudyLedger ledger(settings, o.resume);
  const std::vector<int> pending = ledger.Pending();
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::max(
      1, std::min<int>(o.threads > 0 ? o.threads : cores, static_cast<int>(pending.size())));
  std::printf("%zu twin%s to run on %d thread%s\n", pending.size(), pending.size() == 1 ? "" : "s",
              threads, threads == 1 ? "" : "s");
  std::fflush(stdout);
  const auto t_pool = std::chrono::steady_clock::now();
  std::printf("set-up (reading, checking %d twins' scenarios, the model) took %.1f s\n",
              settings.config.twins, std::chrono::duration<double>(t_pool - t0).count());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::exception_ptr failure;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      try {
        for (std::size_t k = next++; k < pending.size() && !stop; k = next++) {
          ledger.Record(ToJson(RunTwin(settings, target, pending[k])), "this process");
        }
      } catch (...) {
        // A twin's own failure is its record; this is the ledger's (a full disk).
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
    });
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  StudyRunInfo run;
  run.wall_s = SecondsSince(t_pool);

  run.threads = threads;
  run.run_now = static_cast<int>(pending.size());
  run.twins_per_minute = run.wall_s > 0 ? 60.0 * run.run_now / run.wall_s : 0.0;
  const StudySummary summary = ledger.Finish(run);
  return summary.failed > 0 ? 1 : 0;
}

}  // namespace twinbench
