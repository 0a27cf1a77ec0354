// The sweep's random numbers: a counter-based stream per (seed, run, stream), so the draws of a
// run depend on nothing but its index and any thread or rank computes the same sample.
#pragma once

#include <cstdint>

namespace twip::sweep {

/// SplitMix64 (Steele, Lea, Flood 2014): advances `state` by the golden gamma and returns the
/// mixed value.
std::uint64_t SplitMix64(std::uint64_t& state);

/// A random stream that depends only on (seed, run, stream): a counter-based SplitMix64 sequence.
class RunStream {
 public:
  RunStream(std::uint64_t seed, std::uint64_t run, std::uint64_t stream);
  /// The next 64 random bits.
  std::uint64_t NextU64();
  /// Uniform on [0, 1) with 53 random bits.
  double Uniform01();
  /// Standard normal deviate (Box-Muller on two uniforms; our own, so it is the same with every
  /// standard library).
  double Normal();
  /// Uniform integer in [lo, hi], both included, unbiased (rejection). Needs lo <= hi.
  std::int64_t Integer(std::int64_t lo, std::int64_t hi);

 private:
  std::uint64_t state_;
};

}  // namespace twip::sweep
