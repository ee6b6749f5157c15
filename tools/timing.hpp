#pragma once
// Wall-clock and CPU-time helpers shared by the benchmark verbs.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "core/math/statistics.hpp"

namespace twinbench {

using Clock = std::chrono::steady_clock;

inline double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Seconds from `t0` to now.
inline double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The CPU time (ms) the whole process has used so far: every thread's, the pools' (OpenCV,
/// OpenMP, llvmpipe) included, so that the difference around a stage is its CPU cost.
inline double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

}  // namespace twinbench
