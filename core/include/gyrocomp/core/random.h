// Deterministic pseudo-random numbers: xoshiro256** seeded by splitmix64.
// Our own generator (not <random>'s distributions, whose output differs
// between standard libraries) so a seed gives the same packing everywhere,
// and its whole state can be checkpointed.
#pragma once

#include <array>
#include <cstdint>

namespace gyrocomp::core {

class Random {
 public:
  explicit Random(std::uint64_t seed);

  std::uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  const std::array<std::uint64_t, 4>& state() const { return state_; }
  void set_state(const std::array<std::uint64_t, 4>& s) { state_ = s; }

 private:
  std::array<std::uint64_t, 4> state_;
};

}  // namespace gyrocomp::core
