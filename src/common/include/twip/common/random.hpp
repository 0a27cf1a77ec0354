// twip's random numbers, made without the standard library's distributions so that a seed gives
// the same sequence with every conforming compiler and library. Two engines, one for each way
// the numbers are consumed:
// - SequentialStream (std::mt19937_64, Marsaglia's polar method) for the sensors: one long stream
//   per noise source, seeded once per run and drawn in order;
// - CounterStream (SplitMix64 over a counter, Box-Muller) for sweeps: the draws of run i and
//   parameter j depend on (seed, i, j) alone, so any thread or MPI rank computes any run's sample
//   without drawing the ones before it.
// Both turn 64 random bits into a uniform deviate the same way (UnitInterval). The engines stay
// as they are because every seeded output (sensor runs, sweep samples) is defined by them.
#pragma once

#include <cstdint>
#include <random>

namespace twip::common {

/// SplitMix64 (Steele, Lea, Flood 2014): advances `state` by the golden gamma and returns the
/// mixed value.
std::uint64_t SplitMix64(std::uint64_t& state);

/// Uniform on [0, 1): the 53 high bits of `bits` times 2^-53.
inline double UnitInterval(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

/// A sequential stream from one seed: std::mt19937_64 (its output is fixed by the standard).
class SequentialStream {
 public:
  explicit SequentialStream(std::uint64_t seed) : engine_(seed) {}
  /// Uniform on [0, 1), UnitInterval of one engine output.
  double Uniform01() { return UnitInterval(engine_()); }
  /// Standard normal deviate, Marsaglia's polar method (pairs; the second of a pair is cached).
  double Normal();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

/// A stream that depends only on (seed, run, stream): a SplitMix64 sequence from a start that
/// mixes the three counters.
class CounterStream {
 public:
  CounterStream(std::uint64_t seed, std::uint64_t run, std::uint64_t stream);
  /// The next 64 random bits.
  std::uint64_t NextU64() { return SplitMix64(state_); }
  /// Uniform on [0, 1), UnitInterval of the next 64 bits.
  double Uniform01() { return UnitInterval(NextU64()); }
  /// Standard normal deviate, Box-Muller on two uniforms.
  double Normal();
  /// Uniform integer in [lo, hi], both included, unbiased (rejection). Needs lo <= hi.
  std::int64_t Integer(std::int64_t lo, std::int64_t hi);

 private:
  std::uint64_t state_;
};

}  // namespace twip::common
