// SolveOde: integration over an interval with output times, events and breakpoints, by classic
// RK4 (detail::SolveRk4) or Dormand-Prince 5(4) (detail::SolveDopri54).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "twip/numerics/fpu.hpp"
#include "twip/numerics/ode/dense_output.hpp"
#include "twip/numerics/ode/dopri54.hpp"
#include "twip/numerics/ode/events.hpp"
#include "twip/numerics/ode/rk4.hpp"
#include "twip/numerics/ode/types.hpp"

namespace twip::numerics {

namespace detail {

/// Throws std::invalid_argument unless SolveOde's arguments are consistent (its documentation).
template <int N>
void CheckOdeArguments(double t0, double t1, const OdeOptions& options,
                       std::span<const double> output_times, std::span<const OdeEvent<N>> events,
                       std::span<const double> breakpoints) {
  if (!(std::isfinite(t0) && std::isfinite(t1) && t1 >= t0))
    throw std::invalid_argument("SolveOde: need finite t0 <= t1");
  if (!std::is_sorted(output_times.begin(), output_times.end()) ||
      (!output_times.empty() && (output_times.front() < t0 || output_times.back() > t1)))
    throw std::invalid_argument("SolveOde: output_times must be ascending and within [t0, t1]");
  if (!std::is_sorted(breakpoints.begin(), breakpoints.end()))
    throw std::invalid_argument("SolveOde: breakpoints must be ascending");
  for (const auto& e : events)
    if (!e.g) throw std::invalid_argument("SolveOde: event '" + e.name + "' has no g");
  if (options.method == Method::kRk4 && !(options.step > 0 && std::isfinite(options.step)))
    throw std::invalid_argument("SolveOde: RK4 needs a finite step > 0");
  if (options.method == Method::kDormandPrince54 &&
      !(options.rtol >= 0 && options.atol > 0 && options.step >= 0 && options.max_step > 0 &&
        options.min_step >= 0))
    throw std::invalid_argument(
        "SolveOde: DP54 needs rtol >= 0, atol > 0, step >= 0, max_step > 0");
}

/// The breakpoints strictly inside (t0, t1), duplicates dropped, passed as the solve goes.
class Breakpoints {
 public:
  /// `ascending` [s], as SolveOde takes them.
  Breakpoints(std::span<const double> ascending, double t0, double t1)
      : next_(std::upper_bound(ascending.begin(), ascending.end(), t0)),
        end_(std::lower_bound(next_, ascending.end(), t1)),
        t1_(t1) {}

  /// Where the current segment ends: the next breakpoint, or t1 [s].
  double NextStop() const { return next_ != end_ ? *next_ : t1_; }
  /// Passes the breakpoints at or before t [s].
  void PassTo(double t) {
    while (next_ != end_ && *next_ <= t) ++next_;
  }

