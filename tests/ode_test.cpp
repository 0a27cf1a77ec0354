#include "twip/numerics/ode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "support/numbers.hpp"

namespace twip::numerics {
namespace {

constexpr double kPi = std::numbers::pi;

// Measured numbers go to the XML report (--gtest_output=xml), in scientific notation.
using test::Sci;

// x'' = -x as (x, v); exact (cos t, -sin t) from (1, 0).
auto Oscillator() {
  return [](double, const numerics::Vec<2>& x, numerics::Vec<2>& d) {
    d[0] = x[1];
    d[1] = -x[0];
  };
}

numerics::OdeOptions Dp54(double rtol, double atol = 1e-14) {
  numerics::OdeOptions o;
  o.method = numerics::Method::kDormandPrince54;
  o.rtol = rtol;
  o.atol = atol;
  o.step = 0;
  return o;
}

numerics::OdeOptions Rk4(double h) {
  numerics::OdeOptions o;
  o.method = numerics::Method::kRk4;
  o.step = h;
  return o;
}

// Evenly spaced grid of n+1 points on [a, b], with exact ends.
std::vector<double> Grid(double a, double b, int n) {
  std::vector<double> g(n + 1);
  for (int i = 0; i <= n; ++i) g[i] = a + (b - a) * i / n;
  g[n] = b;
  return g;
}

struct Samples {
  std::vector<double> t;
  std::vector<numerics::Vec<2>> x;
  void operator()(double ti, const numerics::Vec<2>& xi) {
    t.push_back(ti);
    x.push_back(xi);
  }
};

// ---------------------------------------------------------------- single steps

TEST(Rk4Step, EqualsTheDegree4TaylorPolynomialOnExponential) {
  // For y' = y, one RK4 step is exactly 1 + h + h^2/2 + h^3/6 + h^4/24 (in exact arithmetic);
  // 4e-16 allows a few roundings of numbers near 1.1.
  const double h = 0.1;
  numerics::Vec<1> y{1.0}, y1;
  numerics::Rk4Step<1>([](double, const numerics::Vec<1>& x, numerics::Vec<1>& d) { d = x; }, 0.0,
                       y, h, y1);
  EXPECT_NEAR(y1[0], 1 + h + h * h / 2 + h * h * h / 6 + h * h * h * h / 24, 4e-16);
}

TEST(DormandPrince54, DenseOutputIsExactForQuarticSolutions) {
  // The DOPRI5 continuous extension has order 4, so y' = 4 t^3 (y = t^4) is reproduced exactly
  // inside a step: this checks the d1..d7 coefficients. 1e-14: rounding of O(1) sums.
  auto f = [](double t, const numerics::Vec<1>&, numerics::Vec<1>& d) { d[0] = 4 * t * t * t; };
  numerics::DormandPrince54<1> dp(1e-6, 1e-6);
  dp.Reset(f, 0.5, numerics::Vec<1>{0.0625});
  dp.TryStep(f, 0.7);
  dp.Accept();
  EXPECT_NEAR(dp.x()[0], std::pow(1.2, 4), 1e-14);
  for (double t : {0.5, 0.6, 0.77, 0.9, 1.13, 1.2}) {
    numerics::Vec<1> y;
    dp.Interpolate(t, y);
    EXPECT_NEAR(y[0], std::pow(t, 4), 1e-14) << "t=" << t;
  }
  // A quintic is not reproduced by the interpolant (it is by the 5th-order step itself, which
  // is exact up to degree 5): the error in the middle is clearly above rounding.
  auto g = [](double t, const numerics::Vec<1>&, numerics::Vec<1>& d) { d[0] = 5 * t * t * t * t; };
  dp.Reset(g, 0.0, numerics::Vec<1>{0.0});
  dp.TryStep(g, 1.0);
  dp.Accept();
  EXPECT_NEAR(dp.x()[0], 1.0, 1e-14);
  numerics::Vec<1> y;
  dp.Interpolate(0.5, y);
  EXPECT_GT(std::abs(y[0] - 0.03125), 1e-4);
}

// ---------------------------------------------------------------- harmonic oscillator

TEST(SolveOde, Dp54HarmonicOscillatorAtT100) {
  // rtol 1e-10 bounds the local error per step; over ~16 periods the global error accumulates
  // (measured 8.8e-10, growing linearly with t), hence 1e-8 with margin.
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 100.0, numerics::Vec<2>{1.0, 0.0}, Dp54(1e-10));
  ASSERT_EQ(r.status, numerics::OdeStatus::kCompleted) << r.message;
  EXPECT_EQ(r.t_final, 100.0);
  const double err = std::hypot(r.x_final[0] - std::cos(100.0), r.x_final[1] + std::sin(100.0));
  RecordProperty("global_error", Sci(err));
  RecordProperty("steps", static_cast<int>(r.stats.steps_accepted));
  EXPECT_LT(err, 1e-8);
  // Energy is not conserved exactly by an explicit RK method: the amplitude drifts by about the
  // global error (measured -8.8e-10), so the same 1e-8 bound.
  const double energy = 0.5 * r.x_final.squaredNorm();
  RecordProperty("energy_drift", Sci(energy - 0.5));
  EXPECT_LT(std::abs(energy - 0.5), 1e-8);
}

TEST(SolveOde, Dp54UsesSixEvaluationsPerStep) {
  // FSAL: every attempted step costs 6 evaluations, plus 1 at t0 and 1 for the starting-step probe.
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, Dp54(1e-8));
  EXPECT_EQ(r.stats.rhs_evaluations, 6 * (r.stats.steps_accepted + r.stats.steps_rejected) + 2);
  EXPECT_LE(r.stats.smallest_step, r.stats.largest_step);
}

