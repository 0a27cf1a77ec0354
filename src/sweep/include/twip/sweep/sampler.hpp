// The sample of each run of a sweep: grid points and Monte Carlo draws.
//
// Determinism: the values of run i depend only on (seed, i): parameter j of run i draws from its
// own counter-based stream common::CounterStream(seed, i, j) (twip/common/random.hpp), never from
// shared state, so any thread or rank computes the same sample. Grid runs enumerate the Cartesian
// product with the first parameter slowest and the last fastest (nested loops in the file's
// order).
#pragma once

#include <cstdint>
#include <vector>

#include "twip/common/random.hpp"
#include "twip/sweep/sweep_file.hpp"
#include "twip/sweep/value.hpp"

namespace twip::sweep {

/// n points from lo to hi, both included (n = 1: lo); the last is exactly hi.
std::vector<double> Linspace(double lo, double hi, int n);

/// One draw of a Monte Carlo parameter (truncated normals resample until inside the bounds).
Value Draw(const Parameter& p, common::CounterStream& rng);

/// The values of run `index` (0 <= index < spec.runs for a grid), one per parameter.
std::vector<Value> SampleRun(const SweepSpec& spec, std::int64_t index);

}  // namespace twip::sweep
