// Generic ODE integration: classic RK4 (fixed step) and Dormand-Prince 5(4) (adaptive), with
// dense output, zero-crossing events and breakpoints at discontinuities of the right-hand side.
//
// Header-only and allocation-free inside a step: states are fixed-size Eigen vectors and the
// right-hand side is a template callable f(double t, const Vec<N>& x, Vec<N>& dxdt), so the
// compiler can inline it. Only the cold paths (events, the result) use std::function/std::vector.
// Nothing here knows about the robot; time is in whatever unit f uses (the robot uses [s]).
//
// Tolerance semantics (DP54). rtol/atol bound the *local* error estimate of each step, not the
// global error: a step is accepted when Hairer's norm
//   err = sqrt(mean_i((e_i / (atol + rtol * max(|x_i|, |x_new_i|)))^2)) <= 1,
// where e_i is the difference between the 5th- and the embedded 4th-order solutions. The solver
// propagates the 5th-order solution (local extrapolation), so the actual local error is usually
// well below the estimate; the global error grows with the integration length (roughly linearly
// for oscillatory problems) and is, in practice, a small multiple of rtol*|x| per unit time.
//
// Dense-output order. DP54: the 4th-order continuous extension of DOPRI5 (local interpolation
// error O(h^5), exact for polynomial solutions up to degree 4), i.e. one order below the step
// values but at the size of the tolerance. RK4: cubic Hermite through (x, f) at both step ends
// (interpolation error O(h^4), the same order as RK4's global error). Sampling never alters the
// step sequence, so values on an output grid do not depend on the other grid points.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef __SSE__
#include <xmmintrin.h>
#endif

// A step function marked TWIP_FLATTEN inlines the right-hand side it calls (and what that calls),
// so that the stages' sin/cos and divisions overlap across the stages instead of waiting behind
// call boundaries: -40 % for an RK4 step of the robot. Only for the step kernels.
#if defined(__GNUC__)
#define TWIP_FLATTEN [[gnu::flatten]]
#else
#define TWIP_FLATTEN
#endif

namespace twip::sim {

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
  /// DP54 relative tolerance on the local error (see the norm at the top of this file).
  double rtol = 1e-9;
  /// DP54 absolute tolerance on the local error; must be > 0 (it keeps the norm finite at x_i = 0).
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
  int direction = 0;  ///< 0: any crossing, +1: only - to +, -1: only + to -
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
    case OdeStatus::kCompleted: return "completed";
    case OdeStatus::kTerminalEvent: return "terminal_event";
    case OdeStatus::kStepTooSmall: return "step_too_small";
    case OdeStatus::kTooManySteps: return "too_many_steps";
    case OdeStatus::kNonFinite: return "non_finite";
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

/// Flushes subnormal numbers to zero while it lives: sets FTZ (results) and DAZ (inputs) in the
/// x86 SSE control register MXCSR, and restores the caller's MXCSR on destruction. A decaying
/// state (a stabilised robot, a damped oscillation) otherwise passes through subnormals
/// (|x| < 2.2e-308), where each floating-point operation can cost ~100 cycles on x86. Values
/// that small are far below any tolerance, so flushing them changes no result that matters;
/// normal numbers are unaffected. SolveOde holds one for the whole solve; callers that drive
/// Rk4Step or DormandPrince54 themselves in a long loop should hold one too. On targets without
/// SSE it does nothing (there the equivalent would be the FZ bit of AArch64's FPCR, not set).
class ScopedFlushDenormals {
 public:
  ScopedFlushDenormals() {
#ifdef __SSE__
    saved_ = _mm_getcsr();
    _mm_setcsr(saved_ | kFtzDaz);
#endif
  }
  ~ScopedFlushDenormals() {
#ifdef __SSE__
    _mm_setcsr(saved_);
#endif
  }
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

  /// Whether FTZ and DAZ are both set now (false without SSE).
  static bool Active() {
#ifdef __SSE__
    return (_mm_getcsr() & kFtzDaz) == kFtzDaz;
#else
    return false;
#endif
  }