double Rk4OscillatorError(double h) {
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, Rk4(h));
  EXPECT_EQ(r.status, numerics::OdeStatus::kCompleted);
  EXPECT_EQ(r.stats.steps_accepted, std::lround(10.0 / h));
  // f at t0, then 4 per step (the end slope is the next step's first stage), but 3 in the last:
  // its end slope would serve only an output time or event inside it, and there are none.
  EXPECT_EQ(r.stats.rhs_evaluations, 4 * r.stats.steps_accepted);
  return std::hypot(r.x_final[0] - std::cos(10.0), r.x_final[1] + std::sin(10.0));
}

// The last step's end slope is evaluated exactly when its dense output is needed inside it, and
// a non-finite one is still an error there.
TEST(SolveOde, Rk4LastStepSlopeOnlyForItsDenseOutput) {
  const numerics::Vec<2> x0{1.0, 0.0};
  const auto none = [](double, const numerics::Vec<2>&) {};
  // An output time inside the last step (0.95 in (0.9, 1]): 4 per step and f at t0.
  const std::vector<double> inside = {0.5, 0.95};
  const numerics::OdeResult<2> a =
      numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Rk4(0.1), inside, none);
  EXPECT_EQ(a.stats.rhs_evaluations, 4 * a.stats.steps_accepted + 1);
  // Output times at step ends only (the last at t1 is the step's end point): one fewer.
  const std::vector<double> ends = {0.5, 1.0};
  std::vector<double> seen;
  const numerics::OdeResult<2> b =
      numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Rk4(0.1), ends,
                            [&](double, const numerics::Vec<2>& x) { seen.push_back(x[0]); });
  EXPECT_EQ(b.stats.rhs_evaluations, 4 * b.stats.steps_accepted);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1], b.x_final[0]);
  EXPECT_EQ(a.x_final, b.x_final);  // the steps are the same either way
  // An event crossing inside the last step (x[0] = cos t falls through 0.6 at t = 0.9273):
  // located on the dense output, so the slope is evaluated.
  numerics::OdeEvent<2> ev;
  ev.name = "down";
  ev.g = [](double, const numerics::Vec<2>& x) { return x[0] - 0.6; };
  ev.terminal = true;
  const std::vector<numerics::OdeEvent<2>> events = {ev};
  const numerics::OdeResult<2> c =
      numerics::SolveOde<2>(Oscillator(), 0.0, 0.95, x0, Rk4(0.1), {}, none, events);
  ASSERT_EQ(c.status, numerics::OdeStatus::kTerminalEvent);
  EXPECT_NEAR(c.t_final, std::acos(0.6), 1e-6);
  EXPECT_EQ(c.stats.rhs_evaluations, 4 * c.stats.steps_accepted + 1);
  // A slope that is not finite at the end of the last step (the oscillator's, but inf at the
  // 4n+1-th evaluation, which is that slope) is reported as before when an output time inside the
  // step needs it: at the step's start, the step not counted. Without one it is never evaluated.
  const int n = 10;  // steps of 0.1 in [0, 1]
  int calls = 0;
  const auto last_slope_inf = [&](double t, const numerics::Vec<2>& x, numerics::Vec<2>& dx) {
    Oscillator()(t, x, dx);
    if (++calls == 4 * n + 1) dx[1] = std::numeric_limits<double>::infinity();
  };
  const numerics::OdeResult<2> d =
      numerics::SolveOde<2>(last_slope_inf, 0.0, 1.0, x0, Rk4(0.1), inside, none);
  EXPECT_EQ(d.status, numerics::OdeStatus::kNonFinite);
  EXPECT_EQ(calls, 4 * n + 1);
  EXPECT_EQ(d.stats.steps_accepted, n - 1);
  EXPECT_NEAR(d.t_final, 0.9, 1e-15);
  calls = 0;
  const numerics::OdeResult<2> e =
      numerics::SolveOde<2>(last_slope_inf, 0.0, 1.0, x0, Rk4(0.1), ends, none);
  EXPECT_EQ(e.status, numerics::OdeStatus::kCompleted);
  EXPECT_EQ(calls, 4 * n);
  EXPECT_EQ(e.x_final, b.x_final);
}

