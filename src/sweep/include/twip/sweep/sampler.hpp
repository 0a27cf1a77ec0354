// Sweep files (TOML) and the sample of each run: grids and Monte Carlo draws over scenario fields.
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
// Determinism: the values of run i depend only on (seed, i): parameter j of run i draws from its
// own counter-based stream RunStream(seed, i, j) (SplitMix64), never from shared state, so any
// thread or rank computes the same sample. Grid runs enumerate the Cartesian product with the
// first parameter slowest and the last fastest (nested loops in the file's order).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace twip::sweep {

/// SplitMix64 (Steele, Lea, Flood 2014): advances `state` by the golden gamma and returns the
/// mixed value.
std::uint64_t SplitMix64(std::uint64_t& state);

/// A random stream that depends only on (seed, run, stream): a counter-based SplitMix64 sequence.
class RunStream {
 public:
  RunStream(std::uint64_t seed, std::uint64_t run, std::uint64_t stream);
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

/// One parameter's value in one run.
struct Value {
  enum class Kind { kFloat, kInteger, kString, kBool };
  Kind kind = Kind::kFloat;
  double f = 0;
  std::int64_t i = 0;
  std::string s;
  bool b = false;

  static Value Float(double v) { return {Kind::kFloat, v, 0, {}, false}; }
  static Value Integer(std::int64_t v) { return {Kind::kInteger, 0, v, {}, false}; }
  static Value String(std::string v) { return {Kind::kString, 0, 0, std::move(v), false}; }
  static Value Bool(bool v) { return {Kind::kBool, 0, 0, {}, v}; }
  bool operator==(const Value&) const = default;
};

/// The value as a TOML value: floats in shortest round-trip form, integers as integers, strings
/// quoted, booleans true/false.
/// The shortest text that reads back as v ("0.1", "1e-05"): CSV cells and messages.
std::string Shortest(double v);
std::string TomlText(const Value& v);
/// The value as a CSV field: numbers as in TomlText, strings quoted when they need it.
std::string CsvText(const Value& v);

enum class Mode { kGrid, kMonteCarlo };
enum class Distribution { kUniform, kNormal, kIntegerUniform, kChoice };

struct Parameter {
  std::string key;     ///< scenario field, "table.key"
  int line = 0;        ///< line of `key` in the sweep file
  std::vector<Value> values;  ///< grid points (a list or the linspace), or the choices
  std::optional<Distribution> distribution;  ///< monte_carlo
  double low = 0, high = 0, mean = 0, std = 0;  ///< distribution parameters
  bool has_low = false, has_high = false;       ///< normal: truncation bounds given
  std::int64_t int_low = 0, int_high = 0;       ///< integer_uniform
};

struct SweepSpec {
  std::filesystem::path file;      ///< the sweep file as given
  std::string text;                ///< its contents
  std::filesystem::path scenario;  ///< the base scenario, resolved against the sweep file's folder
  int scenario_line = 0;
  std::vector<std::string> set;    ///< [sweep] set: fixed overrides, "table.key=VALUE"
  int set_line = 0;
  Mode mode = Mode::kGrid;
  std::int64_t runs = 0;           ///< monte_carlo: [sweep] runs; grid: the product of the sizes
  std::uint64_t seed = 1;
  std::vector<Parameter> parameters;
  std::vector<std::string> metrics;  ///< [sweep.metrics] include; empty: every metric
  int metrics_line = 0;
};

/// Parses and validates a sweep file's text. `source` names it in errors and is the folder the
/// scenario path is resolved against. Throws twip::ScenarioError ("FILE:LINE: KEY: message",
/// keys like "sweep.parameter[2].std").
SweepSpec ParseSweep(std::string_view text, const std::filesystem::path& source);
/// Reads and parses a sweep file (ScenarioError also when it cannot be read).
SweepSpec LoadSweep(const std::filesystem::path& path);

/// n points from lo to hi, both included (n = 1: lo); the last is exactly hi.
std::vector<double> Linspace(double lo, double hi, int n);

/// One draw of a Monte Carlo parameter (truncated normals resample until inside the bounds).
Value Draw(const Parameter& p, RunStream& rng);

/// The values of run `index` (0 <= index < spec.runs for a grid), one per parameter.
std::vector<Value> SampleRun(const SweepSpec& spec, std::int64_t index);

/// Standard normal CDF.
double NormalCdf(double z);

}  // namespace twip::sweep