 private:
  static constexpr unsigned kFtzDaz = 0x8040;  // FTZ (bit 15) | DAZ (bit 6)
  unsigned saved_ = 0;
};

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

namespace detail {

/// Whether every entry of a and b is finite: x - x is 0 for finite x and NaN for inf/NaN, and a
/// sum of zeros cannot overflow, so one vectorised sum and one test (Eigen's allFinite tests
/// entry by entry: ~80 instructions per RK4 step for the two checks).
template <int N>
inline bool AllFinite(const Vec<N>& a, const Vec<N>& b) {
  return !std::isnan(((a - a) + (b - b)).sum());
}

}  // namespace detail

/// Dormand-Prince 5(4) stepper (Hairer, Norsett & Wanner, "Solving ODEs I", sec. II.5 and the
/// dopri5 code): 7 stages, FSAL (the 7th stage of an accepted step is the 1st of the next, so a
/// step costs 6 evaluations), an embedded 4th-order error estimate and the 4th-order continuous
/// extension of sec. II.6 on the last accepted step. No allocation.
///
/// Use: Reset(f, t0, x0); loop { err = TryStep(f, h); if (err <= 1) Accept(); adapt h }.
template <int N>
class DormandPrince54 {
  static_assert(N > 0, "fixed-size states only");

 public:
  static constexpr int kOrder = 5;          ///< order of the propagated solution
  static constexpr int kEmbeddedOrder = 4;  ///< order of the error estimator
  static constexpr int kDenseOrder = 4;     ///< order of Interpolate (local error O(h^5))

  /// rtol [-] and atol [unit of x] of Hairer's norm (top of this file).
  explicit DormandPrince54(double rtol = 1e-9, double atol = 1e-12) : rtol_(rtol), atol_(atol) {}

  /// Starts (or restarts, e.g. after a discontinuity) at (t, x): one evaluation of f, at t_eval.
  /// t_eval may differ from t by an ulp so that f sees the right side of a discontinuity.
  template <class F>
  void Reset(F&& f, double t, const Vec<N>& x, double t_eval) {
    t_ = t;
    x_ = x;
    f(t_eval, x_, k1_);
    t_prev_ = t;
    h_prev_ = 0;
    x_prev_ = x_;
    dense_valid_ = false;
  }
  template <class F>
  void Reset(F&& f, double t, const Vec<N>& x) {
    Reset(f, t, x, t);
  }

  /// Trial step of size h [s] from t(): 6 evaluations. Returns the error norm (accept if <= 1;
  /// inf/NaN if some stage was not finite). The candidate is trial_x(); nothing advances.
  template <class F>
  double TryStep(F&& f, double h) {
    return TryStepTo(f, t_ + h, t_ + h);
  }

  /// Trial step from t() to exactly t_new [s]. The two stages at c = 1 evaluate f at t_end_eval
  /// (normally t_new; the solver passes the double just below a breakpoint so that f sees its
  /// left limit there).
  template <class F>
  TWIP_FLATTEN double TryStepTo(F&& f, double t_new, double t_end_eval) {
    // Butcher tableau of DOPRI5 (Hairer's dopri5.f).
    constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    constexpr double a21 = 1.0 / 5;
    constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                     a54 = -212.0 / 729;
    constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                     a64 = 49.0 / 176, a65 = -5103.0 / 18656;
    constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                     a75 = -2187.0 / 6784, a76 = 11.0 / 84;
    // 5th minus 4th order weights.
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                     e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;

    const double h = t_new - t_;
    h_trial_ = h;
    t_trial_ = t_new;
    xs_ = x_ + (h * a21) * k1_;
    f(t_ + c2 * h, xs_, k2_);
    xs_ = x_ + h * (a31 * k1_ + a32 * k2_);
    f(t_ + c3 * h, xs_, k3_);
    xs_ = x_ + h * (a41 * k1_ + a42 * k2_ + a43 * k3_);
    f(t_ + c4 * h, xs_, k4_);
    xs_ = x_ + h * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
    f(t_ + c5 * h, xs_, k5_);
    xs_ = x_ + h * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
    f(t_end_eval, xs_, k6_);
    x_new_ = x_ + h * (a71 * k1_ + a73 * k3_ + a74 * k4_ + a75 * k5_ + a76 * k6_);
    f(t_end_eval, x_new_, k7_);
    // Hairer's norm; xs_ is reused for the scaled error.
    xs_ = (h * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_)).array() /
          (atol_ + rtol_ * x_.array().abs().max(x_new_.array().abs()));
    const double err = std::sqrt(xs_.squaredNorm() / N);
    // A non-finite candidate can hide behind a zero norm (inf in the scale), so flag it.
    if (!detail::AllFinite(x_new_, k7_)) return std::numeric_limits<double>::quiet_NaN();
    return err;
  }

