// Parameter sweeps: one closed-loop run per sample of a sweep file, rows streamed in index order.
//
// A SweepPlan holds the validated sweep file, the base scenario's text and the metric columns;
// Run(i) parses the base scenario with run i's overrides (so every field is validated with the
// scenario parser's normal errors) and simulates it. A SweepWriter takes the records in any order
// and writes them in index order (a reorder buffer) to DIR/runs.csv.partial, renamed to
// DIR/runs.csv at the end; DIR/summary.json and the copies DIR/sweep.toml and DIR/scenario.toml
// are written atomically. RunSweep runs a plan on a std::thread pool; twip_mpi_sweep runs the
// same plan across MPI ranks and feeds rank 0's writer, so both write the same bytes.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "twip/scenario/scenario.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sweep/sampler.hpp"

namespace twip::sweep {

enum class Outcome { kOk, kFell, kError };
std::string_view OutcomeName(Outcome o);  ///< "ok", "fell", "error"

struct Metric {
  std::string name;  ///< e.g. "peak_pitch", "pitch_rms"
  std::string unit;
};

/// The metrics of a closed-loop run, in column order: peak_pitch, peak_torque, saturation_time,
/// energy_drawn, (voltage-driven: peak_voltage, peak_current), then for each tracked quantity
/// Q: Q_rms, Q_peak, Q_final, Q_settling_time, Q_overshoot.
std::vector<std::pair<Metric, double>> ClosedLoopMetrics(const sim::ClosedLoopSummary& s, bool voltage);

/// One run's result.
struct RunRecord {
  std::int64_t index = 0;
  Outcome outcome = Outcome::kError;
  double fall_time = 0;  ///< when it fell [s]
  std::vector<std::optional<double>> metrics;  ///< the plan's columns; absent for error runs
  std::string message;   ///< error runs: why
  std::string row;       ///< the CSV line, ending in '\n'
  bool in_lanes = false; ///< simulated in the SIMD lanes of a batch (sim::SimulateClosedLoopLanes)
  std::int64_t steps = 0;  ///< integrator steps the run took (not in the CSV)
};

/// A record as bytes and back (for MPI).
std::string Serialize(const RunRecord& r);
RunRecord Deserialize(std::string_view bytes);

class SweepPlan {
 public:
  /// Loads the base scenario (it must have a [controller]), checks it and [sweep.metrics], and
  /// finds the metric columns with a probe run of one output step. Throws twip::ScenarioError
  /// naming the sweep file (or the scenario file) and line.
  explicit SweepPlan(SweepSpec spec);

  const SweepSpec& spec() const { return spec_; }
  std::int64_t runs() const { return runs_; }
  /// --runs N: a Monte Carlo sweep runs N samples (0..N-1, whatever [sweep] runs says); a grid its
  /// first N points (N <= the grid size). Throws std::invalid_argument otherwise.
  void SetRuns(std::int64_t n);
  const std::vector<Metric>& metrics() const { return metrics_; }
  const std::string& base_text() const { return base_text_; }

  /// "index,KEY1,...,outcome,fall_time[s],peak_pitch[rad],...,message\n"
  std::string CsvHeader() const;
  /// The overrides of run i, "table.key=VALUE".
  std::vector<std::string> Overrides(std::int64_t index) const;
  /// Parses and simulates run i; never throws (a bad value or a failed run is an "error" record).
  RunRecord Run(std::int64_t index) const;

  /// Runs are simulated in groups of kGroupSize consecutive indices; the runs of a group that
  /// can (CanRunInLanes, SameTimeLine) share the SIMD lanes of one batch
  /// (SimulateClosedLoopLanes), the others run on their own. Every record is the one Run(i)
  /// gives, byte for byte.
  static constexpr int kGroupSize = sim::kLaneCount;
  std::int64_t groups() const;  ///< ceil(runs / kGroupSize)
  /// The records of group g's runs, in index order; never throws.
  std::vector<RunRecord> RunGroup(std::int64_t group) const;
  /// false: RunGroup runs every run on its own (--no-lanes, for comparison). Default true.
  void SetLanes(bool on) { lanes_ = on; }
  bool lanes() const { return lanes_; }