 private:
  std::span<const double>::iterator next_, end_;
  double t1_;
};

/// SolveOde's RK4 from (t0, x0) to t1 > t0 [s], by the rules of ode/rk4.hpp, into `result`
/// (which holds t0, x0 on entry).
template <int N, class F, class Sampler>
void SolveRk4(F& f, double t0, double t1, const Vec<N>& x0, const OdeOptions& options,
              Breakpoints& bp, Sampler& sampler, OdeResult<N>& result) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  OdeStats& stats = result.stats;
  const double h = options.step;
  // The step's start and end in two buffers, swapped by index (no copies per step); the
  // result's final point is written where the solve returns.
  std::array<Vec<N>, 2> xb{x0, x0}, fb;
  int cur = 0;
  f(t0, x0, fb[0]);
  CountRk4Slope(stats);
  if (!fb[0].allFinite()) return EndAtNonFiniteStart(result, t0, x0, NonFiniteStart::kSlope);
  double t = t0;
  double seg_start = t0;
  long k = 0;
  while (t < t1) {
    if (stats.steps_accepted >= options.max_steps)
      return EndAt(result, OdeStatus::kTooManySteps, t, xb[cur], "max_steps reached" + AtTime(t));
    const double stop = bp.NextStop();
    const Rk4StepEnd end = NextRk4StepEnd(seg_start, k, h, stop);
    const double t_new = end.t;
    const bool at_bp = end.land && stop < t1;
    const double t_end_eval = at_bp ? std::nextafter(stop, -kInf) : t_new;
    const Vec<N>& x_start = xb[cur];
    const Vec<N>& f_start = fb[cur];
    Vec<N>& x_end = xb[1 - cur];
    Vec<N>& f_end = fb[1 - cur];
    if (end.land && !at_bp) {
      // The solve's last step: f at its end is the next step's first stage and the Hermite end
      // slope; there is no next step, so only an output time or an event inside this step
      // needs it (a closed loop's segment would throw it away: its next one has new inputs).
      Rk4StepFromSlope(f, t, x_start, f_start, t_new - t, t_end_eval, x_end);
      CountRk4Stages(stats, false);
      if (!AllFinite(x_end, x_end)) return EndAtNonFiniteStep(result, t, x_start);
      if (sampler.Wants(t_new) && sampler.NeedsInterior(t_new, x_end)) {
        f(t_end_eval, x_end, f_end);
        CountRk4Slope(stats);
        if (!AllFinite(f_end, f_end)) return EndAtNonFiniteStep(result, t, x_start);
      }
    } else {
      // Also f at the new point: the Hermite end slope and the next step's first stage.
      Rk4StepWithSlope(f, t, x_start, f_start, t_new - t, t_end_eval, x_end, f_end);
      CountRk4Stages(stats, true);  // here, not in each call of f: one add per step
      if (!AllFinite(x_end, f_end)) return EndAtNonFiniteStep(result, t, x_start);
    }
    CountAcceptedStep(stats, t_new - t);
    const double t_start = t;
    t = t_new;
    cur = 1 - cur;
    if (sampler.Wants(t_new)) {  // every step when there are events: the ends by reference
      const auto step = [&](double tt, Vec<N>& out) {
        HermiteValue(t_start, t_new, x_start, f_start, x_end, f_end, tt, out);
      };
      if (sampler.OnStep(t_start, t_new, x_end, step, result)) return;
    }
    if (end.land) {
      seg_start = t;
      k = 0;
      if (at_bp) {
        bp.PassTo(t);
        f(std::nextafter(t, kInf), xb[cur], fb[cur]);  // restart: right limit of f
        CountRk4Slope(stats);
        if (!fb[cur].allFinite())
          return EndAt(result, OdeStatus::kNonFinite, t, xb[cur],
                       "non-finite f after breakpoint" + AtTime(t));
      }
    } else {
      ++k;
    }
  }
  EndAt(result, OdeStatus::kCompleted, t, xb[cur], "");
}

/// SolveOde's Dormand-Prince 5(4) from (t0, x0) to t1 > t0 [s], with dopri5's step-size control,
/// into `result` (which holds t0, x0 on entry).
template <int N, class F, class Sampler>
void SolveDopri54(F& f, double t0, double t1, const Vec<N>& x0, const OdeOptions& options,
                  Breakpoints& bp, Sampler& sampler, OdeResult<N>& result) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kSafety = 0.9;
  constexpr double kBeta = 0.04;                   // PI (Lund) stabilisation
  constexpr double kExpo = 0.2 - kBeta * 0.75;     // 1/5 - 0.75 beta
  constexpr double kFacMin = 0.2, kFacMax = 10.0;  // bounds of h_new/h
  OdeStats& stats = result.stats;
  auto rhs = [&](double t, const Vec<N>& x, Vec<N>& dxdt) {
    ++stats.rhs_evaluations;
    f(t, x, dxdt);
  };
  DormandPrince54<N> dp(options.rtol, options.atol);
  dp.Reset(rhs, t0, x0);
  if (!dp.dxdt().allFinite()) return EndAtNonFiniteStart(result, t0, x0, NonFiniteStart::kSlope);
  double t = t0;
  auto hmax_to = [&](double stop) { return std::min(options.max_step, stop - t); };

