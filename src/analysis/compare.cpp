#include "twip/analysis/compare.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace twip::analysis {
namespace {

CircleFit FitPath(const sim::SimulationResult& r, std::size_t n) {
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = r.samples[i].x.x();
    y[i] = r.samples[i].x.y();
  }
  return FitCircle(x, y);
}

}  // namespace

RunComparison CompareRuns(const sim::SimulationResult& a, const sim::SimulationResult& b) {
  RunComparison c;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  c.samples = n;
  if (n == 0) return c;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const sim::Sample& sa = a.samples[i];
    const sim::Sample& sb = b.samples[i];
    const double d = std::hypot(sa.x.x() - sb.x.x(), sa.x.y() - sb.x.y());
    ss += d * d;
    if (d > c.max_distance) {
      c.max_distance = d;
      c.t_max_distance = sa.t;
    }
    c.max_pitch_difference =
        std::max(c.max_pitch_difference, std::abs(sa.x.gamma() - sb.x.gamma()));
  }
  const sim::Sample& la = a.samples[n - 1];
  const sim::Sample& lb = b.samples[n - 1];
  c.t_end = la.t;
  c.final_distance = std::hypot(la.x.x() - lb.x.x(), la.x.y() - lb.x.y());
  c.final_heading_difference = la.x.theta() - lb.x.theta();
  c.rms_distance = std::sqrt(ss / static_cast<double>(n));
  c.path_a = FitPath(a, n);
  c.path_b = FitPath(b, n);
  return c;
}

}  // namespace twip::analysis
