// Dormand-Prince 5(4): the adaptive stepper (its step-size control is SolveOde's,
// detail::SolveDopri54 in ode/solve.hpp).
//
// Tolerance semantics. rtol/atol bound the *local* error estimate of each step, not the global
// error: a step is accepted when Hairer's norm
//   err = sqrt(mean_i((e_i / (atol + rtol * max(|x_i|, |x_new_i|)))^2)) <= 1,
// where e_i is the difference between the 5th- and the embedded 4th-order solutions. The solver
// propagates the 5th-order solution (local extrapolation), so the actual local error is usually
// well below the estimate; the global error grows with the integration length (roughly linearly
// for oscillatory problems) and is, in practice, a small multiple of rtol*|x| per unit time.
#pragma once

#include <cmath>
#include <limits>

#include "twip/numerics/ode/types.hpp"

namespace twip::numerics {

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
    constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                     a65 = -5103.0 / 18656;
    constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                     a76 = 11.0 / 84;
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
    out = dense_[0] + th * (dense_[1] + th1 * (dense_[2] + th * (dense_[3] + th1 * dense_[4])));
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
  mutable Vec<N> dense_[5];  // of the last accepted step, when dense_valid_
  mutable bool dense_valid_ = false;
};

}  // namespace twip::numerics
