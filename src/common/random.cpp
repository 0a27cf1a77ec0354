#include "twip/common/random.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace twip::common {

std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SequentialStream::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double v1, v2, s;
  do {
    v1 = 2 * Uniform01() - 1;
    v2 = 2 * Uniform01() - 1;
    s = v1 * v1 + v2 * v2;
  } while (s >= 1 || s == 0);
  const double m = std::sqrt(-2 * std::log(s) / s);
  spare_ = v2 * m;
  has_spare_ = true;
  return v1 * m;
}

namespace {
std::uint64_t Mix(std::uint64_t v) { return SplitMix64(v); }
}  // namespace

CounterStream::CounterStream(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) {
  // Three rounds of the SplitMix64 finaliser over the counters: nearby (seed, run, stream)
  // triples give unrelated starting points.
  std::uint64_t s = Mix(seed);
  s = Mix(s ^ (run * 0xD1B54A32D192ED03ULL + 0x632BE59BD9B4E019ULL));
  s = Mix(s ^ (stream * 0x8CB92BA72F3D8DD7ULL + 0x2545F4914F6CDD1DULL));
  state_ = s;
}

double CounterStream::Normal() {
  const double u1 = 1.0 - Uniform01();  // (0, 1]
  const double u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::int64_t CounterStream::Integer(std::int64_t lo, std::int64_t hi) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  if (span == kMax) return static_cast<std::int64_t>(NextU64());
  const std::uint64_t n = span + 1;
  // Reject the top partial block so every value is equally likely.
  const std::uint64_t limit = kMax - kMax % n;
  std::uint64_t r;
  do r = NextU64();
  while (r >= limit);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + r % n);
}

}  // namespace twip::common
