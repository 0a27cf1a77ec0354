// The plan of a sweep: the validated sweep file, the base scenario and the metric columns, and
// how run i is set up, simulated and turned into its record (the CSV row).
//
// Run(i) applies run i's overrides to the base scenario, parsed once (so every field is
// validated with the scenario parser's normal errors), and simulates it. The plan holds no
// mutable state: any thread or MPI rank can run any index and gets the same bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "twip/scenario/scenario.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sweep/metrics.hpp"
#include "twip/sweep/record.hpp"
#include "twip/sweep/sweep_file.hpp"
#include "twip/sweep/value.hpp"

namespace twip::sweep {

class SweepPlan {
 public:
  /// Loads the base scenario (it must have a [controller]), checks it and [sweep.metrics], and
  /// finds the metric columns with a probe run of one output step. Throws
  /// scenario::ScenarioError naming the sweep file (or the scenario file) and line.
  explicit SweepPlan(SweepSpec spec);

  const SweepSpec& spec() const { return spec_; }
  /// How many runs the sweep has: the file's, or SetRuns'.
  std::int64_t runs() const { return runs_; }
  /// --runs N: a Monte Carlo sweep runs N samples (0..N-1, whatever [sweep] runs says); a grid its
  /// first N points (N <= the grid size). Throws std::invalid_argument otherwise.
  void SetRuns(std::int64_t n);
  /// The metric columns, in CSV order ([sweep.metrics] include, or every metric of the run).
  const std::vector<Metric>& metrics() const { return metrics_; }
  /// The base scenario file's text, as read.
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
  RunRecord MakeRecord(const Prepared& p, const sim::SimulationResult* res,
                       std::string error) const;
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

}  // namespace twip::sweep