  double h = options.step;
  if (h == 0) {
    // Hairer's starting step (Solving ODEs I, sec. II.4), in the norm of the error test.
    const Vec<N> sk = (options.atol + options.rtol * x0.array().abs()).matrix();
    auto norm = [&](const Vec<N>& v) {
      return std::sqrt((v.array() / sk.array()).square().sum() / N);
    };
    const Vec<N>& f0 = dp.dxdt();
    const double d0 = norm(x0), d1 = norm(f0);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, hmax_to(bp.NextStop()));
    const Vec<N> x1 = x0 + h0 * f0;
    Vec<N> f1;
    rhs(t0 + h0, x1, f1);
    const double d2 = norm(f1 - f0) / h0;
    const double dm = std::max(d1, d2);
    const double h1 = (dm <= 1e-15 || !std::isfinite(dm)) ? std::max(1e-6, h0 * 1e-3)
                                                          : std::pow(0.01 / dm, 1.0 / 5);
    h = std::min(100 * h0, h1);
  }
  h = std::min(h, options.max_step);

  const double kLogFacoldMin = std::log(1e-4);
  double log_facold = kLogFacoldMin;  // log of dopri5's facold
  bool rejected = false;
  bool last_nonfinite = false;
  while (true) {
    if (stats.steps_accepted + stats.steps_rejected >= options.max_steps)
      return End(result, OdeStatus::kTooManySteps, "max_steps reached" + AtTime(t));
    if (h < options.min_step)
      return last_nonfinite
                 ? End(result, OdeStatus::kNonFinite,
                       "non-finite state or f, step below min_step" + AtTime(t))
                 : End(result, OdeStatus::kStepTooSmall, "step size below min_step" + AtTime(t));
    const double stop = bp.NextStop();
    const bool land = t + 1.01 * h >= stop;  // as dopri5: no sliver step before the stop
    const double t_new = land ? stop : t + h;
    if (!(t_new > t))
      return End(result, OdeStatus::kStepTooSmall, "step below the resolution of t" + AtTime(t));
    const bool at_bp = land && stop < t1;
    // f itself, its 6 calls counted once per trial step, as RK4 does: a counter in memory
    // incremented in each inlined call slowed the step down.
    const double err = dp.TryStepTo(f, t_new, at_bp ? std::nextafter(stop, -kInf) : t_new);
    stats.rhs_evaluations += 6;
    const double hh = t_new - t;

    if (!std::isfinite(err)) {  // overflow or NaN in a stage: retreat as far as allowed
      ++stats.steps_rejected;
      last_nonfinite = true;
      rejected = true;
      h = hh * kFacMin;
      continue;
    }
    // dopri5's err^expo1 and facold^beta, as exponentials of logarithms: one log per step (the
    // old one is kept) and one exp, instead of two pow calls.
    const double log_err = std::log(err);  // -inf for err = 0: fac = 0, as pow gives
    if (err > 1) {
      const double fac11 = std::exp(kExpo * log_err);
      ++stats.steps_rejected;
      last_nonfinite = false;
      rejected = true;
      h = hh / std::min(1.0 / kFacMin, fac11 / kSafety);
      continue;
    }
    // Accepted.
    double fac = std::exp(kExpo * log_err - kBeta * log_facold);  // fac11 / facold^beta
    fac = std::clamp(fac / kSafety, 1.0 / kFacMax, 1.0 / kFacMin);
    double h_new = hh / fac;
    if (land) h_new = std::max(h_new, h);  // a step cut short by a stop says little about h
    if (rejected) h_new = std::min(h_new, hh);
    log_facold = std::max(log_err, kLogFacoldMin);  // facold = max(err, 1e-4)
    rejected = false;
    last_nonfinite = false;

    dp.Accept();
    CountAcceptedStep(stats, hh);
    t = t_new;
    result.t_final = t;
    result.x_final = dp.x();
    auto interp = [&dp](double tt, Vec<N>& out) { dp.Interpolate(tt, out); };
    if (sampler.Wants(t) && sampler.OnStep(dp.t_prev(), t, dp.x(), interp, result)) return;
    if (t >= t1) return End(result, OdeStatus::kCompleted, "");
    if (at_bp) {
      bp.PassTo(t);
      const Vec<N> x_bp = dp.x();
      dp.Reset(rhs, t, x_bp, std::nextafter(t, kInf));  // restart: right limit of f
    }
    h = std::min(h_new, options.max_step);
  }
}

}  // namespace detail

