// twip_mpi_sweep: `twip sweep` across MPI ranks. Rank r runs the indices i = r, r + size, ...
// and sends each record to rank 0, which also runs its own share, collects the records in a
// reorder buffer and writes the same DIR/runs.csv, byte for byte, as `twip sweep` (each run's
// sample depends only on (seed, i)). One run at a time per rank: start one rank per core.
//
//   mpirun -np N [--hostfile H] build/twip_mpi_sweep SWEEP_FILE [-o DIR] [--runs N]
//          [--no-lanes] [-q]
#include <mpi.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "keep_freed_memory.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sweep/sweep.hpp"
#include "validators.hpp"

namespace {

constexpr int kTagRecord = 1;

// True on every rank when any rank passes false; `message` of the first failing rank is printed
// by rank 0 (rank 0's own message when it failed).
bool AllOk(bool ok, const std::string& message, int rank) {
  int mine = ok ? 0 : 1, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (any == 0) return true;
  // Rank 0 prints its own message, or that of the lowest failing rank.
  int first = ok ? 1 << 30 : rank, lowest = 0;
  MPI_Allreduce(&first, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (lowest != 0) {
    if (rank == lowest) {
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, 2, MPI_COMM_WORLD);
    } else if (rank == 0) {
      MPI_Status st;
      MPI_Probe(lowest, 2, MPI_COMM_WORLD, &st);
      int n = 0;
      MPI_Get_count(&st, MPI_CHAR, &n);
      std::string m(static_cast<std::size_t>(n), '\0');
      MPI_Recv(m.data(), n, MPI_CHAR, lowest, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::cerr << "twip_mpi_sweep: error (rank " << lowest << "): " << m << "\n";
    }
  } else if (rank == 0) {
    std::cerr << "twip_mpi_sweep: error: " << message << "\n";
  }
  return false;
}

twip::sweep::RunRecord Receive(int source) {
  MPI_Status st;
  MPI_Probe(source, kTagRecord, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string bytes(static_cast<std::size_t>(n), '\0');
  MPI_Recv(bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, kTagRecord, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return twip::sweep::Deserialize(bytes);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);

  CLI::App app{"twip_mpi_sweep: a twip sweep across MPI ranks (same runs.csv as `twip sweep`)"};
  std::string file, out;
  long long runs = 0;
  bool quiet = false;
  bool no_lanes = false;
  app.add_option("sweep_file", file, "sweep file (TOML)")->required();
  app.add_option("-o,--output", out, "output folder (default: results/SWEEP_STEM)");
  app.add_option("--runs", runs, "run only N runs (as twip sweep --runs)")
      ->check(twip::cli::WholeNumberAtLeast(1));
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  app.add_flag("--no-lanes", no_lanes, "simulate every run on its own (as twip sweep --no-lanes)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = rank == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    MPI_Finalize();
    return rc == 0 ? 0 : 2;
  }

  // Every rank validates the sweep itself (on a cluster the files must be readable on each node).
  std::unique_ptr<twip::sweep::SweepPlan> plan;
  std::string error;
  try {
    plan = std::make_unique<twip::sweep::SweepPlan>(twip::sweep::LoadSweep(file));
    if (runs != 0) plan->SetRuns(runs);
    plan->SetLanes(!no_lanes);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!AllOk(error.empty(), error, rank)) {
    MPI_Finalize();
    return 2;
  }
  const std::filesystem::path dir =
      out.empty() ? std::filesystem::path("results") / std::filesystem::path(file).stem()
                  : std::filesystem::path(out);

  std::unique_ptr<twip::sweep::SweepWriter> writer;
  if (rank == 0) {
    try {
      writer = std::make_unique<twip::sweep::SweepWriter>(*plan, dir);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (!AllOk(error.empty(), error, rank)) {
    MPI_Finalize();
    return 1;
  }

  twip::cli::KeepFreedMemory();
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t n = plan->runs();
  if (rank == 0) {
    const bool tty = !quiet && isatty(STDERR_FILENO);
    auto last = t0;
    const auto progress = [&](bool force) {
      const auto now = std::chrono::steady_clock::now();
      if (!tty || (!force && now - last < std::chrono::milliseconds(500))) return;
      last = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      const double rate = el > 0 ? static_cast<double>(writer->written()) / el : 0;
      std::fprintf(stderr, "\r%lld/%lld runs  %.1f runs/s  %.0f s left   ",
                   static_cast<long long>(writer->written()), static_cast<long long>(n), rate,
                   rate > 0 ? static_cast<double>(n - writer->written()) / rate : 0.0);
      std::fflush(stderr);
    };
    // Rank r runs the groups g = r, r + size, ... (SweepPlan::RunGroup: up to 8 runs in
    // SIMD lanes).
    const std::int64_t groups = plan->groups();
    const std::int64_t group_size = twip::sweep::SweepPlan::kGroupSize;
    std::int64_t own = 0;
    for (std::int64_t g = 0; g < groups; g += size) own += std::min(group_size, n - g * group_size);
    std::int64_t expected = n - own, received = 0;
    for (std::int64_t g = 0; g < groups; g += size) {
      for (twip::sweep::RunRecord& r : plan->RunGroup(g)) writer->Add(std::move(r));
      // Collect whatever arrived meanwhile, so the reorder buffer stays small.
      for (int flag = 1; flag;) {
        MPI_Iprobe(MPI_ANY_SOURCE, kTagRecord, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
        if (flag) writer->Add(Receive(MPI_ANY_SOURCE)), ++received;
      }
      progress(false);
    }
    for (; received < expected; ++received) {
      writer->Add(Receive(MPI_ANY_SOURCE));
      progress(false);
    }
    progress(true);
    if (tty) std::fputs("\n", stderr);
    twip::sweep::RunInfo info;
    info.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    info.interrupted = writer->written() < n;
    info.parallelism = "mpi";
    info.workers = size;
    int rc = 0;
    try {
      const nlohmann::json s = writer->Finish(info);
      if (!quiet) {
        const auto& r = s["runs"];
        std::printf(
            "%s: %lld runs (ok %lld, fell %lld, error %lld) in %.3f s, %.1f runs/s on %d ranks\n"
            "  written to %s/\n",
            file.c_str(), r["finished"].get<long long>(), r["ok"].get<long long>(),
            r["fell"].get<long long>(), r["error"].get<long long>(), info.wall_time,
            s["runs_per_second"].is_null() ? 0.0 : s["runs_per_second"].get<double>(), size,
            dir.string().c_str());
      }
    } catch (const std::exception& e) {
      std::cerr << "twip_mpi_sweep: error: " << e.what() << "\n";
      rc = 1;
    }
    MPI_Finalize();
    return rc;
  }
  for (std::int64_t g = rank; g < plan->groups(); g += size) {
    for (const twip::sweep::RunRecord& r : plan->RunGroup(g)) {
      const std::string bytes = twip::sweep::Serialize(r);
      MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kTagRecord,
               MPI_COMM_WORLD);
    }
  }
  MPI_Finalize();
  return 0;
}
