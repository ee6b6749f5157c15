#pragma once
// Wall-clock helpers shared by the benchmark verbs.

#include <algorithm>
#include <chrono>
#include <vector>

namespace twinbench {

using Clock = std::chrono::steady_clock;

inline double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace twinbench
