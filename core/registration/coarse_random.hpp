#pragma once
// Seeded random draws for the coarse stage and the feature evaluation (STYLE.md: explicit
// seeds, no global generator). Our own bounded-integer and Gaussian draws instead of
// std::uniform_int_distribution / std::normal_distribution, whose algorithms the standard
// leaves to the library: the same seed gives the same numbers with any standard library.
// Private to twinbench_core.

#include <cmath>
#include <cstdint>
#include <random>

namespace twinbench {

/// The random stream of item `index` (a SAC-IA hypothesis, a point) under `seed`: streams
/// derived from (seed, index) make results independent of the thread count.
inline std::mt19937 StreamFor(std::uint64_t seed, std::uint64_t index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  return std::mt19937(seq);
}

/// Uniform in [0, n) for n >= 1 (Lemire's multiply-shift; bias < n / 2^32, negligible here).
inline std::uint32_t UniformIndex(std::mt19937& rng, std::uint32_t n) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(rng()) * n) >> 32);
}

/// Uniform in [0, 1) with 53 random bits.
inline double UniformUnit(std::mt19937& rng) {
  const std::uint64_t hi = rng() >> 5, lo = rng() >> 6;  // 27 + 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

/// Standard normal by Box-Muller (one of the pair; two uniforms per draw).
inline double StandardNormal(std::mt19937& rng) {
  const double u1 = 1.0 - UniformUnit(rng);  // (0, 1]
  const double u2 = UniformUnit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace twinbench
