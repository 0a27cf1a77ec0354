#include "twip/sim/input.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace twip::sim {

InputValues InputSignal::At(double t) const {
  switch (kind) {
    case Kind::kConstant:
      return {value1, value2};
    case Kind::kStep:
      return t < t_step ? InputValues{before1, before2} : InputValues{value1, value2};
    case Kind::kSeries:
      break;
  }
  if (times.empty()) return {};  // not produced by the parser; zero input is the safe reading
  if (t <= times.front()) return {series1.front(), series2.front()};
  if (t >= times.back()) return {series1.back(), series2.back()};
  // times[i] <= t < times[i + 1]; both exist because of the two clamps above.
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin() - 1);
  if (hold) return {series1[i], series2[i]};
  const double w = (t - times[i]) / (times[i + 1] - times[i]);
  // (1-w)*a + w*b is exact at both ends, unlike a + w*(b-a).
  return {(1 - w) * series1[i] + w * series1[i + 1], (1 - w) * series2[i] + w * series2[i + 1]};
}

std::vector<double> InputSignal::Breakpoints(double t0, double t1) const {
  std::vector<double> out;
  switch (kind) {
    case Kind::kConstant:
      break;
    case Kind::kStep:
      if (t0 < t_step && t_step < t1) out.push_back(t_step);
      break;
    case Kind::kSeries: {
      auto first = std::upper_bound(times.begin(), times.end(), t0);
      auto last = std::lower_bound(first, times.end(), t1);
      out.assign(first, last);
      break;
    }
  }
  return out;
}

double InputSignal::TimeBeyond(double limit, double t0, double t1) const {
  if (!(t1 > t0) || std::isinf(limit)) return 0;
  std::vector<double> pieces{t0};
  for (const double b : Breakpoints(t0, t1)) pieces.push_back(b);
  pieces.push_back(t1);
  const auto beyond = [&](double t) {
    const InputValues v = At(t);
    return std::abs(v.ch1) > limit || std::abs(v.ch2) > limit;
  };
  double total = 0;
  std::vector<double> cuts;
  for (std::size_t k = 0; k + 1 < pieces.size(); ++k) {
    const double a = pieces[k], b = pieces[k + 1];
    // Inside (a, b) each channel is affine: two interior readings give its +-limit crossings,
    // and between consecutive cuts the state (beyond or not) is that of the midpoint.
    const double ta = a + 0.25 * (b - a), tb = a + 0.75 * (b - a);
    const InputValues fa = At(ta), fb = At(tb);
    cuts.assign({a, b});
    for (const auto& [pa, pb] : {std::pair{fa.ch1, fb.ch1}, std::pair{fa.ch2, fb.ch2}}) {
      if (pa == pb) continue;
      for (const double level : {limit, -limit}) {
        const double t = ta + (level - pa) / (pb - pa) * (tb - ta);
        if (a < t && t < b) cuts.push_back(t);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t j = 0; j + 1 < cuts.size(); ++j) {
      if (beyond(0.5 * (cuts[j] + cuts[j + 1]))) total += cuts[j + 1] - cuts[j];
    }
  }
  return total;
}

}  // namespace twip::sim
