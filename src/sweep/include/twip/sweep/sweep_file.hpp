// Sweep files (TOML): which scenario fields a sweep varies, over which grid or distributions.
//
// File format (every accepted table and key; anything else is an error naming file, line, key):
//   [sweep]      scenario (required: the base scenario file, relative to the sweep file),
//                mode = "grid" | "monte_carlo" (required), runs (monte_carlo: required, > 0),
//                seed (monte_carlo: integer >= 0, default 1), set = ["table.key=VALUE", ..]
//                (fixed overrides of the base scenario, as --set, applied before the parameters)
//   [[sweep.parameter]]  key (required: any scenario field by its --set key, e.g. "robot.m_ch")
//                grid:        values = [..] (numbers, strings or booleans), or
//                             range = [low, high] with steps >= 1 (linspace, both ends included)
//                monte_carlo: distribution = "uniform" (low < high) | "normal" (mean, std > 0,
//                             optional low/high: truncated by resampling) | "integer_uniform"
//                             (integers low <= high, both included) | "choice" (values = [..],
//                             equally likely)
//   [sweep.metrics]      include = ["peak_pitch", "pitch_rms", ...] (default: every metric)
//
// The values of each run are drawn by twip/sweep/sampler.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twip/sweep/value.hpp"

namespace twip::sweep {

enum class Mode { kGrid, kMonteCarlo };
enum class Distribution { kUniform, kNormal, kIntegerUniform, kChoice };

/// One [[sweep.parameter]] table.
struct Parameter {
  std::string key;            ///< scenario field, "table.key"
  int line = 0;               ///< line of `key` in the sweep file
  std::vector<Value> values;  ///< grid points (a list or the linspace), or the choices
  std::optional<Distribution> distribution;     ///< monte_carlo
  double low = 0, high = 0, mean = 0, std = 0;  ///< distribution parameters
  bool has_low = false, has_high = false;       ///< normal: truncation bounds given
  std::int64_t int_low = 0, int_high = 0;       ///< integer_uniform
};

/// A validated sweep file.
struct SweepSpec {
  std::filesystem::path file;      ///< the sweep file as given
  std::string text;                ///< its contents
  std::filesystem::path scenario;  ///< the base scenario, resolved against the sweep file's folder
  int scenario_line = 0;
  std::vector<std::string> set;  ///< [sweep] set: fixed overrides, "table.key=VALUE"
  int set_line = 0;
  Mode mode = Mode::kGrid;
  std::int64_t runs = 0;  ///< monte_carlo: [sweep] runs; grid: the product of the sizes
  std::uint64_t seed = 1;
  std::vector<Parameter> parameters;
  std::vector<std::string> metrics;  ///< [sweep.metrics] include; empty: every metric
  int metrics_line = 0;
};

/// Parses and validates a sweep file's text. `source` names it in errors and is the folder the
/// scenario path is resolved against. Throws scenario::ScenarioError ("FILE:LINE: KEY: message",
/// keys like "sweep.parameter[2].std").
SweepSpec ParseSweep(std::string_view text, const std::filesystem::path& source);
/// Reads and parses a sweep file (scenario::ScenarioError also when it cannot be read).
SweepSpec LoadSweep(const std::filesystem::path& path);

}  // namespace twip::sweep