TEST(SolveOde, Rk4IsFourthOrder) {
  // Global error ~ C h^4: halving h divides it by 16; +-10% allows the next term of the expansion.
  const double e1 = Rk4OscillatorError(0.1), e2 = Rk4OscillatorError(0.05);
  RecordProperty("error_h", Sci(e1));
  RecordProperty("error_h2", Sci(e2));
  RecordProperty("ratio", Sci(e1 / e2));
  EXPECT_NEAR(e1 / e2, 16.0, 1.6);
}

double Rk4DenseError(double h) {
  Samples s;
  const std::vector<double> grid = Grid(0.0, 10.0, 1237);  // not aligned with the steps
  numerics::SolveOde<2>(Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, Rk4(h), grid, s);
  double worst = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i)
    worst = std::max(worst, std::abs(s.x[i][0] - std::cos(s.t[i])));
  return worst;
}

TEST(SolveOde, Rk4HermiteDenseOutputIsFourthOrder) {
  // Hermite interpolation error O(h^4) on top of RK4's O(h^4) global error: halving h divides
  // the worst sample error by ~16; +-25% since the worst sample moves relative to the steps.
  const double e1 = Rk4DenseError(0.1), e2 = Rk4DenseError(0.05);
  RecordProperty("ratio", Sci(e1 / e2));
  EXPECT_NEAR(e1 / e2, 16.0, 4.0);
}

// ---------------------------------------------------------------- DP54 convergence

// Kepler problem, eccentricity e, semi-major axis 1: period 2 pi, energy -1/2, angular momentum
// sqrt(1 - e^2); starts at pericentre.
struct Kepler {
  static constexpr double e = 0.5;
  static numerics::Vec<4> Start() {
    return numerics::Vec<4>{1 - e, 0, 0, std::sqrt((1 + e) / (1 - e))};
  }
  void operator()(double, const numerics::Vec<4>& x, numerics::Vec<4>& d) const {
    const double r = std::hypot(x[0], x[1]);
    const double r3 = r * r * r;
    d << x[2], x[3], -x[0] / r3, -x[1] / r3;
  }
  static double Energy(const numerics::Vec<4>& x) {
    return 0.5 * (x[2] * x[2] + x[3] * x[3]) - 1 / std::hypot(x[0], x[1]);
  }
  static double AngularMomentum(const numerics::Vec<4>& x) { return x[0] * x[3] - x[1] * x[2]; }
};

TEST(SolveOde, Dp54KeplerErrorFollowsTolerance) {
  auto period_error = [](double rtol) {
    const numerics::OdeResult<4> r =
        numerics::SolveOde<4>(Kepler{}, 0.0, 2 * kPi, Kepler::Start(), Dp54(rtol, rtol));
    EXPECT_EQ(r.status, numerics::OdeStatus::kCompleted);
    return r;
  };
  const numerics::OdeResult<4> coarse = period_error(1e-6), fine = period_error(1e-9);
  const double e_coarse = (coarse.x_final - Kepler::Start()).norm();
  const double e_fine = (fine.x_final - Kepler::Start()).norm();
  RecordProperty("error_rtol_1e-6", Sci(e_coarse));
  RecordProperty("error_rtol_1e-9", Sci(e_fine));
  // Global error ~ tolerance (step ~ tol^(1/5), error ~ h^5): 1000x tighter -> >100x smaller.
  EXPECT_GT(e_coarse / e_fine, 100.0);
  // One period back to the start: local errors turn into a phase error along the orbit, so the
  // global error is ~200x the tolerance (measured 2.0e-7 at 1e-9; it scales as rtol^1, see the
  // ratio above); 1e-6 leaves margin. The invariants are only perturbed by the local errors, not
  // by the phase, so they are much more accurate.
  EXPECT_LT(e_fine, 1e-6);
  const double dh = std::abs(Kepler::Energy(fine.x_final) + 0.5);
  const double dl = std::abs(Kepler::AngularMomentum(fine.x_final) - std::sqrt(0.75));
  RecordProperty("energy_error", Sci(dh));
  RecordProperty("angular_momentum_error", Sci(dl));
  EXPECT_LT(dh, 1e-8);
  EXPECT_LT(dl, 1e-8);
}

