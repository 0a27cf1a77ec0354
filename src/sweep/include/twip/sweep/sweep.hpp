// Parameter sweeps: one closed-loop run per sample of a sweep file, rows streamed in index order.
//
// The pieces, each in its own header (all included here):
//   sweep_file.hpp  the sweep file: format, parser, SweepSpec
//   sampler.hpp     the values of run i (grid points, Monte Carlo draws; random.hpp, value.hpp)
//   plan.hpp        SweepPlan: the base scenario, the metric columns, run i's record
//   metrics.hpp     the metric columns of a closed-loop run
//   record.hpp      RunRecord, and as bytes for MPI
//   writer.hpp      SweepWriter: runs.csv in index order, summary.json
//   statistics.hpp  quantiles
// RunSweep (below) runs a plan on a std::thread pool; twip_mpi_sweep runs the same plan across
// MPI ranks and feeds rank 0's writer, so both write the same bytes.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "twip/sweep/metrics.hpp"
#include "twip/sweep/plan.hpp"
#include "twip/sweep/record.hpp"
#include "twip/sweep/sampler.hpp"
#include "twip/sweep/statistics.hpp"
#include "twip/sweep/sweep_file.hpp"
#include "twip/sweep/writer.hpp"

namespace twip::sweep {

struct SweepRunOptions {
  int threads = 0;                          ///< 0: every core
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to stop cleanly
  /// Progress callback (done, total, elapsed seconds), about twice a second.
  std::function<void(std::int64_t, std::int64_t, double)> progress;
};

/// Runs the plan on a thread pool into DIR (SweepWriter: runs.csv, summary.json, the copies of
/// the sweep file and the base scenario). Returns summary.json's content. Throws
/// std::runtime_error when DIR or a file in it cannot be written.
nlohmann::json RunSweep(const SweepPlan& plan, const std::filesystem::path& dir,
                        const SweepRunOptions& options);

}  // namespace twip::sweep
