// The vocabulary of the ODE solvers (ode/solve.hpp): state vectors, options, work counters,
// events and results, and the few rules on them that every driver shares (how an accepted step
// is counted, how a solve's end is reported).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

// A step function marked TWIP_FLATTEN inlines the right-hand side it calls (and what that calls),
// so that the stages' sin/cos and divisions overlap across the stages instead of waiting behind
// call boundaries. Only for the step kernels.
#if defined(__GNUC__)
#define TWIP_FLATTEN [[gnu::flatten]]
#else
#define TWIP_FLATTEN
#endif

namespace twip::numerics {

/// A fixed-size column vector of N doubles (the state of an N-dimensional ODE).
template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// Integration method.
enum class Method {
  kRk4,              ///< classic 4th-order Runge-Kutta, fixed step `OdeOptions::step`
  kDormandPrince54,  ///< Dormand-Prince 5(4) with error control (Hairer's DOPRI5)
};

/// Solver settings. Times in the unit of t (for the robot [s]); tolerances are dimensionless
/// (rtol) or in the unit of each state component (atol).
struct OdeOptions {
  Method method = Method::kDormandPrince54;
  /// RK4: the fixed step [s]. DP54: the initial step guess [s]; 0 = automatic (Hairer's
  /// starting-step algorithm, one extra evaluation of f).
  double step = 1e-3;
  /// DP54 relative tolerance on the local error (the norm in ode/dopri54.hpp).
  double rtol = 1e-9;
  /// DP54 absolute tolerance on the local error; must be > 0 (it keeps the norm finite at
  /// x_i = 0).
  double atol = 1e-12;
  /// DP54 largest step [s]. A step that lands on t1 or a breakpoint may be up to 1% longer.
  double max_step = std::numeric_limits<double>::infinity();
  /// DP54: when the controller asks for a step below this [s] the solver stops with
  /// kStepTooSmall (stiffness or a singularity). Steps shortened to land on t1 or a breakpoint
  /// are exempt.
  double min_step = 1e-14;
  /// Largest number of attempted steps (accepted + rejected) before kTooManySteps.
  long max_steps = 100'000'000;
};

/// Work counters of one solve.
struct OdeStats {
  long steps_accepted = 0;
  long steps_rejected = 0;   ///< DP54 only: error-test failures and non-finite trial steps
  long rhs_evaluations = 0;  ///< calls of f, including the starting-step probe and restarts
  double smallest_step = std::numeric_limits<double>::infinity();  ///< accepted steps [s]
  double largest_step = 0;                                         ///< accepted steps [s]
};

/// A zero-crossing event of g(t, x). Cold path: std::function is fine here.
template <int N>
struct OdeEvent {
  std::string name;
  /// The event fires when g changes sign over an accepted step; g's unit is the caller's.
  std::function<double(double t, const Vec<N>& x)> g;
  int direction = 0;     ///< 0: any crossing, +1: only - to +, -1: only + to -
  bool terminal = true;  ///< true: the solve stops at the event; false: it is recorded only
};

/// One located event.
template <int N>
struct EventHit {
  std::size_t index;  ///< position in the `events` span
  std::string name;
  double t;  ///< event time [s]: within 1e-12*max(1,|t|) after the crossing on the interpolant
  Vec<N> x;  ///< dense-output state at t
};

enum class OdeStatus {
  kCompleted,      ///< reached t1
  kTerminalEvent,  ///< a terminal event ended the solve (t_final = event time)
  kStepTooSmall,   ///< DP54 needed a step < min_step, or a step below the resolution of t
  kTooManySteps,   ///< max_steps attempted steps were used up
  kNonFinite,      ///< the state or f became inf/NaN
};

/// Lower-case name of a status, for messages and files.
inline std::string_view OdeStatusName(OdeStatus s) {
  switch (s) {
    case OdeStatus::kCompleted:
      return "completed";
    case OdeStatus::kTerminalEvent:
      return "terminal_event";
    case OdeStatus::kStepTooSmall:
      return "step_too_small";
    case OdeStatus::kTooManySteps:
      return "too_many_steps";
    case OdeStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

/// Outcome of SolveOde. On failure statuses, t_final/x_final is the last accepted state (which
/// is finite, with finite f).
template <int N>
struct OdeResult {
  OdeStatus status = OdeStatus::kCompleted;
  double t_final = 0;  ///< [s]
  Vec<N> x_final = Vec<N>::Zero();
  OdeStats stats;
  std::vector<EventHit<N>> events;  ///< in time order (ties: by index)
  std::string message;              ///< human-readable reason, empty on kCompleted
};

/// An observer that ignores every sample.
struct NoObserver {
  template <class X>
  void operator()(double /*t*/, const X& /*x*/) const {}
};

/// Counts an accepted step of size h [s] (both methods; the lane driver of sim/ too).
inline void CountAcceptedStep(OdeStats& s, double h) {
  ++s.steps_accepted;
  s.smallest_step = std::min(s.smallest_step, h);
  s.largest_step = std::max(s.largest_step, h);
}

/// What a solve found not finite before its first step.
enum class NonFiniteStart {
  kState,  ///< the initial state (f is then not evaluated)
  kSlope,  ///< f at (t0, x0)
};

namespace detail {

/// " at t=<t>" for the messages, with every digit (t may be 1 - 1e-13).
inline std::string AtTime(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, " at t=%.17g", t);
  return buf;
}

/// Whether every entry of a and b is finite: x - x is 0 for finite x and NaN for inf/NaN, and a
/// sum of zeros cannot overflow, so one vectorised sum and one test (Eigen's allFinite tests
/// entry by entry).
template <int N>
inline bool AllFinite(const Vec<N>& a, const Vec<N>& b) {
  return !std::isnan(((a - a) + (b - b)).sum());
}

/// Ends the solve in r with `status` and its reason (empty for kCompleted); t_final and x_final
/// are the caller's.
template <int N>
void End(OdeResult<N>& r, OdeStatus status, std::string message) {
  r.status = status;
  r.message = std::move(message);
}

/// End at the point (t [s], x).
template <int N>
void EndAt(OdeResult<N>& r, OdeStatus status, double t, const Vec<N>& x, std::string message) {
  r.t_final = t;
  r.x_final = x;
  End(r, status, std::move(message));
}

}  // namespace detail

/// Ends r with kNonFinite at the start (t0 [s], x0) of a solve, for `what`.
template <int N>
void EndAtNonFiniteStart(OdeResult<N>& r, double t0, const Vec<N>& x0, NonFiniteStart what) {
  detail::EndAt(r, OdeStatus::kNonFinite, t0, x0,
                what == NonFiniteStart::kState ? "non-finite initial state" : "non-finite f at t0");
}

}  // namespace twip::numerics