TEST(SolveOde, Dp54ExponentialGrowth) {
  // y' = y to t = 1: e. Relative error of the order of rtol (1e-9) times the few steps; 1e-8.
  const numerics::OdeResult<1> r =
      numerics::SolveOde<1>([](double, const numerics::Vec<1>& x, numerics::Vec<1>& d) { d = x; },
                            0.0, 1.0, numerics::Vec<1>{1.0}, Dp54(1e-9));
  EXPECT_NEAR(r.x_final[0] / std::numbers::e, 1.0, 1e-8);
}

// ---------------------------------------------------------------- dense output

TEST(SolveOde, Dp54DenseOutputMatchesExactSolution) {
  // 4th-order interpolant with steps chosen for rtol: interpolation error is of the size of the
  // step error, so on a grid 10x finer than the steps the worst error stays within ~10 rtol.
  const double rtol = 1e-8;
  Samples s;
  const std::vector<double> grid = Grid(0.0, 10.0, 10000);
  const numerics::OdeResult<2> r = numerics::SolveOde<2>(
      Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, Dp54(rtol), grid, s);
  ASSERT_EQ(s.t.size(), grid.size());
  ASSERT_LT(r.stats.steps_accepted * 10, static_cast<long>(grid.size()));
  double worst = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    EXPECT_EQ(s.t[i], grid[i]);
    worst = std::max(worst, std::hypot(s.x[i][0] - std::cos(s.t[i]), s.x[i][1] + std::sin(s.t[i])));
  }
  RecordProperty("worst_dense_error", Sci(worst));
  EXPECT_LT(worst, 10 * rtol);
  // The sample at t1 is the final state itself.
  EXPECT_EQ(s.x.back(), r.x_final);
}

TEST(SolveOde, OutputValuesDoNotDependOnTheGrid) {
  // Sampling must not alter the steps: the same points sampled on a denser grid are bit-identical.
  const std::vector<double> coarse = Grid(0.0, 10.0, 20);
  std::vector<double> dense = Grid(0.0, 10.0, 20);
  for (double extra : {0.013, 1.7, 3.14159, 5.55, 9.999}) dense.push_back(extra);
  std::sort(dense.begin(), dense.end());
  for (numerics::Method m : {numerics::Method::kDormandPrince54, numerics::Method::kRk4}) {
    const numerics::OdeOptions o = m == numerics::Method::kRk4 ? Rk4(0.07) : Dp54(1e-7);
    Samples a, b;
    const numerics::OdeResult<2> ra =
        numerics::SolveOde<2>(Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, o, coarse, a);
    const numerics::OdeResult<2> rb =
        numerics::SolveOde<2>(Oscillator(), 0.0, 10.0, numerics::Vec<2>{1.0, 0.0}, o, dense, b);
    EXPECT_EQ(ra.stats.steps_accepted, rb.stats.steps_accepted);
    // The same evaluations, but one: 9.999 lies inside RK4's last step (9.94, 10], whose end
    // slope only an output time or event inside it needs.
    EXPECT_EQ(ra.stats.rhs_evaluations + (m == numerics::Method::kRk4 ? 1 : 0),
              rb.stats.rhs_evaluations);
    ASSERT_EQ(b.t.size(), dense.size());
    std::size_t j = 0;
    for (std::size_t i = 0; i < a.t.size(); ++i) {
      while (b.t[j] != a.t[i]) ++j;
      EXPECT_EQ(a.x[i][0], b.x[j][0]) << "t=" << a.t[i];  // exact, not approximate
      EXPECT_EQ(a.x[i][1], b.x[j][1]) << "t=" << a.t[i];
    }
  }
}

// ---------------------------------------------------------------- events

constexpr double kG = 9.81;

// Vertical ballistics (height [m], velocity [m/s]).
auto Ball() {
  return [](double, const numerics::Vec<2>& x, numerics::Vec<2>& d) {
    d[0] = x[1];
    d[1] = -kG;
  };
}

TEST(SolveOde, BallHitsTheGround) {
  const std::vector<numerics::OdeEvent<2>> events{
      {"ground", [](double, const numerics::Vec<2>& x) { return x[0]; }, -1, true}};
  Samples s;
  const std::vector<double> grid = Grid(0.0, 1.0, 10);
  const numerics::OdeResult<2> r = numerics::SolveOde<2>(
      Ball(), 0.0, 1.0, numerics::Vec<2>{2.0, 0.0}, Dp54(1e-9, 1e-12), grid, s, events);
  ASSERT_EQ(r.status, numerics::OdeStatus::kTerminalEvent) << r.message;
  const double t_hit = std::sqrt(2 * 2.0 / kG);
  RecordProperty("event_time_error", Sci(r.t_final - t_hit));
  // The solution is quadratic, so DP54 and its interpolant are exact; what remains is the root
  // finder's 1e-12 bracket.
  EXPECT_NEAR(r.t_final, t_hit, 1e-10);
  EXPECT_NEAR(r.x_final[0], 0.0, 1e-10);
  EXPECT_NEAR(r.x_final[1], -kG * t_hit, 1e-9);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].name, "ground");
  EXPECT_EQ(r.events[0].index, 0u);
  EXPECT_EQ(r.events[0].t, r.t_final);
  // Outputs up to the event only: 0, 0.1, ..., 0.6 (the hit is at 0.6386).
  ASSERT_EQ(s.t.size(), 7u);
  EXPECT_NEAR(s.x[6][0], 2.0 - 0.5 * kG * 0.36, 1e-12);
}