  /// Accepts the last trial step: it becomes the current point, k7 becomes the next k1 (FSAL)
  /// and the dense output now covers [t_prev(), t()].
  void Accept() {
    // The dense output's coefficients are computed on the first Interpolate (most steps of a
    // solve have no output time or event in them); the stages stay as they are until the next
    // TryStep, and the step's first stage is kept in k7_ (swapped with the new k1).
    x_prev_ = x_;
    k1_.swap(k7_);
    dense_valid_ = false;
    t_prev_ = t_;
    h_prev_ = h_trial_;
    t_ = t_trial_;
    x_ = x_new_;
  }

  /// Dense output at t in [t_prev(), t()] of the last accepted step (exact end values at the
  /// ends), until the next TryStep (whose stages overwrite the step's). Before the first Accept
  /// it returns x().
  void Interpolate(double t, Vec<N>& out) const {
    if (t == t_ || h_prev_ == 0) {
      out = x_;
      return;
    }
    if (t == t_prev_) {
      out = x_prev_;
      return;
    }
    if (!dense_valid_) {
      // dopri5's rcont1..5: x(theta) = r1 + th*(r2 + (1-th)*(r3 + th*(r4 + (1-th)*r5))); the
      // step's k1 is in k7_, its k7 in k1_ (Accept).
      constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                       d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                       d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
      const double h = h_prev_;
      const Vec<N>& k1 = k7_;
      const Vec<N>& k7 = k1_;
      dense_[0] = x_prev_;
      dense_[1] = x_ - x_prev_;
      dense_[2] = h * k1 - dense_[1];
      dense_[3] = dense_[1] - h * k7 - dense_[2];
      dense_[4] = h * (d1 * k1 + d3 * k3_ + d4 * k4_ + d5 * k5_ + d6 * k6_ + d7 * k7);
      dense_valid_ = true;
    }
    const double th = (t - t_prev_) / h_prev_;
    const double th1 = 1.0 - th;
    out = dense_[0] +
          th * (dense_[1] + th1 * (dense_[2] + th * (dense_[3] + th1 * dense_[4])));
  }

  double t() const { return t_; }                   ///< current time [s]
  const Vec<N>& x() const { return x_; }            ///< current state
  const Vec<N>& dxdt() const { return k1_; }        ///< f at the current point (FSAL)
  double t_prev() const { return t_prev_; }         ///< start of the last accepted step [s]
  double trial_t() const { return t_trial_; }       ///< end of the last trial step [s]
  const Vec<N>& trial_x() const { return x_new_; }  ///< candidate of the last trial step
  double rtol() const { return rtol_; }
  double atol() const { return atol_; }

 private:
  double rtol_, atol_;
  double t_ = 0, t_prev_ = 0, h_prev_ = 0, t_trial_ = 0, h_trial_ = 0;
  Vec<N> x_ = Vec<N>::Zero(), x_new_ = Vec<N>::Zero(), x_prev_ = Vec<N>::Zero(), xs_;
  Vec<N> k1_ = Vec<N>::Zero(), k2_, k3_, k4_, k5_, k6_, k7_ = Vec<N>::Zero();
  mutable Vec<N> dense_[5];          // of the last accepted step, when dense_valid_
  mutable bool dense_valid_ = false;
};

