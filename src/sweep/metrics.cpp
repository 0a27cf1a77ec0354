#include "twip/sweep/metrics.hpp"

namespace twip::sweep {

std::vector<std::pair<Metric, double>> ClosedLoopMetrics(const sim::ClosedLoopSummary& s,
                                                         bool voltage) {
  std::vector<std::pair<Metric, double>> m = {
      {{"peak_pitch", "rad"}, s.peak_pitch},
      {{"peak_torque", "N m"}, s.peak_torque},
      {{"saturation_time", "s"}, s.saturation_time},
      {{"energy_drawn", "J"}, s.energy_drawn},
  };
  if (voltage) {
    m.push_back({{"peak_voltage", "V"}, s.peak_voltage});
    m.push_back({{"peak_current", "A"}, s.peak_current});
  }
  for (const sim::TrackingMetric& t : s.tracking) {
    m.push_back({{t.name + "_rms", t.unit}, t.rms});
    m.push_back({{t.name + "_peak", t.unit}, t.peak});
    m.push_back({{t.name + "_final", t.unit}, t.final});
    m.push_back({{t.name + "_settling_time", "s"}, t.settling_time});
    m.push_back({{t.name + "_overshoot", "%"}, t.overshoot});
  }
  return m;
}

}  // namespace twip::sweep