/// Integrates dx/dt = f(t, x) from t0 to t1 >= t0 [s], starting at x0.
///
/// f(double t, const Vec<N>& x, Vec<N>& dxdt) writes the derivative. `output_times` (ascending,
/// within [t0, t1]) are sampled from the dense output and passed to observer(t, const Vec<N>& x)
/// once each, in order, up to t1 or the terminal event time (inclusive); sampling never changes
/// the steps. `events` are checked at every accepted step end; a sign change (respecting
/// `direction`) is located on the dense output; of several in one step the earliest terminal one
/// ends the solve (x_final = dense output there) and the non-terminal ones up to it are recorded.
/// Crossings that start and end inside a single step (an even number of sign changes) are not
/// seen; limit max_step if that matters. A zero of g at t0 is not an event.
/// `breakpoints` (ascending; those outside (t0, t1) are ignored) are discontinuities of f: a step
/// lands exactly on each and the method restarts there (fresh f, no FSAL reuse across it). f is
/// never evaluated at a breakpoint itself: the step ending there evaluates its last stage(s) at
/// the double just below it and the restart at the double just above, so f sees its left and
/// right limits whether it switches on `t < tb` or `t <= tb`.
/// RK4 evaluates f at the end of each step (the next step's first stage), except at the end of
/// the last: there only if an output time or an event crossing inside that step needs the dense
/// output (so a non-finite f at t1 alone is not an error; the state at t1 is checked).
/// Throws std::invalid_argument on inconsistent arguments (t1 < t0, unsorted or out-of-range
/// output times, unsorted breakpoints, an event without g, bad options).
template <int N, class F, class Observer>
OdeResult<N> SolveOde(F&& f, double t0, double t1, const Vec<N>& x0, const OdeOptions& options,
                      std::span<const double> output_times, Observer&& observer,
                      std::type_identity_t<std::span<const OdeEvent<N>>> events = {},
                      std::span<const double> breakpoints = {}) {
  static_assert(N > 0, "fixed-size states only");
  const ScopedFlushDenormals flush_denormals;  // a decaying state would pass through subnormals
  detail::CheckOdeArguments<N>(t0, t1, options, output_times, events, breakpoints);
  OdeResult<N> result;
  result.t_final = t0;
  result.x_final = x0;
  if (!x0.allFinite()) {
    EndAtNonFiniteStart(result, t0, x0, NonFiniteStart::kState);
    return result;
  }
  StepSampler<N, std::remove_reference_t<Observer>> sampler(output_times, observer, events, t0, x0);
  if (t1 == t0) return result;
  detail::Breakpoints bp(breakpoints, t0, t1);
  if (options.method == Method::kRk4)
    detail::SolveRk4(f, t0, t1, x0, options, bp, sampler, result);
  else
    detail::SolveDopri54(f, t0, t1, x0, options, bp, sampler, result);
  return result;
}

/// SolveOde without output sampling (only the final state, events and statistics).
template <int N, class F>
OdeResult<N> SolveOde(F&& f, double t0, double t1, const Vec<N>& x0, const OdeOptions& options,
                      std::type_identity_t<std::span<const OdeEvent<N>>> events = {},
                      std::span<const double> breakpoints = {}) {
  return SolveOde<N>(std::forward<F>(f), t0, t1, x0, options, std::span<const double>{},
                     NoObserver{}, events, breakpoints);
}

}  // namespace twip::numerics