TEST(SolveOde, EventDirectionSelectsTheCrossing) {
  // Thrown up at 5 m/s from 0: height 1 m is passed upward, then downward at
  // t = (5 -+ sqrt(25 - 2 g)) / g.
  const double up = (5 - std::sqrt(25 - 2 * kG)) / kG, down = (5 + std::sqrt(25 - 2 * kG)) / kG;
  // The solution is quadratic, so DP54's error estimate is 0 and its steps grow 10x at a time;
  // a single step could then hold both crossings (no sign change at its ends, nothing seen).
  // max_step keeps the two crossings (0.47 s apart) in different steps.
  numerics::OdeOptions o = Dp54(1e-10);
  o.max_step = 0.1;
  auto solve = [&o](int direction) {
    const std::vector<numerics::OdeEvent<2>> ev{
        {"1m", [](double, const numerics::Vec<2>& x) { return x[0] - 1.0; }, direction, true}};
    return numerics::SolveOde<2>(Ball(), 0.0, 2.0, numerics::Vec<2>{0.0, 5.0}, o, ev);
  };
  // Quadratic solution: exact up to the root finder (1e-12 relative); 1e-10 leaves margin.
  EXPECT_NEAR(solve(0).t_final, up, 1e-10);
  EXPECT_NEAR(solve(+1).t_final, up, 1e-10);
  EXPECT_NEAR(solve(-1).t_final, down, 1e-10);
  // A direction that never occurs: no event, the solve completes.
  const std::vector<numerics::OdeEvent<2>> never{
      {"3m_up", [](double, const numerics::Vec<2>& x) { return 3.0 - x[0]; }, +1, true}};
  EXPECT_EQ(numerics::SolveOde<2>(Ball(), 0.0, 2.0, numerics::Vec<2>{0.0, 5.0}, o, never).status,
            numerics::OdeStatus::kCompleted);
}

TEST(SolveOde, NonTerminalEventsAtZerosOfSine) {
  // (sin t, cos t) from (0, 1): x0 = sin t vanishes at k pi. A zero at t0 is not an event.
  const auto g = [](double, const numerics::Vec<2>& x) { return x[0]; };
  const std::vector<numerics::OdeEvent<2>> events{
      {"any", g, 0, false}, {"rising", g, +1, false}, {"falling", g, -1, false}};
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 20.0, numerics::Vec<2>{0.0, 1.0}, Dp54(1e-10),
                            std::span<const numerics::OdeEvent<2>>(events));
  ASSERT_EQ(r.status, numerics::OdeStatus::kCompleted);
  // Zeros at pi..6pi: each reported by "any" and by the matching direction, in time order.
  ASSERT_EQ(r.events.size(), 12u);
  double worst = 0;
  for (int k = 1; k <= 6; ++k) {
    const numerics::EventHit<2>& a = r.events[2 * (k - 1)];
    const numerics::EventHit<2>& b = r.events[2 * (k - 1) + 1];
    EXPECT_EQ(a.name, "any");
    EXPECT_EQ(b.name, k % 2 == 1 ? "falling" : "rising");
    EXPECT_EQ(a.t, b.t);  // same g on the same interpolant
    worst = std::max(worst, std::abs(a.t - k * kPi));
    EXPECT_NEAR(a.x[0], 0.0, 1e-9);
  }
  RecordProperty("worst_event_time_error", Sci(worst));
  // Event time error = phase error of the solution / |slope| (= 1): below ~2e-10 at rtol 1e-10
  // up to t = 19 (the oscillator test has 8.8e-10 at t = 100), plus the 1e-12 root bracket.
  EXPECT_LT(worst, 1e-9);
}

