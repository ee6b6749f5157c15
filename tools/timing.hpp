#pragma once
// Wall-clock helpers shared by the benchmark verbs.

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

}  // namespace twinbench
