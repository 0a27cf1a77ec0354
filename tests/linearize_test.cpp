// The exact linearisation of the torque- and the motor-driven plant (linear::Linearize*) and
// their operating points (linear::FindEquilibrium), checked against finite differences, the
// closed forms of appendix A and the nonlinear plant.
#include "twip/linear/linearize.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/numerics/ode.hpp"

namespace twip {
namespace {

using namespace twip::test;
using drive::MotorParams;
using drive::VoltageInput;
using linear::StateSpace;

// ---- linearisation ----

// Central differences of f about x0 along each coordinate, 4th-order stencil
// (8 [f(+h) - f(-h)] - [f(+2h) - f(-2h)]) / 12h with h_j = 1e-4 max(1, |x_j|): truncation
// h^4 f^(5)/30 ~ 1e-16 f^(5), round-off ~ eps |f| / h ~ 1e-12 |f|. (The 2nd-order stencil's
// round-off at its best step, ~1e-8 |f|, is at the 1e-6 bound for small entries of large rows.)
template <int N, class F>
void CentralDifferences(F&& f, const Eigen::Matrix<double, N, 1>& x0, const Eigen::Vector2d& u0,
                        Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  A.resize(N, N);
  B.resize(N, 2);
  for (int j = 0; j < N + 2; ++j) {
    const double h = 1e-4 * std::max(1.0, std::abs(j < N ? x0[j] : u0[j - N]));
    const auto at = [&](double step) {
      Eigen::Matrix<double, N, 1> x = x0;
      Eigen::Vector2d u = u0;
      (j < N ? x[j] : u[j - N]) += step;
      return Eigen::Matrix<double, N, 1>(f(x, u));
    };
    const Eigen::Matrix<double, N, 1> d =
        (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h);
    if (j < N) {
      A.col(j) = d;
    } else {
      B.col(j - N) = d;
    }
  }
}

// Largest |AD - FD| relative to the entry, with a floor of 1e-4 of the row's largest entry for
// entries that are (near) zero: those carry only the FD round-off.
double WorstRelative(const Eigen::MatrixXd& ad, const Eigen::MatrixXd& fd) {
  double worst = 0;
  for (int i = 0; i < ad.rows(); ++i) {
    const double row = std::max(ad.row(i).cwiseAbs().maxCoeff(), 1e-300);
    for (int j = 0; j < ad.cols(); ++j) {
      const double scale = std::max(std::abs(ad(i, j)), 1e-4 * row);
      worst = std::max(worst, std::abs(ad(i, j) - fd(i, j)) / scale);
    }
  }
  return worst;
}

TEST(Linearize, AutodiffMatchesCentralDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  double worst_torque = 0, worst_voltage_l = 0, worst_voltage_0 = 0;
  for (int k = 0; k < 40; ++k) {
    const Variant variant = k % 2 ? Variant::kModified : Variant::kConventional;
    Params p = RobotA();
    p.b_axle = 0.02;  // exercise the friction terms too
    State q;
    q << U(rng), U(rng), std::numbers::pi * U(rng), 1.2 * U(rng), U(rng), U(rng), 2 * U(rng),
        3 * U(rng), 3 * U(rng);
    const Eigen::Vector2d tau(U(rng), U(rng));
    const StateSpace ts = linear::LinearizeTorquePlant(p, variant, q, Input{tau[0], tau[1]});
    Eigen::MatrixXd A, B;
    CentralDifferences<9>(
        [&](const Eigen::Matrix<double, 9, 1>& x, const Eigen::Vector2d& u) {
          return Eigen::Matrix<double, 9, 1>(
              CalcTimeDerivatives(p, variant, State(x), Input{u[0], u[1]}));
        },
        q, tau, A, B);
    worst_torque = std::max({worst_torque, WorstRelative(ts.A, A), WorstRelative(ts.B, B)});

    // Voltage plant with inductance (appendix-a, 11 states) ...
    Eigen::Matrix<double, 11, 1> x11;
    x11 << q, 2 * U(rng), 2 * U(rng);
    const Eigen::Vector2d v(6 * U(rng), 6 * U(rng));
    const MotorParams& ma = MotorA();
    const StateSpace vs = linear::LinearizeVoltagePlant(p, ma, variant, x11, {v[0], v[1]});
    CentralDifferences<11>(
        [&](const Eigen::Matrix<double, 11, 1>& x, const Eigen::Vector2d& u) {
          return drive::CalcDrivenTimeDerivatives(p, ma, variant, x, VoltageInput{u[0], u[1]});
        },
        x11, v, A, B);
    worst_voltage_l = std::max({worst_voltage_l, WorstRelative(vs.A, A), WorstRelative(vs.B, B)});

    // ... and without (nxtway-gs, 9 states, currents algebraic).
    const Params& pn = RobotNxt();
    const MotorParams& mn = MotorNxt();
    const StateSpace ns = linear::LinearizeVoltagePlant(pn, mn, variant, q, {v[0], v[1]});
    CentralDifferences<9>(
        [&](const Eigen::Matrix<double, 9, 1>& x, const Eigen::Vector2d& u) {
          return drive::CalcDrivenTimeDerivatives(pn, mn, variant, x, VoltageInput{u[0], u[1]});
        },
        q, v, A, B);
    worst_voltage_0 = std::max({worst_voltage_0, WorstRelative(ns.A, A), WorstRelative(ns.B, B)});
  }
  // Measured worst 7e-8 (torque), 2e-8 (voltage, L > 0), 1.3e-7 (L = 0), all at small entries of
  // large rows where the stencil's round-off (~1e-10 absolute) dominates; the bound is 1e-6.
  EXPECT_LT(worst_torque, 1e-6);
  EXPECT_LT(worst_voltage_l, 1e-6);
  EXPECT_LT(worst_voltage_0, 1e-6);
  RecordProperty("worst_relative_torque", Sci(worst_torque));
  RecordProperty("worst_relative_voltage_with_inductance", Sci(worst_voltage_l));
  RecordProperty("worst_relative_voltage_without_inductance", Sci(worst_voltage_0));
}

TEST(Linearize, SignalNamesAndOutputMatrix) {
  const StateSpace s = linear::LinearizeVoltagePlant(RobotA(), MotorA(), Variant::kModified,
                                                     Eigen::VectorXd::Zero(11), {});
  ASSERT_EQ(s.states(), 11);
  EXPECT_EQ(s.state_names.back(), "i2");
  EXPECT_EQ(s.state_units.back(), "A");
  EXPECT_EQ(s.input_names, (std::vector<std::string>{"V1", "V2"}));
  EXPECT_EQ(s.output_names.back(), "wheel_angle");
  EXPECT_EQ(s.C(11, kPhi1), 0.5);
  EXPECT_EQ(s.C(11, kPhi2), 0.5);
  EXPECT_TRUE(s.D.isZero(0));
  const StateSpace t = linear::LinearizeTorquePlant(RobotA(), Variant::kModified, State(), {});
  EXPECT_EQ(t.input_names, (std::vector<std::string>{"tau1", "tau2"}));
  EXPECT_EQ(t.outputs(), 10);
  EXPECT_THROW(linear::LinearizeVoltagePlant(RobotA(), MotorA(), Variant::kModified,
                                             Eigen::VectorXd::Zero(9), {}),
               std::invalid_argument);
}

// (A33)-(A35) in twip's variables. The appendix's theta (mean wheel angle) is (phi1 + phi2)/2,
// so r theta' = u; psi = gamma; its yaw phi = twip's theta. Torques: T_theta = tau1 + tau2,
// T_psi = -(tau1 + tau2), T_phi = (W/2r)(T_r - T_l) = (W/2r)(tau2 - tau1). With
// E = [a11 a12; a12 a22], (A33)-(A34) read E [theta''; psi''] = [T; -T + M g l psi] and (A35)
// J_yaw phi'' = T_phi, so u' = r theta'' and gamma'' are the rows of E^-1 times that.
TEST(Linearize, UprightMatchesAppendixA33ToA35) {
  using namespace tab1;
  const StateSpace s = linear::LinearizeTorquePlant(RobotA(), Variant::kModified, State(), {});
  Eigen::Matrix2d E;
  E << a11, a12, a12, a22;
  const Eigen::Matrix2d Ei = E.inverse();
  const Eigen::Vector2d per_torque = Ei * Eigen::Vector2d(1, -1);  // d(theta'', psi'')/d tau_i
  const Eigen::Vector2d per_pitch = Ei * Eigen::Vector2d(0, Mgl);  // d(theta'', psi'')/d psi
  const auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
  // 1e-12: the closed form and the plant differ only by round-off in a 2x2 solve.
  EXPECT_LT(rel(s.A(kU, kGamma), r * per_pitch[0]), 1e-12);
  EXPECT_LT(rel(s.A(kGammaDot, kGamma), per_pitch[1]), 1e-12);
  for (int i : {0, 1}) {
    EXPECT_LT(rel(s.B(kU, i), r * per_torque[0]), 1e-12);
    EXPECT_LT(rel(s.B(kGammaDot, i), per_torque[1]), 1e-12);
  }
  EXPECT_LT(rel(s.B(kThetaDot, 1), W / (2 * r) / J_yaw), 1e-12);
  EXPECT_LT(rel(s.B(kThetaDot, 0), -W / (2 * r) / J_yaw), 1e-12);
  // At rest, with f_bw = 0, nothing else acts on the accelerations (no velocity terms).
  for (int row : {kU, kThetaDot, kGammaDot}) {
    for (int col = 0; col < kStateSize; ++col) {
      if ((row == kU || row == kGammaDot) && col == kGamma) continue;
      EXPECT_EQ(s.A(row, col), 0.0) << row << "," << col;
    }
  }
}

// ---- linear vs nonlinear ----

// Max over 0..0.3 s of the state difference between the nonlinear voltage-driven plant and its
// linearisation at upright rest, for voltage steps (V1, V2) = a (w1, w2).
double LinearisationError(double a, double w1, double w2) {
  constexpr int N = 11;
  const Params& p = RobotA();
  const MotorParams& m = MotorA();
  const StateSpace s =
      linear::LinearizeVoltagePlant(p, m, Variant::kModified, Eigen::VectorXd::Zero(N), {});
  const Eigen::Matrix<double, N, N> A = s.A;
  const Eigen::Matrix<double, N, 2> B = s.B;
  const VoltageInput v{a * w1, a * w2};
  const Eigen::Vector2d vv(v.V1, v.V2);
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kDormandPrince54;
  opt.rtol = 1e-12;
  opt.atol = 1e-15;
  opt.step = 0;
  std::vector<double> times;
  for (int k = 0; k <= 300; ++k) times.push_back(1e-3 * k);
  std::vector<numerics::Vec<N>> nl, lin;
  const numerics::Vec<N> x0 = numerics::Vec<N>::Zero();
  const auto r1 = numerics::SolveOde<N>(
      [&](double, const numerics::Vec<N>& x, numerics::Vec<N>& xd) {
        xd = drive::CalcDrivenTimeDerivatives(p, m, Variant::kModified, x, v);
      },
      0.0, 0.3, x0, opt, times, [&](double, const numerics::Vec<N>& x) { nl.push_back(x); });
  const auto r2 = numerics::SolveOde<N>(
      [&](double, const numerics::Vec<N>& x, numerics::Vec<N>& xd) { xd = A * x + B * vv; }, 0.0,
      0.3, x0, opt, times, [&](double, const numerics::Vec<N>& x) { lin.push_back(x); });
  EXPECT_EQ(r1.status, numerics::OdeStatus::kCompleted);
  EXPECT_EQ(r2.status, numerics::OdeStatus::kCompleted);
  double worst = 0;
  for (std::size_t k = 0; k < nl.size(); ++k)
    worst = std::max(worst, (nl[k] - lin[k]).cwiseAbs().maxCoeff());
  return worst;
}

// Unequal steps on the two motors (V1 = a, V2 = a/2) turn the robot, which excites the
// quadratic terms (y' = u sin(theta), the heading-pitch-speed couplings): the error of the
// linear model is O(a^2), so it grows 4-fold per doubling of a.
TEST(Linearize, LinearVsNonlinearErrorIsQuadratic) {
  std::vector<double> err;
  for (double a : {1e-3, 2e-3, 4e-3, 8e-3}) err.push_back(LinearisationError(a, 1.0, 0.5));
  for (std::size_t k = 1; k < err.size(); ++k) {
    RecordProperty("error_" + std::to_string(k), Sci(err[k]));
    RecordProperty("ratio_" + std::to_string(k), Sci(err[k] / err[k - 1]));
    EXPECT_NEAR(err[k] / err[k - 1], 4.0, 0.4);
  }
}

// Equal steps on both motors (V1 = V2 = a) move only the forward/pitch subsystem, whose equations
// are odd in (gamma, u, gamma', i, V): the response is odd in a, the error O(a^3), 8-fold per
// doubling.
TEST(Linearize, LinearVsNonlinearErrorIsCubicForEqualSteps) {
  std::vector<double> err;
  for (double a : {1e-3, 2e-3, 4e-3, 8e-3}) err.push_back(LinearisationError(a, 1.0, 1.0));
  for (std::size_t k = 1; k < err.size(); ++k) {
    RecordProperty("ratio_" + std::to_string(k), Sci(err[k] / err[k - 1]));
    EXPECT_NEAR(err[k] / err[k - 1], 8.0, 0.8);
  }
}

// ---- operating points ----

TEST(Equilibrium, UprightRestNeedsNoInput) {
  const linear::TorqueOperatingPoint t = linear::FindEquilibrium(RobotA(), Variant::kModified);
  EXPECT_TRUE(t.x.isZero(0));
  EXPECT_EQ(t.u.tau1, 0.0);
  EXPECT_EQ(t.u.tau2, 0.0);
  const linear::VoltageOperatingPoint v =
      linear::FindEquilibrium(RobotA(), MotorA(), Variant::kModified);
  EXPECT_EQ(v.x.size(), 11);
  EXPECT_TRUE(v.x.isZero(0));
  EXPECT_EQ(v.v.V1, 0.0);
  EXPECT_EQ(v.v.V2, 0.0);
}

// Straight at u0 with axle friction b: steady u' = gamma'' = 0 with gamma' = 0. (a) then needs
// zero net axle torque, tau1 + tau2 - 2 b u0/r = 0, i.e. tau_i = b u0 / r, and (c) reduces to
// m_ch g h sin(gamma) = net torque = 0: upright. (The friction is internal; twip has no
// wheel-floor friction f_w, which would make the robot lean.) Without friction no torque at all.
TEST(Equilibrium, SteadyForwardSpeed) {
  const Params& p = RobotNxt();  // b_axle = f_m = 0.0022
  const double u0 = 0.3;
  const linear::TorqueOperatingPoint t = linear::FindEquilibrium(p, Variant::kModified, u0, 0);
  const double tau = p.b_axle * u0 / p.r_w;  // 0.0165 N m
  EXPECT_NEAR(t.u.tau1, tau, 1e-15);
  EXPECT_NEAR(t.u.tau2, tau, 1e-15);
  const double net = t.u.tau1 + t.u.tau2 - 2 * p.b_axle * u0 / p.r_w;
  EXPECT_NEAR(t.x.gamma(), std::asin(net / (p.m_ch * p.g * p.h)), 1e-15);
  EXPECT_EQ(t.x.u(), u0);

  // The motors at that point: L = 0, EMF K_e n1 u0 / r, current tau / (n1 K_t).
  const MotorParams& m = MotorNxt();
  const linear::VoltageOperatingPoint v = linear::FindEquilibrium(p, m, Variant::kModified, u0, 0);
  const double volts = 6.69 * tau / (1 * 0.317) + 0.468 * 1 * u0 / 0.04;
  EXPECT_NEAR(v.v.V1, volts, 1e-12);
  EXPECT_NEAR(v.v.V2, volts, 1e-12);
  EXPECT_NEAR(v.x[kGamma], 0.0, 1e-15);

  // Frictionless (appendix-a): zero torque, zero current, voltage = EMF (wheel side, as preset).
  const linear::TorqueOperatingPoint f =
      linear::FindEquilibrium(RobotA(), Variant::kModified, u0, 0);
  EXPECT_EQ(f.u.tau1, 0.0);
  EXPECT_EQ(f.u.tau2, 0.0);
  Params pa = RobotA();
  pa.b_axle = 0.01;
  const linear::VoltageOperatingPoint va =
      linear::FindEquilibrium(pa, MotorA(), Variant::kModified, u0, 0);
  const double i = 0.01 * u0 / tab1::r / (tab1::n1 * tab1::K_t);
  EXPECT_NEAR(va.x[drive::kI1], i, 1e-14);
  EXPECT_NEAR(va.v.V1, tab1::R * i + tab1::K_e * u0 / tab1::r, 1e-12);
}

// Steady turn: all accelerations zero; with friction each wheel's torque is b (phi_i' - gamma').
TEST(Equilibrium, SteadyTurn) {
  const Params& p = RobotNxt();
  const double u0 = 0.4, td = 1.5;
  for (Variant variant : {Variant::kModified, Variant::kConventional}) {
    const linear::TorqueOperatingPoint t = linear::FindEquilibrium(p, variant, u0, td);
    const AccelerationsT<double> a = CalcAccelerations(p, variant, t.x, t.u);
    EXPECT_NEAR(a.u_dot, 0, 1e-12);
    EXPECT_NEAR(a.theta_ddot, 0, 1e-12);
    EXPECT_NEAR(a.gamma_ddot, 0, 1e-12);
    EXPECT_NEAR(t.u.tau1, p.b_axle * (u0 - p.l * td) / p.r_w, 1e-15);
    EXPECT_NEAR(t.u.tau2, p.b_axle * (u0 + p.l * td) / p.r_w, 1e-15);
    const linear::VoltageOperatingPoint v = linear::FindEquilibrium(p, MotorNxt(), variant, u0, td);
    const auto xd = drive::CalcDrivenTimeDerivatives(p, MotorNxt(), variant,
                                                     Eigen::Matrix<double, 9, 1>(v.x), v.v);
    EXPECT_NEAR(xd[kU], 0, 1e-12);
    EXPECT_NEAR(xd[kThetaDot], 0, 1e-12);
    EXPECT_NEAR(xd[kGammaDot], 0, 1e-12);
    const Eigen::VectorXd r = linear::CheckEquilibrium(p, MotorNxt(), variant, v.x, v.v);
    EXPECT_EQ(r.size(), 4);
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Equilibrium, ImpossiblePointsThrow) {
  // Needs about 3.5 V per motor at 0.3 m/s (EMF 0.468 * 0.3 / 0.04 = 3.51 V): not with 3 V.
  MotorParams m = MotorNxt();
  m.V_max = 3;
  EXPECT_THROW(linear::FindEquilibrium(RobotNxt(), m, Variant::kModified, 0.3, 0),
               std::invalid_argument);
  EXPECT_NO_THROW(linear::FindEquilibrium(RobotNxt(), m, Variant::kModified, 0.2, 0));
  EXPECT_THROW(linear::FindEquilibrium(RobotNxt(), Variant::kModified, std::nan(""), 0),
               std::invalid_argument);
  Params bad = RobotNxt();
  bad.m_ch = -1;
  EXPECT_THROW(linear::FindEquilibrium(bad, Variant::kModified), std::invalid_argument);
  // A user-given point that is not an equilibrium: tilted at rest, gamma'' != 0.
  State x;
  x.gamma() = 0.1;
  try {
    linear::CheckEquilibrium(RobotA(), Variant::kModified, x, Input{});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma_ddot"), std::string::npos) << e.what();
  }
  x.gamma() = 0;
  x.gamma_dot() = 0.2;  // accelerations may vanish, but the pitch is not steady
  EXPECT_THROW(linear::CheckEquilibrium(RobotA(), Variant::kModified, x, Input{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace twip