TEST(SolveOde, EarliestOfSeveralEventsInOneStepWins) {
  // One RK4 step over [0, 1]: RK4 and the Hermite interpolant are exact for the quadratic
  // solution, so all crossings lie in that single step. Listed out of time order on purpose.
  const std::vector<numerics::OdeEvent<2>> events{
      {"low", [](double, const numerics::Vec<2>& x) { return x[0] - 0.5; }, -1, true},
      {"half", [](double, const numerics::Vec<2>& x) { return x[0] - 1.0; }, -1, false},
      {"high", [](double, const numerics::Vec<2>& x) { return x[0] - 1.5; }, -1, true}};
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Ball(), 0.0, 1.0, numerics::Vec<2>{2.0, 0.0}, Rk4(1.0), events);
  ASSERT_EQ(r.status, numerics::OdeStatus::kTerminalEvent);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].name, "high");
  EXPECT_EQ(r.events[0].index, 2u);
  EXPECT_NEAR(r.t_final, std::sqrt(2 * 0.5 / kG), 1e-12);  // root-finder bracket
  // Without the earliest terminal one, the non-terminal crossing before "low" is recorded too.
  const std::vector<numerics::OdeEvent<2>> two{events[0], events[1]};
  const numerics::OdeResult<2> r2 =
      numerics::SolveOde<2>(Ball(), 0.0, 1.0, numerics::Vec<2>{2.0, 0.0}, Rk4(1.0), two);
  ASSERT_EQ(r2.events.size(), 2u);
  EXPECT_EQ(r2.events[0].name, "half");
  EXPECT_NEAR(r2.events[0].t, std::sqrt(2 * 1.0 / kG), 1e-12);
  EXPECT_EQ(r2.events[1].name, "low");
  EXPECT_NEAR(r2.t_final, std::sqrt(2 * 1.5 / kG), 1e-12);
}

// ---------------------------------------------------------------- breakpoints

TEST(SolveOde, BreakpointGivesExactPiecewiseLinearSolution) {
  // y' = +1 before t = 1, -1 after: y = t, then 2 - t. Both switching conventions must work.
  for (bool strict : {true, false}) {
    std::vector<double> eval_times;
    auto f = [&](double t, const numerics::Vec<1>&, numerics::Vec<1>& d) {
      eval_times.push_back(t);
      d[0] = (strict ? t < 1.0 : t <= 1.0) ? 1.0 : -1.0;
    };
    const std::vector<double> grid{0.0, 0.25, 0.5, 1.0, 1.5, 2.0};
    const std::vector<double> breaks{1.0};
    std::vector<double> ys;
    const numerics::OdeResult<1> r = numerics::SolveOde<1>(
        f, 0.0, 2.0, numerics::Vec<1>{0.0}, Dp54(1e-9), grid,
        [&](double, const numerics::Vec<1>& x) { ys.push_back(x[0]); }, {}, breaks);
    ASSERT_EQ(r.status, numerics::OdeStatus::kCompleted);
    ASSERT_EQ(ys.size(), grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i)  // only rounding of sums of steps: 1e-12
      EXPECT_NEAR(ys[i], grid[i] < 1 ? grid[i] : 2 - grid[i], 1e-12) << "t=" << grid[i];
    // A step straddling t = 1 would see the kink in its error estimate and be rejected.
    EXPECT_EQ(r.stats.steps_rejected, 0);
    // The step ending at 1 takes its last stages at the double just below 1, the restart at the
    // double just above: proof that a step lands on the breakpoint (and f never sees t = 1).
    const double below = std::nextafter(1.0, 0.0), above = std::nextafter(1.0, 2.0);
    EXPECT_NE(std::find(eval_times.begin(), eval_times.end(), below), eval_times.end());
    EXPECT_NE(std::find(eval_times.begin(), eval_times.end(), above), eval_times.end());
    EXPECT_EQ(std::find(eval_times.begin(), eval_times.end(), 1.0), eval_times.end());
  }
}

TEST(SolveOde, Rk4LandsOnBreakpoints) {
  auto f = [](double t, const numerics::Vec<1>&, numerics::Vec<1>& d) {
    d[0] = t < 1.0 ? 1.0 : -1.0;
  };
  const std::vector<double> grid{1.0, 2.0};
  const std::vector<double> breaks{1.0};
  std::vector<double> ys;
  auto obs = [&](double, const numerics::Vec<1>& x) { ys.push_back(x[0]); };
  // h = 0.3 does not divide 1: the 4th step is shortened to 0.1, then steps restart at 1.
  const numerics::OdeResult<1> r =
      numerics::SolveOde<1>(f, 0.0, 2.0, numerics::Vec<1>{0.0}, Rk4(0.3), grid, obs, {}, breaks);
  ASSERT_EQ(ys.size(), 2u);
  EXPECT_NEAR(ys[0], 1.0, 1e-12);  // RK4 is exact for piecewise-constant f once steps land
  EXPECT_NEAR(ys[1], 0.0, 1e-12);
  EXPECT_EQ(r.stats.steps_accepted, 8);  // 0.3,0.6,0.9,1 then 1.3,1.6,1.9,2
  EXPECT_NEAR(r.stats.smallest_step, 0.1, 1e-12);
  // Without the breakpoint the step over [0.9, 1.2] smears the kink: error O(h), here 0.1.
  const numerics::OdeResult<1> naive =
      numerics::SolveOde<1>(f, 0.0, 2.0, numerics::Vec<1>{0.0}, Rk4(0.3));
  EXPECT_GT(std::abs(naive.x_final[0]), 0.01);
}

