// How far apart two runs of the same scenario end up (e.g. the paper's MM against its CM).
#pragma once

#include "twip/analysis/path.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::analysis {

struct RunComparison {
  std::size_t samples = 0;              ///< common output times compared
  double t_end = 0;                     ///< last common time [s]
  double final_distance = 0;            ///< |p_a - p_b| of the axle midpoints at t_end [m]
  double max_distance = 0;              ///< max over time of |p_a(t) - p_b(t)| [m]
  double t_max_distance = 0;            ///< when it occurs [s]
  double rms_distance = 0;              ///< RMS over time [m]
  double final_heading_difference = 0;  ///< theta_a - theta_b at t_end [rad]
  double max_pitch_difference = 0;      ///< max |gamma_a - gamma_b| [rad]
  CircleFit path_a, path_b;             ///< circle through each x-y path
};

/// Compares the samples the two runs share (same output times, up to the shorter run).
RunComparison CompareRuns(const sim::SimulationResult& a, const sim::SimulationResult& b);

}  // namespace twip::analysis