 private:
  struct Prepared;
  Prepared Prepare(std::int64_t index) const;
  RunRecord MakeRecord(const Prepared& p, const sim::SimulationResult* res, std::string error) const;
  RunRecord RunOnItsOwn(const Prepared& p) const;
  std::vector<std::string> ParameterOverrides(const std::vector<Value>& values) const;

  SweepSpec spec_;
  std::int64_t runs_ = 0;
  std::string base_text_;
  std::optional<scenario::Template> template_;  // base_text_ parsed, with spec_.set applied
  std::vector<Metric> metrics_;
  bool voltage_ = false;
  bool lanes_ = true;
};

/// How a sweep was run, for summary.json.
struct RunInfo {
  bool interrupted = false;
  double wall_time = 0;      ///< [s]
  std::string parallelism;   ///< "threads" or "mpi"
  int workers = 1;           ///< threads or ranks
};

/// Streams records to DIR/runs.csv.partial in index order; Finish renames it to runs.csv and
/// writes summary.json. Thread-safe Add.
class SweepWriter {
 public:
  /// Creates DIR, writes DIR/sweep.toml and DIR/scenario.toml (copies of the sweep file and the
  /// base scenario) and the CSV header. Throws std::runtime_error naming the path.
  SweepWriter(const SweepPlan& plan, std::filesystem::path dir);
  ~SweepWriter();
  SweepWriter(const SweepWriter&) = delete;
  SweepWriter& operator=(const SweepWriter&) = delete;

  void Add(RunRecord r);
  std::int64_t written() const { return written_.load(); }
  /// Writes the rows in order up to the first missing index (later ones are dropped), renames the
  /// CSV, writes summary.json (also returned).
  nlohmann::json Finish(const RunInfo& info);

 private:
  void Write(const RunRecord& r);  // with mu_ held

  const SweepPlan& plan_;
  std::filesystem::path dir_;
  std::FILE* csv_ = nullptr;
  std::mutex mu_;
  std::map<std::int64_t, RunRecord> pending_;
  std::int64_t next_ = 0;
  std::atomic<std::int64_t> written_{0};
  // Statistics over the written rows.
  std::int64_t ok_ = 0, fell_ = 0, error_ = 0, in_lanes_ = 0, steps_ = 0;
  std::vector<double> fall_times_;
  std::vector<std::vector<double>> values_;  // per metric, finite values
  std::vector<std::int64_t> nan_counts_;     // per metric, NaN values (e.g. never settled)
  std::vector<std::pair<std::int64_t, std::string>> first_errors_;
};

/// Quantile q in [0, 1] of sorted values, linear interpolation between order statistics.
double Quantile(const std::vector<double>& sorted, double q);

/// Calls fn(i) for i = 0..n-1 on `threads` threads (0: hardware_concurrency), indices handed out
/// in increasing order; stops handing out new indices once *stop is true (runs in flight finish).
/// `tick` (optional) is called about every `tick_interval` s on the calling thread while it waits.
/// Returns how many indices were handed out (all of them finished).
std::int64_t ParallelFor(std::int64_t n, int threads, const std::function<void(std::int64_t)>& fn,
                         const std::atomic<bool>* stop = nullptr, const std::function<void()>& tick = {},
                         double tick_interval = 0.5);

/// For processes that run many simulations (the sweep commands call it once at start): asks
/// glibc's malloc to keep freed memory instead of returning it to the system. Otherwise the
/// recorded samples of a batch of runs (a few MB) are mmapped and unmapped for every batch, and
/// each of their pages faults in anew (measured: 90,000 page faults and 20 % of the time of a
/// sweep of 800 ten-second runs). No effect without glibc.
void KeepFreedMemory();

/// Resolves a thread count: 0 means std::thread::hardware_concurrency() (at least 1).
int ThreadCount(int requested);

struct SweepRunOptions {
  int threads = 0;                        ///< 0: every core
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to stop cleanly
  /// Progress callback (done, total, elapsed seconds), about twice a second.
  std::function<void(std::int64_t, std::int64_t, double)> progress;
};

/// Runs the plan on a thread pool into DIR. Returns summary.json's content.
nlohmann::json RunSweep(const SweepPlan& plan, const std::filesystem::path& dir,
                        const SweepRunOptions& options);

}  // namespace twip::sweep
