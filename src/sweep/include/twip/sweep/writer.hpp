// The sweep's output folder: records taken in any order, written in index order.
//
// A SweepWriter takes the records in any order and writes them in index order (a reorder buffer)
// to DIR/runs.csv.partial, renamed to DIR/runs.csv at the end; DIR/summary.json and the copies
// DIR/sweep.toml and DIR/scenario.toml are written atomically. Threads (RunSweep) and MPI ranks
// (twip_mpi_sweep) feed the same writer, so both write the same bytes.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "twip/sweep/plan.hpp"
#include "twip/sweep/record.hpp"

namespace twip::sweep {

/// How a sweep was run, for summary.json.
struct RunInfo {
  bool interrupted = false;
  double wall_time = 0;     ///< [s]
  std::string parallelism;  ///< "threads" or "mpi"
  int workers = 1;          ///< threads or ranks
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

  /// Takes run r.index's record; writes it, and the pending ones after it, once every earlier
  /// index is written. Ignored after Finish.
  void Add(RunRecord r);
  /// How many rows are in the file (indices 0..written()-1).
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

}  // namespace twip::sweep
