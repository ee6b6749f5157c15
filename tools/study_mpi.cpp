// twinbench study under MPI (built when CMake finds MPI): rank 0 coordinates and works, the
// other ranks work. Rank 0 builds the hand model if needed, keeps the ledger (twins.jsonl,
// the outputs) and hands the pending twins out one at a time to whichever rank asks; a rank
// asks again with its finished twin's record, so ranks that draw slow twins get fewer. Rank
// 0's own worker threads take twins from the same queue. Only rank 0's main thread calls
// MPI (MPI_THREAD_FUNNELED). Every rank needs the same build, study, scenario and model
// files (a shared filesystem on a cluster); the twins' folders are written by the rank that
// runs them.
#include <mpi.h>

#include <atomic>
#include <cstdio>
#include <deque>
#include <thread>

#include "tools/study_run.hpp"
#include "tools/timing.hpp"

namespace twinbench {
namespace {

enum Tag : int {
  kReady = 1,   ///< worker -> 0: give me a twin (empty)
  kResult = 2,  ///< worker -> 0: a finished twin's record (JSON text), give me another
  kFatal = 3,   ///< worker -> 0: this rank cannot work (its message)
  kWork = 4,    ///< 0 -> worker: run this twin (int)
  kStop = 5,    ///< 0 -> worker: no more twins
};

void SendText(const std::string& s, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, 0, tag, MPI_COMM_WORLD);
}

std::string ReceiveText(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return s;
}

// The queue rank 0 hands out from, to the other ranks and to its own threads.
class TwinQueue {
 public:
  explicit TwinQueue(const std::vector<int>& twins) : twins_(twins.begin(), twins.end()) {}
  int Next() {
    std::lock_guard<std::mutex> lock(mu_);
    if (twins_.empty()) return -1;
    const int k = twins_.front();
    twins_.pop_front();
    return k;
  }

 private:
  std::mutex mu_;
  std::deque<int> twins_;
};

int Worker(const StudySettings& settings, int rank) {
  std::unique_ptr<PointCloud> target;
  try {
    target = std::make_unique<PointCloud>(LoadStudyTarget(settings));
  } catch (const std::exception& e) {
    SendText("rank " + std::to_string(rank) + ": " + e.what(), kFatal);
    return 1;
  }
  SendText("", kReady);
  while (true) {
    MPI_Status st;
    int twin = -1;
    MPI_Recv(&twin, 1, MPI_INT, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kStop) return 0;
    TwinResult r = RunTwin(settings, *target, twin);
    r.timing.rank = rank;
    SendText(ToJson(r).dump(), kResult);
  }
}

int Coordinator(const StudySettings& settings, const StudyOptions& o, int ranks,
                std::chrono::steady_clock::time_point t0) {
  std::printf("twinbench study %s -> %s: %d twins of %s on %d MPI ranks\n",
              settings.config.path.c_str(), settings.out_dir.string().c_str(),
              settings.config.twins, settings.config.base.c_str(), ranks);
  std::fflush(stdout);
  StudyLedger ledger(settings, o.resume);
  const std::vector<int> pending = ledger.Pending();
  const PointCloud target = LoadStudyTarget(settings);
  TwinQueue queue(pending);
  const int threads = o.threads > 0 ? o.threads : 1;
  std::printf("%zu twins to run on %d ranks (%d thread%s on rank 0)\n", pending.size(), ranks,
              threads, threads == 1 ? "" : "s");
  std::fflush(stdout);
  const auto t_pool = std::chrono::steady_clock::now();
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex mu;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      try {
        for (int k = queue.Next(); k >= 0 && !stop; k = queue.Next()) {
          ledger.Record(ToJson(RunTwin(settings, target, k)), "rank 0");
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
    });
  }
  // The other ranks: each asks (ready or with a result) and gets a twin or the stop.
  int active = ranks - 1;
  double coordinator_s = 0.0;
  std::string fatal;
  while (active > 0) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const auto t1 = std::chrono::steady_clock::now();
    const std::string text = ReceiveText(st);
    if (st.MPI_TAG == kFatal) {
      fatal = text;
      stop = true;
    } else if (st.MPI_TAG == kResult) {
      try {
        ledger.Record(nlohmann::json::parse(text), "rank " + std::to_string(st.MPI_SOURCE));
      } catch (const std::exception& e) {
        if (fatal.empty()) fatal = e.what();
        stop = true;
      }
    }
    const int k = stop ? -1 : queue.Next();
    if (st.MPI_TAG != kFatal) {
      MPI_Send(&k, 1, MPI_INT, st.MPI_SOURCE, k >= 0 ? kWork : kStop, MPI_COMM_WORLD);
    }
    if (k < 0) --active;
    coordinator_s += SecondsSince(t1);
  }
  for (std::thread& t : pool) t.join();
  if (!fatal.empty()) throw std::runtime_error(fatal);
  if (failure) std::rethrow_exception(failure);
  StudyRunInfo run;
  run.wall_s = SecondsSince(t_pool);
  run.ranks = ranks;
  run.threads = threads;
  run.run_now = static_cast<int>(pending.size());
  run.twins_per_minute = run.wall_s > 0 ? 60.0 * run.run_now / run.wall_s : 0.0;
  run.coordinator_ms_per_twin = run.run_now ? 1e3 * coordinator_s / run.run_now : 0.0;
  std::printf("set-up took %.1f s\n", std::chrono::duration<double>(t_pool - t0).count());
  const StudySummary summary = ledger.Finish(run);
  return summary.failed > 0 ? 1 : 0;
}

}  // namespace

int RunStudyMpi(const StudyOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  FixStudyThreads();
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int code = 0;
  try {
    // Every rank reads the study; rank 0 builds the model when it is missing, then tells the
    // others whether they can start.
    const StudySettings settings = ResolveStudy(o.study, o.out_dir, o.model_dir);
    int ready = 1;
    if (rank == 0) {
      try {
        LoadStudyTarget(settings, [&] {
          std::printf("no hand model at %s: building it first\n",
                      settings.model_dir.string().c_str());
        });
      } catch (...) {
        ready = 0;
        MPI_Bcast(&ready, 1, MPI_INT, 0, MPI_COMM_WORLD);
        throw;
      }
    }
    MPI_Bcast(&ready, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ready) {
      MPI_Finalize();
      return 1;
    }
    code = rank == 0 ? Coordinator(settings, o, ranks, t0) : Worker(settings, rank);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error (rank %d): %s\n", rank, e.what());
    std::fflush(stderr);
    // The other ranks wait for work that will not come.
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Finalize();
  return code;
}

}  // namespace twinbench