namespace detail {

/// RK4 with the first stage given (k1 = f(t, x)) and the end stage at t_end_eval: x_out, from 3
/// evaluations. x_out must not alias x, k1. X is a Vec<N>, or a fixed-size vector of Lanes
/// (model/lanes.hpp) for several systems at once (sim/batch.hpp).
template <class X, class F>
TWIP_FLATTEN inline void Rk4StepFromSlope(F& f, double t, const X& x, const X& k1, double h, double t_end_eval,
                                          X& x_out) {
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

/// The cubic Hermite interpolant through (t0, x0, f0) and (t1, x1, f1) at t (exact end values at
/// the ends); X as in Rk4StepWithSlope.
template <class X>
void HermiteValue(double t0, double t1, const X& x0, const X& f0, const X& x1, const X& f1, double t,
                  X& out) {
  if (t == t1) {
    out = x1;
    return;
  }
  if (t == t0) {
    out = x0;
    return;
  }
  const double h = t1 - t0;
  const double th = (t - t0) / h;
  // (1-th) x0 + th x1 + th (th-1) [(1-2th)(x1-x0) + (th-1) h f0 + th h f1]
  out = (1.0 - th) * x0 + th * x1 +
        (th * (th - 1.0)) * ((1.0 - 2.0 * th) * (x1 - x0) + ((th - 1.0) * h) * f0 + (th * h) * f1);
}

/// HermiteValue of a step whose ends it holds.
template <class X>
struct HermiteInterpolant {
  double t0 = 0, t1 = 0;
  X x0, f0, x1, f1;

  void operator()(double t, X& out) const { HermiteValue(t0, t1, x0, f0, x1, f1, t, out); }
};
template <int N>
using HermiteStep = HermiteInterpolant<Vec<N>>;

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

/// Output sampling and event detection on accepted steps; shared by both methods.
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

  /// Whether OnStep has anything to do for a step ending at t_new (an event to watch, an output
  /// time reached): the solvers skip the call otherwise (most steps of a run without output).
  bool Wants(double t_new) const { return !events_.empty() || (next_ < out_.size() && out_[next_] <= t_new); }

  /// Whether OnStep for the step ending at (t_new, x_new) will evaluate the step's dense output
  /// anywhere but at its ends: an event crossing inside it, or an output time before t_new (the
  /// dense output at t_new is x_new). Evaluates the events at x_new for the OnStep of the same
  /// step, which must follow. An RK4 solve's last step computes its end slope (needed only by the
  /// dense output) only then.
  bool NeedsInterior(double t_new, const Vec<N>& x_new) {
    EvaluateEvents(t_new, x_new);
    for (std::size_t i = 0; i < events_.size(); ++i)
      if (g_new_[i] != 0 && IsCrossing(g_old_[i], g_new_[i], events_[i].direction)) return true;
    return next_ < out_.size() && out_[next_] < t_new;
  }

  /// Handles the accepted step (t_old, t_new] whose dense output is `interp(t, out)`. Returns
  /// true if a terminal event fired; then *t_stop/*x_stop is the event point.
  template <class Interp>
  bool OnStep(double t_old, double t_new, const Vec<N>& x_new, const Interp& interp,
              OdeResult<N>& result, double* t_stop, Vec<N>* x_stop) {
    double t_limit = t_new;
    bool stop = false;
    if (!events_.empty()) {
      if (!g_new_fresh_) EvaluateEvents(t_new, x_new);  // unless NeedsInterior did, for this step
      g_new_fresh_ = false;
      pending_.clear();
      for (std::size_t i = 0; i < events_.size(); ++i) {
        const double gn = g_new_[i];
        if (!IsCrossing(g_old_[i], gn, events_[i].direction)) continue;
        double tr = t_new;
        if (gn != 0) {
          const auto& g = events_[i].g;
          tr = FindCrossing(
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
          *t_stop = tr;
          *x_stop = x_tmp_;
          break;  // the earliest terminal event wins; later crossings never happened
        }
      }
    }
    while (next_ < out_.size() && out_[next_] <= t_limit) {
      interp(out_[next_], x_tmp_);
      observer_(out_[next_], std::as_const(x_tmp_));
      ++next_;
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

inline void CountStep(OdeStats& s, double h) {
  ++s.steps_accepted;
  s.smallest_step = std::min(s.smallest_step, h);
  s.largest_step = std::max(s.largest_step, h);
}

inline std::string AtTime(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, " at t=%.17g", t);  // full precision: t may be 1 - 1e-13
  return buf;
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
  const ScopedFlushDenormals flush_denormals;  // subnormals would slow a decaying state 10-100x
  // ---- argument checks (cold) ----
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
    throw std::invalid_argument("SolveOde: DP54 needs rtol >= 0, atol > 0, step >= 0, max_step > 0");

  // Breakpoints strictly inside (t0, t1), duplicates dropped.
  auto bp = std::upper_bound(breakpoints.begin(), breakpoints.end(), t0);
  const auto bp_end = std::lower_bound(bp, breakpoints.end(), t1);
  auto next_stop = [&]() { return bp != bp_end ? *bp : t1; };
  auto advance_breakpoint = [&](double t) {
    while (bp != bp_end && *bp <= t) ++bp;
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();

  OdeResult<N> result;
  result.t_final = t0;
  result.x_final = x0;
  OdeStats& stats = result.stats;
  auto finish = [&](OdeStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    return result;
  };
  if (!x0.allFinite()) return finish(OdeStatus::kNonFinite, "non-finite initial state");
  auto rhs = [&](double t, const Vec<N>& x, Vec<N>& dxdt) {
    ++stats.rhs_evaluations;
    f(t, x, dxdt);
  };
  detail::StepSampler<N, std::remove_reference_t<Observer>> sampler(output_times, observer,
                                                                    events, t0, x0);
  if (t1 == t0) return finish(OdeStatus::kCompleted, "");

  double t = t0;
  double t_event = t0;
  Vec<N> x_event;

  if (options.method == Method::kRk4) {
    // Step ends at seg_start + k*h (no drift from summing h); the last step of a segment is
    // shortened to land on the stop, or stretched by up to 1e-9*h to avoid a sliver step.
    const double h = options.step;
    // The step's start and end in two buffers, swapped by index (no copies per step); the
    // result's final point is written where the solve returns.
    std::array<Vec<N>, 2> xb{x0, x0}, fb;
    int cur = 0;
    const auto at = [&](double tt, const Vec<N>& xx) {
      result.t_final = tt;
      result.x_final = xx;
    };
    rhs(t0, x0, fb[0]);
    if (!fb[0].allFinite()) return finish(OdeStatus::kNonFinite, "non-finite f at t0");
    double seg_start = t0;
    long k = 0;
    while (t < t1) {
      if (stats.steps_accepted >= options.max_steps) {
        at(t, xb[cur]);
        return finish(OdeStatus::kTooManySteps, "max_steps reached" + detail::AtTime(t));
      }
      const double stop = next_stop();
      double t_new = seg_start + static_cast<double>(k + 1) * h;
      const bool land = t_new >= stop - 1e-9 * h;
      if (land) t_new = stop;
      const bool at_bp = land && stop < t1;
      const double t_end_eval = at_bp ? std::nextafter(stop, -kInf) : t_new;
      const Vec<N>& x_start = xb[cur];
      const Vec<N>& f_start = fb[cur];
      Vec<N>& x_end = xb[1 - cur];
      Vec<N>& f_end = fb[1 - cur];
      const auto non_finite = [&] {
        at(t, x_start);
        return finish(OdeStatus::kNonFinite, "non-finite state or f in the step" + detail::AtTime(t));
      };
      if (land && !at_bp) {
        // The solve's last step: f at its end is the next step's first stage and the Hermite end
        // slope; there is no next step, so only an output time or an event inside this step
        // needs it (a closed loop's segment would throw it away: its next one has new inputs).
        detail::Rk4StepFromSlope(f, t, x_start, f_start, t_new - t, t_end_eval, x_end);
        stats.rhs_evaluations += 3;
        if (!detail::AllFinite(x_end, x_end)) return non_finite();
        if (sampler.Wants(t_new) && sampler.NeedsInterior(t_new, x_end)) {
          rhs(t_end_eval, x_end, f_end);
          if (!detail::AllFinite(f_end, f_end)) return non_finite();
        }
      } else {
        // Also f at the new point: the Hermite end slope and (FSAL-like) the next step's first stage.
        detail::Rk4StepWithSlope(f, t, x_start, f_start, t_new - t, t_end_eval, x_end, f_end);
        stats.rhs_evaluations += 4;  // counted here, not in each call (rhs): one add per step
        if (!detail::AllFinite(x_end, f_end)) return non_finite();
      }
      detail::CountStep(stats, t_new - t);
      const double t_start = t;
      t = t_new;
      cur = 1 - cur;
      if (sampler.Wants(t_new)) {  // every step when there are events: the ends by reference
        const auto step = [&](double tt, Vec<N>& out) {
          detail::HermiteValue(t_start, t_new, x_start, f_start, x_end, f_end, tt, out);
        };
        if (sampler.OnStep(t_start, t_new, x_end, step, result, &t_event, &x_event)) {
          at(t_event, x_event);
          return finish(OdeStatus::kTerminalEvent, "terminal event '" + result.events.back().name +
                                                       "'" + detail::AtTime(t_event));
        }
      }
      if (land) {
        seg_start = t;
        k = 0;
        if (at_bp) {
          advance_breakpoint(t);
          rhs(std::nextafter(t, kInf), xb[cur], fb[cur]);  // restart: right limit of f
          if (!fb[cur].allFinite()) {
            at(t, xb[cur]);
            return finish(OdeStatus::kNonFinite, "non-finite f after breakpoint" + detail::AtTime(t));
          }
        }
      } else {
        ++k;
      }
    }
    at(t, xb[cur]);
    return finish(OdeStatus::kCompleted, "");
  }

  // ---- Dormand-Prince 5(4), step-size control as in dopri5 ----
  constexpr double kSafety = 0.9;
  constexpr double kBeta = 0.04;                   // PI (Lund) stabilisation
  constexpr double kExpo = 0.2 - kBeta * 0.75;     // 1/5 - 0.75 beta
  constexpr double kFacMin = 0.2, kFacMax = 10.0;  // bounds of h_new/h
  DormandPrince54<N> dp(options.rtol, options.atol);
  dp.Reset(rhs, t0, x0);
  if (!dp.dxdt().allFinite()) return finish(OdeStatus::kNonFinite, "non-finite f at t0");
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
    h0 = std::min(h0, hmax_to(next_stop()));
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
      return finish(OdeStatus::kTooManySteps, "max_steps reached" + detail::AtTime(t));
    if (h < options.min_step)
      return last_nonfinite
                 ? finish(OdeStatus::kNonFinite, "non-finite state or f, step below min_step" +
                                                     detail::AtTime(t))
                 : finish(OdeStatus::kStepTooSmall, "step size below min_step" + detail::AtTime(t));
    const double stop = next_stop();
    const bool land = t + 1.01 * h >= stop;  // as dopri5: no sliver step before the stop
    const double t_new = land ? stop : t + h;
    if (!(t_new > t))
      return finish(OdeStatus::kStepTooSmall, "step below the resolution of t" + detail::AtTime(t));
    const bool at_bp = land && stop < t1;
    // f itself, its 6 calls counted once per trial step, as RK4 does: the counter in memory
    // incremented in each inlined call made a 100 s solve 4-6 % slower (timed interleaved).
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
    // old one is kept) and one exp, where two pow calls were 12 % of a step of the robot.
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
    detail::CountStep(stats, hh);
    t = t_new;
    result.t_final = t;
    result.x_final = dp.x();
    auto interp = [&dp](double tt, Vec<N>& out) { dp.Interpolate(tt, out); };
    if (sampler.Wants(t) && sampler.OnStep(dp.t_prev(), t, dp.x(), interp, result, &t_event, &x_event)) {
      result.t_final = t_event;
      result.x_final = x_event;
      return finish(OdeStatus::kTerminalEvent, "terminal event '" + result.events.back().name +
                                                   "'" + detail::AtTime(t_event));
    }
    if (t >= t1) return finish(OdeStatus::kCompleted, "");
    if (at_bp) {
      advance_breakpoint(t);
      const Vec<N> x_bp = dp.x();
      dp.Reset(rhs, t, x_bp, std::nextafter(t, kInf));  // restart: right limit of f
    }
    h = std::min(h_new, options.max_step);
  }
}

/// SolveOde without output sampling (only the final state, events and statistics).
template <int N, class F>
OdeResult<N> SolveOde(F&& f, double t0, double t1, const Vec<N>& x0, const OdeOptions& options,
                      std::type_identity_t<std::span<const OdeEvent<N>>> events = {},
                      std::span<const double> breakpoints = {}) {
  return SolveOde<N>(std::forward<F>(f), t0, t1, x0, options, std::span<const double>{},
                     NoObserver{}, events, breakpoints);
}

}  // namespace twip::sim
