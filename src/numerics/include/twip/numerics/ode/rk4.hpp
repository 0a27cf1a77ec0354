// Classic RK4: the step, and the rules of an RK4 solve that every driver of these steps shares:
// where a step ends, how steps are counted and what a non-finite step reports. SolveOde's RK4
// (detail::SolveRk4, ode/solve.hpp) and the closed loop's SIMD lanes (sim/closed_loop_lanes.cpp,
// the kernels of sim/batch.cpp) follow them, so that both take the same steps to the bit.
#pragma once

#include <string>

#include "twip/numerics/ode/types.hpp"

namespace twip::numerics {

/// One classic RK4 step of size h [s] from (t, x): exactly 4 evaluations of f, no allocation.
/// x_out may alias x. The stages are fixed-size vectors on the stack; each combination is one
/// Eigen expression evaluated in a single pass without a temporary vector.
template <int N, class F>
TWIP_FLATTEN inline void Rk4Step(F&& f, double t, const Vec<N>& x, double h, Vec<N>& x_out) {
  Vec<N> k1, k2, k3, k4, xs;
  const double h2 = 0.5 * h;
  f(t, x, k1);
  xs.noalias() = x + h2 * k1;
  f(t + h2, xs, k2);
  xs.noalias() = x + h2 * k2;
  f(t + h2, xs, k3);
  xs.noalias() = x + h * k3;
  f(t + h, xs, k4);
  x_out = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
}

/// RK4 with the first stage given (k1 = f(t, x)) and the end stage at t_end_eval: x_out, from 3
/// evaluations. x_out must not alias x, k1. X is a Vec<N>, or a fixed-size vector of Lanes
/// (numerics/lanes.hpp) for several systems at once (sim/batch.hpp).
template <class X, class F>
TWIP_FLATTEN inline void Rk4StepFromSlope(F& f, double t, const X& x, const X& k1, double h,
                                          double t_end_eval, X& x_out) {
  X k2, k3, k4, xs;
  const double h2 = 0.5 * h;
  xs.noalias() = x + h2 * k1;
  f(t + h2, xs, k2);
  xs.noalias() = x + h2 * k2;
  f(t + h2, xs, k3);
  xs.noalias() = x + h * k3;
  f(t_end_eval, xs, k4);
  x_out.noalias() = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
}

/// Rk4StepFromSlope followed by f_out = f(t_end_eval, x_out), the slope at the new point (the
/// Hermite end slope and the next step's first stage): 4 evaluations in one flattened function,
/// so that the last one overlaps with the others. x_out, f_out must not alias x, k1.
template <class X, class F>
TWIP_FLATTEN inline void Rk4StepWithSlope(F& f, double t, const X& x, const X& k1, double h,
                                          double t_end_eval, X& x_out, X& f_out) {
  Rk4StepFromSlope(f, t, x, k1, h, t_end_eval, x_out);
  f(t_end_eval, x_out, f_out);
}

// ---- The rules of an RK4 solve ----
//
// A solve is cut into segments at its breakpoints; on a segment from `start` with step h, step k
// (k = 0, 1, ...) ends at start + (k+1) h, computed so (no drift from summing h). The step that
// reaches the segment's end `stop` lands on it: it is shortened, or stretched by up to 1e-9 h to
// avoid a sliver step. Each step takes f at its start from the step before (FSAL-like) and
// evaluates f at its end for the next, except the last step of the solve: there only if the
// dense output needs the end slope (an output time or an event crossing inside that step).

/// Where an RK4 step ends.
struct Rk4StepEnd {
  double t;   ///< the step's end [s]
  bool land;  ///< it lands on the segment's end
};

/// The end of step k of the segment from `start` [s] to `stop` [s] with step h [s].
inline Rk4StepEnd NextRk4StepEnd(double start, long k, double h, double stop) {
  const double t_new = start + static_cast<double>(k + 1) * h;
  if (t_new >= stop - 1e-9 * h) return {stop, true};
  return {t_new, false};
}

/// Evaluations of f a step makes after its given first stage, without its end slope.
inline constexpr long kRk4Stages = 3;

/// Counts a step's evaluations as it is taken (before its values are checked): kRk4Stages, and
/// its end slope unless the step leaves that out.
inline void CountRk4Stages(OdeStats& s, bool with_end_slope) {
  s.rhs_evaluations += kRk4Stages + (with_end_slope ? 1 : 0);
}

/// Counts one evaluation of f outside a step: at the solve's start, at a restart after a
/// breakpoint, or the end slope a last step left out and its dense output needs.
inline void CountRk4Slope(OdeStats& s) { ++s.rhs_evaluations; }

/// Counts n steps taken with their end slopes and all accepted, of sizes between smallest and
/// largest [s]: the same as CountRk4Stages(s, true) and CountAcceptedStep for each.
inline void CountRk4Steps(OdeStats& s, long n, double smallest, double largest) {
  if (n <= 0) return;
  s.rhs_evaluations += n * (kRk4Stages + 1);
  s.steps_accepted += n;
  s.smallest_step = std::min(s.smallest_step, smallest);
  s.largest_step = std::max(s.largest_step, largest);
}

/// Ends r as an RK4 solve ends at a step whose end state or slope is not finite: kNonFinite at
/// the step's start (t [s], x_start), the last finite point; the step is not counted as
/// accepted.
template <int N>
void EndAtNonFiniteStep(OdeResult<N>& r, double t, const Vec<N>& x_start) {
  detail::EndAt(r, OdeStatus::kNonFinite, t, x_start,
                "non-finite state or f in the step" + detail::AtTime(t));
}

}  // namespace twip::numerics
