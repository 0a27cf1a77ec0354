// The metric columns of a sweep: what each closed-loop run reports, by name and unit.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "twip/sim/simulate.hpp"

namespace twip::sweep {

struct Metric {
  std::string name;  ///< e.g. "peak_pitch", "pitch_rms"
  std::string unit;  ///< e.g. "rad", "N m", "%"
};

/// The metrics of a closed-loop run, in column order: peak_pitch, peak_torque, saturation_time,
/// energy_drawn, (voltage-driven: peak_voltage, peak_current), then for each tracked quantity
/// Q: Q_rms, Q_peak, Q_final, Q_settling_time, Q_overshoot.
std::vector<std::pair<Metric, double>> ClosedLoopMetrics(const sim::ClosedLoopSummary& s,
                                                         bool voltage);

}  // namespace twip::sweep
