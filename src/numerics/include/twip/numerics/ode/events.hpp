// Output sampling and zero-crossing events on accepted steps (StepSampler), with the root finder
// that locates a crossing on a step's dense output. Shared by both methods of SolveOde and by the
// closed loop's SIMD lanes (sim/closed_loop_lanes.cpp), which hand it one lane's step.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "twip/numerics/ode/types.hpp"

namespace twip::numerics {

namespace detail {

/// Illinois (modified regula falsi) on [a, b], where ga and gb have strictly opposite signs.
/// Returns the bracket end on gb's side once the bracket is below 1e-12*max(1,|t|) or after 60
/// iterations, so g has crossed at the returned time.
template <class G>
double FindCrossing(const G& g, double a, double b, double ga, double gb) {
  int side = 0;
  for (int it = 0; it < 60 && b - a > 1e-12 * std::max(1.0, std::abs(b)); ++it) {
    double c = (a * gb - b * ga) / (gb - ga);
    if (!(c > a && c < b)) c = 0.5 * (a + b);  // rounding at a tiny bracket
    const double gc = g(c);
    if (gc == 0) return c;
    if ((gc > 0) == (gb > 0)) {
      b = c;
      gb = gc;
      if (side == -1) ga *= 0.5;  // same end retained twice: halve it to keep both ends moving
      side = -1;
    } else {
      a = c;
      ga = gc;
      if (side == +1) gb *= 0.5;
      side = +1;
    }
  }
  return b;
}

/// Does g going from g_old to g_new over a step count as a crossing in `direction`? A start at
/// exactly 0 does not (that zero was at t0 or was already reported at the previous step's end).
inline bool IsCrossing(double g_old, double g_new, int direction) {
  const bool up = g_old < 0 && g_new >= 0;
  const bool down = g_old > 0 && g_new <= 0;
  return direction > 0 ? up : direction < 0 ? down : (up || down);
}

}  // namespace detail

/// Output sampling and event detection on the accepted steps of a solve from (t0, x0): output
/// times go to observer(t, const Vec<N>& x) once each, in order; events are checked at every step
/// end and located on the step's dense output (SolveOde's documentation has the rules).
template <int N, class Observer>
class StepSampler {
 public:
  StepSampler(std::span<const double> output_times, Observer& observer,
              std::span<const OdeEvent<N>> events, double t0, const Vec<N>& x0)
      : out_(output_times), observer_(observer), events_(events) {
    g_old_.resize(events.size());
    g_new_.resize(events.size());
    pending_.reserve(events.size());
    for (std::size_t i = 0; i < events.size(); ++i) g_old_[i] = events[i].g(t0, x0);
    for (; next_ < out_.size() && out_[next_] <= t0; ++next_) observer_(t0, x0);  // == t0
  }

  /// Whether OnStep has anything to do for a step ending at t_new [s] (an event to watch, an
  /// output time reached): the solvers skip the call otherwise (most steps of a run without
  /// output).
  bool Wants(double t_new) const {
    return !events_.empty() || (next_ < out_.size() && out_[next_] <= t_new);
  }

  /// Whether OnStep for the step ending at (t_new, x_new) will evaluate the step's dense output
  /// anywhere but at its ends: an event crossing inside it, or an output time before t_new (the
  /// dense output at t_new is x_new). Evaluates the events at x_new for the OnStep of the same
  /// step, which must follow. An RK4 solve's last step computes its end slope (needed only by the
  /// dense output) only then.
  bool NeedsInterior(double t_new, const Vec<N>& x_new) {
    EvaluateEvents(t_new, x_new);
    for (std::size_t i = 0; i < events_.size(); ++i)
      if (g_new_[i] != 0 && detail::IsCrossing(g_old_[i], g_new_[i], events_[i].direction))
        return true;
    return next_ < out_.size() && out_[next_] < t_new;
  }

  /// Handles the accepted step (t_old, t_new] [s] whose dense output is `interp(t, out)`: records
  /// its events in result.events and samples its output times. Returns true if a terminal event
  /// fired; then result is ended there (kTerminalEvent, t_final/x_final the event's point).
  template <class Interp>
  bool OnStep(double t_old, double t_new, const Vec<N>& x_new, const Interp& interp,
              OdeResult<N>& result) {
    double t_limit = t_new;
    bool stop = false;
    if (!events_.empty()) {
      if (!g_new_fresh_) EvaluateEvents(t_new, x_new);  // unless NeedsInterior did, for this step
      g_new_fresh_ = false;
      pending_.clear();
      for (std::size_t i = 0; i < events_.size(); ++i) {
        const double gn = g_new_[i];
        if (!detail::IsCrossing(g_old_[i], gn, events_[i].direction)) continue;
        double tr = t_new;
        if (gn != 0) {
          const auto& g = events_[i].g;
          tr = detail::FindCrossing(
              [&](double t) {
                interp(t, x_tmp_);
                return g(t, x_tmp_);
              },
              t_old, t_new, g_old_[i], gn);
        }
        pending_.emplace_back(tr, i);
      }
      std::swap(g_old_, g_new_);
      std::sort(pending_.begin(), pending_.end());
      for (const auto& [tr, i] : pending_) {
        interp(tr, x_tmp_);
        result.events.push_back({i, events_[i].name, tr, x_tmp_});
        if (events_[i].terminal) {
          stop = true;
          t_limit = tr;
          break;  // the earliest terminal event wins; later crossings never happened
        }
      }
    }
    while (next_ < out_.size() && out_[next_] <= t_limit) {
      interp(out_[next_], x_tmp_);
      observer_(out_[next_], std::as_const(x_tmp_));
      ++next_;
    }
    if (stop) {
      const EventHit<N>& e = result.events.back();
      detail::EndAt(result, OdeStatus::kTerminalEvent, e.t, e.x,
                    "terminal event '" + e.name + "'" + detail::AtTime(e.t));
    }
    return stop;
  }

 private:
  void EvaluateEvents(double t_new, const Vec<N>& x_new) {
    for (std::size_t i = 0; i < events_.size(); ++i) g_new_[i] = events_[i].g(t_new, x_new);
    g_new_fresh_ = true;
  }

  std::span<const double> out_;
  Observer& observer_;
  std::span<const OdeEvent<N>> events_;
  std::size_t next_ = 0;
  std::vector<double> g_old_, g_new_;
  bool g_new_fresh_ = false;  // g_new_ holds this step's values (NeedsInterior, then OnStep)
  std::vector<std::pair<double, std::size_t>> pending_;
  Vec<N> x_tmp_;
};

}  // namespace twip::numerics
