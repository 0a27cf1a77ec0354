// Region of attraction of a closed loop: which initial pitch and pitch rate it recovers from.
//
// A grid over initial.gamma in [-gamma_max, gamma_max] and initial.gamma_dot in [-rate_max,
// rate_max] (n points each, both ends included); each cell is one closed-loop run of the scenario
// with those two fields overridden. A run has recovered when it ends without a terminal event
// (pitch limit, chassis on the floor) and with |gamma(end)| <= final_pitch. The largest
// recoverable initial pitch at zero rate is found on each side by a scan from 0 (steps of
// gamma_max / (n/2)) to the first failure, then bisection to `tolerance`: it is the edge of the
// recoverable segment that contains gamma = 0.
//
// With uncertainty (KEY = STD pairs): M parameter samples, sample m drawing KEY_j ~ nominal_j +
// STD_j N(0, 1) from common::CounterStream(seed, m, j) (the nominal is the scenario's resolved
// value). Every cell is run for every sample (the same M samples in all cells), giving the fraction
// that recovers; the zero-rate edge is bisected for each sample too.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace twip::sweep {

struct RoaOptions {
  double gamma_max = 1.5;                                   ///< [rad]
  double rate_max = 6.0;                                    ///< [rad/s]
  int n = 41;                                               ///< grid points per axis, >= 2
  std::vector<std::pair<std::string, double>> uncertainty;  ///< scenario key, standard deviation
  int samples = 20;  ///< Monte Carlo parameter samples (with uncertainty)
  std::uint64_t seed = 1;
  double tolerance = 1e-3;                  ///< bisection tolerance on the pitch [rad]
  double final_pitch = 0.1;                 ///< recovered: |gamma(end)| at most this [rad]
  int threads = 0;                          ///< 0: every core
  const std::atomic<bool>* stop = nullptr;  ///< set to stop early (the result is then partial)
  /// When set, counts the closed-loop runs as they start (for progress: the grid has
  /// n * n * (1 + samples) of them, the zero-rate bisections add a few per edge).
  std::atomic<std::int64_t>* runs_done = nullptr;
};

/// The largest grid a map may have (n * n cells, held in memory); and at most
/// sim::fields::kMaxSteps (1e8) runs with the uncertainty samples.
inline constexpr double kMaxRoaCells = 1e6;

struct RoaCell {
  double gamma = 0, gamma_dot = 0;  ///< initial pitch [rad] and pitch rate [rad/s]
  bool recovered = false;           ///< nominal parameters
  double fraction = 0;              ///< with uncertainty: fraction of samples that recovered
  int errors = 0;                   ///< runs that could not be run (invalid sampled parameters)
  bool run = true;  ///< false: not run, the map was interrupted first (its values are not results)
};

struct RoaEdge {
  double recovered = 0;  ///< largest |pitch| verified to recover (0 if 0 itself fails)
  double failed = 0;     ///< smallest |pitch| found to fail beyond it (NaN: none up to gamma_max)
};

struct RoaResult {
  std::vector<RoaCell> cells;  ///< gamma slowest, gamma_dot fastest
  RoaEdge positive, negative;  ///< nominal edges at zero rate, both as magnitudes
  std::vector<std::pair<std::string, double>> nominal;  ///< uncertain keys' nominal values
  std::vector<RoaEdge> sample_positive;                 ///< per uncertainty sample
  std::int64_t runs = 0;                                ///< closed-loop runs done
  double wall_time = 0;                                 ///< [s]
  bool interrupted = false;
};

/// Computes the map. The base scenario is `text` (named `source`, relative paths against
/// `base_dir`) with `overrides` applied; throws scenario::ScenarioError when that is invalid or
/// has no [controller], std::invalid_argument for bad options (non-finite bounds, a grid beyond
/// kMaxRoaCells) or uncertainty keys without a numeric value.
RoaResult ComputeRoa(std::string_view text, const std::string& source,
                     const std::filesystem::path& base_dir, std::span<const std::string> overrides,
                     const RoaOptions& options);

/// roa.csv: "gamma[rad],gamma_dot[rad/s],recovered" (+ ",fraction,errors" with uncertainty),
/// one row per cell that was run (all of them unless interrupted), numbers in shortest
/// round-trip form.
std::string RoaCsv(const RoaResult& r, bool with_uncertainty);
/// roa.json: the grid, the zero-rate edges (null when interrupted: not found), the counts of the
/// cells run and planned, with uncertainty its statistics, the runs and the wall time [s].
/// `source` names the scenario.
nlohmann::json RoaJson(const RoaResult& r, const RoaOptions& o, const std::string& source);

}  // namespace twip::sweep