// ---------------------------------------------------------------- statuses

auto Square() {
  return [](double, const numerics::Vec<1>& x, numerics::Vec<1>& d) { d[0] = x[0] * x[0]; };
}

TEST(SolveOde, Rk4BlowUpIsNonFinite) {
  // y' = y^2, y(0) = 1: y = 1/(1 - t) blows up at t = 1. Fixed steps step over the pole and
  // overflow within a few steps after it.
  const numerics::OdeResult<1> r =
      numerics::SolveOde<1>(Square(), 0.0, 2.0, numerics::Vec<1>{1.0}, Rk4(1e-3));
  EXPECT_EQ(r.status, numerics::OdeStatus::kNonFinite) << r.message;
  RecordProperty("t_final", Sci(r.t_final));
  EXPECT_GT(r.t_final, 0.99);
  EXPECT_LT(r.t_final, 1.01);
  EXPECT_TRUE(r.x_final.allFinite());  // the last good state
}

TEST(SolveOde, Dp54BlowUpStopsWithStepTooSmall) {
  // The adaptive steps shrink like (1 - t) towards the pole; they fall below min_step = 1e-14
  // long before y (~1/(1 - t) <= 1e16) could overflow.
  const numerics::OdeResult<1> r =
      numerics::SolveOde<1>(Square(), 0.0, 2.0, numerics::Vec<1>{1.0}, Dp54(1e-9, 1e-12));
  EXPECT_EQ(r.status, numerics::OdeStatus::kStepTooSmall) << r.message;
  RecordProperty("t_final", Sci(r.t_final));
  RecordProperty("y_final", Sci(r.x_final[0]));
  EXPECT_NEAR(r.t_final, 1.0, 1e-9);
  EXPECT_GT(r.x_final[0], 1e9);
}

TEST(SolveOde, Dp54NonFiniteRhs) {
  // f is NaN past t = 1: trial steps over 1 fail until the step is below min_step.
  auto f = [](double t, const numerics::Vec<1>& x, numerics::Vec<1>& d) {
    d[0] = t <= 1.0 ? -x[0] : std::numeric_limits<double>::quiet_NaN();
  };
  const numerics::OdeResult<1> r =
      numerics::SolveOde<1>(f, 0.0, 2.0, numerics::Vec<1>{1.0}, Dp54(1e-9));
  EXPECT_EQ(r.status, numerics::OdeStatus::kNonFinite) << r.message;
  EXPECT_NEAR(r.t_final, 1.0, 1e-9);
  EXPECT_NEAR(r.x_final[0], std::exp(-r.t_final), 1e-8);  // the last good state, still accurate
  // A non-finite start fails at once.
  const numerics::OdeResult<1> r0 = numerics::SolveOde<1>(
      f, 0.0, 2.0, numerics::Vec<1>{std::numeric_limits<double>::infinity()}, Dp54(1e-9));
  EXPECT_EQ(r0.status, numerics::OdeStatus::kNonFinite);
  EXPECT_EQ(r0.stats.rhs_evaluations, 0);
}

TEST(SolveOde, TooManySteps) {
  numerics::OdeOptions o = Dp54(1e-10);
  o.max_steps = 10;
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 100.0, numerics::Vec<2>{1.0, 0.0}, o);
  EXPECT_EQ(r.status, numerics::OdeStatus::kTooManySteps);
  EXPECT_EQ(r.stats.steps_accepted + r.stats.steps_rejected, 10);
  EXPECT_LT(r.t_final, 100.0);
  numerics::OdeOptions k = Rk4(0.1);
  k.max_steps = 5;
  const numerics::OdeResult<2> rk =
      numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, numerics::Vec<2>{1.0, 0.0}, k);
  EXPECT_EQ(rk.status, numerics::OdeStatus::kTooManySteps);
  EXPECT_NEAR(rk.t_final, 0.5, 1e-15);
}

TEST(SolveOde, ObserverSeesEveryOutputOnceInOrder) {
  const std::vector<double> grid{0.0, 0.0, 0.3, 1.0};  // repeated times are sampled twice
  Samples s;
  const numerics::OdeResult<2> r =
      numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, numerics::Vec<2>{1.0, 0.0}, Rk4(0.1), grid, s);
  EXPECT_EQ(s.t, grid);
  EXPECT_EQ(s.x[0], numerics::Vec<2>(1.0, 0.0));
  EXPECT_EQ(s.x[3], r.x_final);
  // t1 == t0: only the samples at t0.
  Samples z;
  const std::vector<double> at0{0.0};
  EXPECT_EQ(
      numerics::SolveOde<2>(Oscillator(), 0.0, 0.0, numerics::Vec<2>{1.0, 0.0}, Dp54(1e-9), at0, z)
          .status,
      numerics::OdeStatus::kCompleted);
  EXPECT_EQ(z.t.size(), 1u);
}

