#pragma once
// Wall time per stage for RegistrationResult::times. Private to twinbench_core.

#include <chrono>

namespace twinbench {

class Stopwatch {
 public:
  /// Milliseconds since construction or the previous Lap().
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace twinbench
