// One run's result as a sweep records it: outcome, metrics and its CSV row; and the same record
// as bytes, for sending it from one MPI rank to another.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace twip::sweep {

enum class Outcome { kOk, kFell, kError };
std::string_view OutcomeName(Outcome o);  ///< "ok", "fell", "error"

/// One run's result.
struct RunRecord {
  std::int64_t index = 0;
  Outcome outcome = Outcome::kError;
  double fall_time = 0;                        ///< when it fell [s]
  std::vector<std::optional<double>> metrics;  ///< the plan's columns; absent for error runs
  std::string message;                         ///< error runs: why
  std::string row;                             ///< the CSV line, ending in '\n'
  /// Simulated in the SIMD lanes of a batch (sim::SimulateClosedLoopLanes).
  bool in_lanes = false;
  std::int64_t steps = 0;  ///< integrator steps the run took (not in the CSV)
};

/// A record as bytes and back (for MPI; both ends run the same binary, so the layout is the
/// host's). Deserialize throws std::runtime_error for truncated bytes.
std::string Serialize(const RunRecord& r);
RunRecord Deserialize(std::string_view bytes);

}  // namespace twip::sweep