TEST(SolveOde, RejectsInconsistentArguments) {
  const numerics::Vec<2> x0{1.0, 0.0};
  const std::vector<double> unsorted{0.5, 0.2}, outside{0.5, 1.5};
  EXPECT_THROW(numerics::SolveOde<2>(Oscillator(), 1.0, 0.0, x0, Dp54(1e-9)),
               std::invalid_argument);
  EXPECT_THROW(numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Dp54(1e-9), unsorted,
                                     numerics::NoObserver{}),
               std::invalid_argument);
  EXPECT_THROW(numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Dp54(1e-9), outside,
                                     numerics::NoObserver{}),
               std::invalid_argument);
  EXPECT_THROW(numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Rk4(0.0)), std::invalid_argument);
  const std::vector<numerics::OdeEvent<2>> no_g{{"empty", {}, 0, true}};
  EXPECT_THROW(numerics::SolveOde<2>(Oscillator(), 0.0, 1.0, x0, Dp54(1e-9), no_g),
               std::invalid_argument);
}

// The RK4 rules that SolveOde and the closed loop's lanes share (ode/rk4.hpp).
TEST(Rk4Rules, StepsEndOnTheSegmentsGridAndTheLastLandsOnItsEnd) {
  // Segment [1, 1.35] with h = 0.1: ends at 1 + (k+1) 0.1, computed so, then 1.35 itself.
  const Rk4StepEnd first = NextRk4StepEnd(1.0, 0, 0.1, 1.35);
  EXPECT_EQ(first.t, 1.0 + 1.0 * 0.1);
  EXPECT_FALSE(first.land);
  const Rk4StepEnd third = NextRk4StepEnd(1.0, 2, 0.1, 1.35);
  EXPECT_EQ(third.t, 1.0 + 3.0 * 0.1);
  EXPECT_FALSE(third.land);
  const Rk4StepEnd last = NextRk4StepEnd(1.0, 3, 0.1, 1.35);
  EXPECT_EQ(last.t, 1.35);
  EXPECT_TRUE(last.land);
  // A grid point within 1e-9 h before the end is stretched onto it (no sliver step after it);
  // one further before is not.
  const Rk4StepEnd stretched = NextRk4StepEnd(0.0, 0, 1.0, 1.0 + 0.5e-9);
  EXPECT_EQ(stretched.t, 1.0 + 0.5e-9);
  EXPECT_TRUE(stretched.land);
  const Rk4StepEnd kept = NextRk4StepEnd(0.0, 0, 1.0, 1.0 + 2e-9);
  EXPECT_EQ(kept.t, 1.0);
  EXPECT_FALSE(kept.land);
}

TEST(Rk4Rules, CountingStepsTogetherIsCountingEachStep) {
  numerics::OdeStats each, together;
  for (const double h : {0.1, 0.3, 0.2}) {
    CountRk4Stages(each, true);
    CountAcceptedStep(each, h);
  }
  CountRk4Steps(together, 3, 0.1, 0.3);
  CountRk4Steps(together, 0, 0.01, 5.0);  // no steps: nothing counted
  EXPECT_EQ(together.rhs_evaluations, 12);
  EXPECT_EQ(together.rhs_evaluations, each.rhs_evaluations);
  EXPECT_EQ(together.steps_accepted, 3);
  EXPECT_EQ(together.steps_accepted, each.steps_accepted);
  EXPECT_EQ(together.smallest_step, each.smallest_step);
  EXPECT_EQ(together.largest_step, each.largest_step);
  // A last step without its end slope makes 3 evaluations; the slope, if needed later, a 4th.
  numerics::OdeStats last;
  CountRk4Stages(last, false);
  EXPECT_EQ(last.rhs_evaluations, 3);
  CountRk4Slope(last);
  EXPECT_EQ(last.rhs_evaluations, 4);
}

TEST(Rk4Rules, ANonFiniteStepEndsAtItsStart) {
  numerics::OdeResult<2> r;
  const numerics::Vec<2> x_start(0.5, -1.0);
  EndAtNonFiniteStep(r, 0.25, x_start);
  EXPECT_EQ(r.status, numerics::OdeStatus::kNonFinite);
  EXPECT_EQ(r.t_final, 0.25);
  EXPECT_EQ(r.x_final, x_start);
  EXPECT_EQ(r.message, "non-finite state or f in the step at t=0.25");
}

}  // namespace
}  // namespace twip::numerics
