// The DC-motor-driven plant and its exact linearisation, checked against finite differences, the
// closed forms and printed transfer functions of appendix A, and the nonlinear plant.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "twip/drive/dc_motor.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/transfer_function.hpp"
#include "twip/numerics/ode.hpp"

namespace twip {
namespace {

using drive::BackEmfSide;
using drive::MotorParams;
using drive::VoltageInput;
using linear::Complex;
using linear::StateSpace;

// Appendix A, Table 1, in the appendix's own symbols (SI): the independent source of every
// closed form below (the presets are built from the same numbers, mapped to twip's Params).
namespace tab1 {
constexpr double m = 0.2, M = 2.0, r = 0.125, ell = 0.1177868819, W = 0.3061744919;
constexpr double J_w = 0.0015625, J_psi = 0.1708021397, J_phi = 0.04150646975;
constexpr double J_m = 1.08516786e-06, n1 = 30, K_t = 0.0569872414, K_e = 0.0569872414;
constexpr double R = 0.8013959581, L = 0.001690708828, g = 9.81;
constexpr double Jr = n1 * n1 * J_m;                              // n1^2 J_m
constexpr double a11 = (2 * m + M) * r * r + 2 * J_w + 2 * Jr;     // (A33) theta''
constexpr double a12 = M * r * ell - 2 * Jr;                       // (A33)/(A34) coupling
constexpr double a22 = M * ell * ell + J_psi + 2 * Jr;             // (A34) psi''
constexpr double Mgl = M * g * ell;
constexpr double J_yaw = 0.5 * m * W * W + J_phi + W * W / (2 * r * r) * (J_w + Jr);  // (A35)
}  // namespace tab1

const Params& RobotA() { return FindPreset("appendix-a")->params; }
const MotorParams& MotorA() { return drive::FindMotorPreset("appendix-a")->params; }
const Params& RobotNxt() { return FindPreset("nxtway-gs")->params; }
const MotorParams& MotorNxt() { return drive::FindMotorPreset("nxtway-gs")->params; }

// ---- parameters ----

TEST(MotorParams, PresetsAreValidAndPairedWithRobotPresets) {
  ASSERT_EQ(drive::MotorPresets().size(), 2u);
  for (const drive::MotorPreset& mp : drive::MotorPresets()) {
    EXPECT_TRUE(drive::Validate(mp.params).empty()) << mp.name;
    const Preset* robot = FindPreset(mp.name);
    ASSERT_NE(robot, nullptr) << mp.name;
    EXPECT_TRUE(Validate(robot->params).empty()) << mp.name;
  }
  EXPECT_EQ(drive::FindMotorPreset("nosuch"), nullptr);
  // Table 1 mapped: W = 2 l, J_m n1^2 = J_rotor, J_phi = I_zz + 2 I2w.
  EXPECT_DOUBLE_EQ(2 * RobotA().l, tab1::W);
  EXPECT_DOUBLE_EQ(RobotA().J_rotor, tab1::Jr);
  EXPECT_NEAR(RobotA().I_zz + 2 * RobotA().I2w, tab1::J_phi, 1e-17);
  EXPECT_EQ(MotorA().back_emf_side, BackEmfSide::kWheelSide);
  EXPECT_EQ(MotorNxt().L, 0.0);
}

// The appendix's M l^2 sin^2(psi) in (A31)/(A32) is twip's (I_xx + m_ch h^2 - I_zz) sin^2(gamma):
// it assumes I_xx = I_zz, which with Table 1's J_psi and J_phi breaks the triangle inequality
// I_yy <= I_xx + I_zz. That is why the preset's I_xx is a documented choice.
TEST(MotorParams, AppendixImpliedRollInertiaIsNotPhysical) {
  Params p = RobotA();
  p.I_xx = p.I_zz;
  const std::vector<ParamError> errors = Validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "I_yy");
}

TEST(MotorParams, ValidateRejectsEachNonPhysicalKind) {
  const auto first_error = [](MotorParams m) {
    const std::vector<ParamError> e = drive::Validate(m);
    return e.empty() ? std::string("none") : e[0].field + ": " + e[0].message;
  };
  MotorParams m = MotorA();
  EXPECT_EQ(first_error(m), "none");
  m.R = 0;
  EXPECT_EQ(first_error(m), "R: must be positive");
  m = MotorA();
  m.R = -1;
  EXPECT_EQ(first_error(m), "R: must be positive");
  m = MotorA();
  m.L = -1e-3;
  EXPECT_EQ(first_error(m), "L: must not be negative");
  m = MotorA();
  m.K_t = std::nan("");
  EXPECT_EQ(first_error(m), "K_t: must be a finite number");
  m = MotorA();
  m.K_e = std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_error(m), "K_e: must be a finite number");
  m = MotorA();
  m.n1 = 0;
  EXPECT_EQ(first_error(m), "n1: must be positive");
  m = MotorA();
  m.V_max = 0;
  EXPECT_EQ(first_error(m), "V_max: must be positive");
  m.V_max = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_error(m), "V_max: must be a positive number or inf");
  m.V_max = 12;  // a finite supply is fine, as is the default infinity
  EXPECT_EQ(first_error(m), "none");
  m.L = 0;  // no inductance: currents algebraic
  EXPECT_EQ(first_error(m), "none");
}

TEST(MotorParams, FieldTableAndEmfSideNames) {
  std::vector<std::string> names;
  for (const drive::MotorParamField& f : drive::MotorParamFields()) names.emplace_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"L", "R", "K_t", "K_e", "n1", "V_max"}));
  MotorParams m;
  for (const drive::MotorParamField& f : drive::MotorParamFields())
    m.*f.member = 7;  // each distinct
  EXPECT_EQ(m.L + m.R + m.K_t + m.K_e + m.n1 + m.V_max, 42);
  for (BackEmfSide s : {BackEmfSide::kMotorShaft, BackEmfSide::kWheelSide})
    EXPECT_EQ(drive::ParseBackEmfSide(drive::BackEmfSideName(s)), s);
  EXPECT_FALSE(drive::ParseBackEmfSide("shaft").has_value());
}

// ---- the motor ----

// With L = 0 the current is (V - emf)/R and the electrical power splits into the copper loss and
// the EMF's power: V i = R i^2 + emf i. On the motor shaft the EMF's power is exactly the
// mechanical power tau (phi' - gamma') delivered on the wheel-chassis angle; with the printed
// wheel-side EMF it is n1 times smaller (the inconsistency of (A1)).
TEST(DcMotor, AlgebraicCurrentAndPowerBalance) {
  const Params& p = RobotA();
  State q;
  q.gamma() = 0.2;
  q.u() = 0.7;
  q.theta_dot() = -0.4;
  q.gamma_dot() = 0.9;
  const VoltageInput v{3.0, -2.0};
  for (BackEmfSide side : {BackEmfSide::kMotorShaft, BackEmfSide::kWheelSide}) {
    MotorParams m = MotorA();
    m.L = 0;
    m.back_emf_side = side;
    const Eigen::Matrix<double, 9, 1> x = q;
    const drive::MotorOutputs o = drive::CalcMotorOutputs(p, m, x, v);
    const double rel1 = (q.u() - p.l * q.theta_dot()) / p.r_w - q.gamma_dot();  // phi1' - gamma'
    const double rel2 = (q.u() + p.l * q.theta_dot()) / p.r_w - q.gamma_dot();
    const double k = side == BackEmfSide::kMotorShaft ? tab1::K_e * tab1::n1 : tab1::K_e;
    EXPECT_NEAR(o.i1, (v.V1 - k * rel1) / tab1::R, 1e-13);
    EXPECT_NEAR(o.i2, (v.V2 - k * rel2) / tab1::R, 1e-13);
    EXPECT_NEAR(o.omega1, tab1::n1 * rel1, 1e-13);
    EXPECT_NEAR(o.tau1, tab1::n1 * tab1::K_t * o.i1, 1e-13);
    const double mech = o.tau1 * rel1 + o.tau2 * rel2;
    const double emf_power = o.P1 + o.P2 - tab1::R * (o.i1 * o.i1 + o.i2 * o.i2);
    EXPECT_NEAR(emf_power, side == BackEmfSide::kMotorShaft ? mech : mech / tab1::n1, 1e-12);
    // The driven plant is the torque plant under these torques.
    const Eigen::Matrix<double, 9, 1> xd =
        drive::CalcDrivenTimeDerivatives(p, m, Variant::kModified, x, v);
    const State xt = CalcTimeDerivatives(p, Variant::kModified, q, Input{o.tau1, o.tau2});
    EXPECT_EQ(xd, xt);
  }
}

// With inductance the currents are states, di/dt = (V - R i - emf)/L; voltages clamp at V_max.
TEST(DcMotor, CurrentRatesAndSaturation) {
  const Params& p = RobotA();
  MotorParams m = MotorA();
  m.V_max = 5;
  Eigen::Matrix<double, 11, 1> x = Eigen::Matrix<double, 11, 1>::Zero();
  x[kU] = 0.5;  // both wheels at phi' = u/r, chassis still
  x[drive::kI1] = 1.5;
  x[drive::kI2] = -0.5;
  const VoltageInput v{9.0, -3.0};  // V1 clamps to 5 V
  const auto xd = drive::CalcDrivenTimeDerivatives(p, m, Variant::kModified, x, v);
  const double emf = tab1::K_e * 0.5 / tab1::r;  // wheel side, as the preset
  EXPECT_NEAR(xd[drive::kI1], (5.0 - tab1::R * 1.5 - emf) / tab1::L, 1e-10);
  EXPECT_NEAR(xd[drive::kI2], (-3.0 + tab1::R * 0.5 - emf) / tab1::L, 1e-10);
  const drive::MotorOutputs o = drive::CalcMotorOutputs(p, m, x, v);
  EXPECT_EQ(o.V1, 5.0);
  EXPECT_EQ(o.i1, 1.5);
  EXPECT_DOUBLE_EQ(o.P1, 7.5);
  // The state size must match the inductance.
  EXPECT_THROW(drive::CalcDrivenTimeDerivatives(p, MotorNxt(), Variant::kModified, x, v),
               std::invalid_argument);
}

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
  std::printf("AD vs central FD, worst relative: torque %.2e, voltage L>0 %.2e, L=0 %.2e\n",
              worst_torque, worst_voltage_l, worst_voltage_0);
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

// ---- transfer functions ----

// Coordinates z = T x that separate the forward/pitch and the yaw subsystems: the mean and the
// half-difference (2 - 1) of the wheel angles and, if present, of the currents, in the rows of
// phi1/phi2 and i1/i2. T and its inverse are both exact in binary.
struct Coordinates {
  Eigen::MatrixXd T, Ti;
};
Coordinates MeanDifference(int n) {
  Coordinates c{Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n)};
  for (auto [a, b] :
       {std::pair{int(kPhi1), int(kPhi2)}, std::pair{int(drive::kI1), int(drive::kI2)}}) {
    if (b >= n) continue;
    c.T(a, a) = 0.5, c.T(a, b) = 0.5;    // mean
    c.T(b, a) = -0.5, c.T(b, b) = 0.5;   // half difference
    c.Ti(a, a) = 1, c.Ti(a, b) = -1;     // x_a = mean - half difference
    c.Ti(b, a) = 1, c.Ti(b, b) = 1;      // x_b = mean + half difference
  }
  return c;
}

// The SISO system from input combination b_in (of sys's inputs) to the output row c_out (over
// sys's states), restricted to the z coordinates `keep` after checking that they form an
// invariant subsystem (no z_keep' depends on another z) that the output sees alone. Its transfer
// function is the channel's with the modes it cannot see cancelled: the form the appendix prints.
StateSpace Restrict(const StateSpace& sys, const Coordinates& z, const std::vector<int>& keep,
                    const Eigen::VectorXd& b_in, const Eigen::RowVectorXd& c_out) {
  const Eigen::MatrixXd Az = z.T * sys.A * z.Ti;
  const Eigen::VectorXd bz = z.T * sys.B * b_in;
  const Eigen::RowVectorXd cz = c_out * z.Ti;
  const double round_off = 1e-14 * Az.cwiseAbs().maxCoeff();
  const int n = static_cast<int>(keep.size());
  StateSpace r;
  r.A.resize(n, n);
  r.B.resize(n, 1);
  r.C.resize(1, n);
  r.D = Eigen::MatrixXd::Zero(1, 1);
  std::vector<bool> kept(sys.states(), false);
  for (int k : keep) kept[k] = true;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < sys.states(); ++j) {
      if (!kept[j]) {
        EXPECT_LE(std::abs(Az(keep[i], j)), round_off) << keep[i] << " depends on " << j;
      }
    }
    for (int j = 0; j < n; ++j) r.A(i, j) = Az(keep[i], keep[j]);
    r.B(i, 0) = bz[keep[i]];
    r.C(0, i) = cz[keep[i]];
  }
  for (int j = 0; j < sys.states(); ++j) {
    if (!kept[j]) {
      EXPECT_EQ(cz[j], 0.0) << "output sees state " << j;
    }
  }
  return r;
}

Eigen::RowVectorXd Row(const StateSpace& sys, int output) { return sys.C.row(output); }
Eigen::VectorXd Unit(int n, int i) { return Eigen::VectorXd::Unit(n, i); }

// Four significant digits of a printed coefficient: half a unit in its 4th digit.
double FourDigits(double printed) {
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(printed))) - 3);
}

void ExpectPrinted(const linear::Polynomial& p, const std::vector<double>& printed,
                   const char* what) {
  ASSERT_EQ(p.coeffs.size(), printed.size()) << what;
  for (std::size_t k = 0; k < printed.size(); ++k) {
    if (printed[k] == 0) {
      EXPECT_EQ(p.coeffs[k], 0.0) << what << " coefficient " << k;
    } else {
      EXPECT_NEAR(p.coeffs[k], printed[k], FourDigits(printed[k])) << what << " coefficient " << k;
    }
  }
}

class AppendixTransferFunctions : public ::testing::Test {
 protected:
  void SetUp() override {
    const linear::VoltageOperatingPoint op =
        linear::FindEquilibrium(RobotA(), MotorA(), Variant::kModified);
    sys = linear::LinearizeVoltagePlant(RobotA(), MotorA(), Variant::kModified, op.x, op.v);
    T = MeanDifference(11);
  }
  static constexpr int kVl = 0, kVr = 1;  // V1 = V_l drives wheel 1 (left), V2 = V_r wheel 2
  StateSpace sys;
  Coordinates T;
  // Forward/pitch subsystem: gamma, mean wheel angle, u, gamma', mean current (in z = T x).
  const std::vector<int> forward{kGamma, kPhi1, kU, kGammaDot, drive::kI1};
  const std::vector<int> pitch{kGamma, kU, kGammaDot, drive::kI1};
  // Yaw subsystem: theta, theta', half-difference current.
  const std::vector<int> yaw{kTheta, kThetaDot, drive::kI2};
};

// (A45)-(A47) with the back-EMF on the wheel side (the preset; the motor-shaft EMF would give
// s^4 + 474.0 s^3 + 1.324e5 s^2 - 5994 s - 1.027e6 and s^3 + 474.0 s^2 + 8.865e4 s).
//
// Every printed coefficient is matched to four significant digits except the second of each
// denominator: printed 473.8 in (A45)/(A46) and 474.2 in (A47), where the plant gives
// 473.99998 = R/L exactly (with f_bw = 0 it is minus the trace of A). No single friction value
// explains both: f_bw = -0.0026 (negative) would give 473.8 but move 4402 to 4307, f_bw = +0.0039
// would give 474.2 but move 2955 to 3050. Both printed values are 474 to three significant
// digits, so each is tested against its own value to +-0.25 (the data allow no more), and the
// coefficient against R/L to 1e-10. The printed "-7.894e-11 s" in (A45) is round-off of a zero
// coefficient: ours is exactly 0 after ToTransferFunction's clean-up.
TEST_F(AppendixTransferFunctions, ReproduceA45ToA47) {
  using namespace tab1;
  const int wheel = linear::OutputIndex(sys, "wheel_angle");
  const int gamma = linear::OutputIndex(sys, "gamma");
  const int theta = linear::OutputIndex(sys, "theta");
  const auto g11 = linear::ToTransferFunction(
      Restrict(sys, T, forward, Unit(2, kVr), Row(sys, wheel)), 0, 0);
  const auto g21 = linear::ToTransferFunction(
      Restrict(sys, T, pitch, Unit(2, kVr), Row(sys, gamma)), 0, 0);
  const auto g31 = linear::ToTransferFunction(
      Restrict(sys, T, yaw, Unit(2, kVr), Row(sys, theta)), 0, 0);
  std::printf("G11 = %s\nG21 = %s\nG31 = %s\n", linear::FormatTransferFunction(g11, 8).c_str(),
              linear::FormatTransferFunction(g21, 8).c_str(),
              linear::FormatTransferFunction(g31, 8).c_str());

  ExpectPrinted(g11.num, {2.963e4, 0, -3.003e5}, "G11 num");  // printed -7.894e-11 s: round-off
  ExpectPrinted(g21.num, {-9106, 0}, "G21 num");
  ExpectPrinted(g31.num, {2.117e4}, "G31 num");
  const double R_over_L = R / L;
  ASSERT_EQ(g11.den.coeffs.size(), 6u);
  ASSERT_EQ(g21.den.coeffs.size(), 5u);
  ASSERT_EQ(g31.den.coeffs.size(), 4u);
  for (const auto* den : {&g11.den, &g21.den}) {
    EXPECT_NEAR(den->coeffs[1], 473.8, 0.25);
    EXPECT_NEAR(den->coeffs[1], R_over_L, 1e-10 * R_over_L);
  }
  EXPECT_NEAR(g31.den.coeffs[1], 474.2, 0.25);
  EXPECT_NEAR(g31.den.coeffs[1], R_over_L, 1e-10 * R_over_L);
  // The other coefficients to four digits (the 2nd is replaced by its measured value).
  ExpectPrinted(g11.den, {1, g11.den.coeffs[1], 4402, -5994, -3.423e4, 0}, "G11 den");
  ExpectPrinted(g21.den, {1, g21.den.coeffs[1], 4402, -5994, -3.423e4}, "G21 den");
  ExpectPrinted(g31.den, {1, g31.den.coeffs[1], 2955, 0}, "G31 den");
}

// The measured claim above for the one physical sign: f_bw = b_axle = 0.0039 lifts the yaw's
// R/L to the printed 474.2 but moves 2955 to 3050 and pushes the pitch's 474.0 further from its
// printed 473.8 (a negative f_bw, which Validate rejects, would be needed for that one).
TEST_F(AppendixTransferFunctions, NoFrictionValueExplainsBoth4738And4742) {
  Params p = RobotA();
  p.b_axle = 0.0039;
  const StateSpace s = linear::LinearizeVoltagePlant(p, MotorA(), Variant::kModified,
                                                     Eigen::VectorXd::Zero(11), {});
  const auto g31 =
      linear::ToTransferFunction(Restrict(s, T, yaw, Unit(2, kVr), Row(s, kTheta)), 0, 0);
  const auto g21 =
      linear::ToTransferFunction(Restrict(s, T, pitch, Unit(2, kVr), Row(s, kGamma)), 0, 0);
  EXPECT_NEAR(g31.den.coeffs[1], 474.2, FourDigits(474.2));
  EXPECT_NEAR(g31.den.coeffs[2], 3050, 1);  // printed: 2955
  EXPECT_GT(g21.den.coeffs[1], 474.2);      // printed: 473.8
}

// Which back-EMF convention the printed TFs use. The yaw channel has a closed form: with the
// half-difference current i_h = (i2 - i1)/2, J_yaw theta'' = (W/r) n1 K_t i_h and
// L i_h' = V_h - R i_h - k_e (W/2r) theta', so its denominator is
// s^3 + (R/L) s^2 + W^2 n1 K_t k_e / (2 r^2 J_yaw L) s, with k_e = K_e (wheel side) or K_e n1
// (motor shaft). Only the wheel side gives the printed 2955; the motor shaft gives n1 times that,
// and its pitch denominator s^4 + 474.0 s^3 + 1.324e5 s^2 - 5994 s - 1.027e6 misses (A46) too.
TEST_F(AppendixTransferFunctions, OnlyTheWheelSideBackEmfReproducesThePrintedDenominators) {
  using namespace tab1;
  for (BackEmfSide side : {BackEmfSide::kWheelSide, BackEmfSide::kMotorShaft}) {
    MotorParams m = MotorA();
    m.back_emf_side = side;
    const StateSpace s = linear::LinearizeVoltagePlant(RobotA(), m, Variant::kModified,
                                                       Eigen::VectorXd::Zero(11), {});
    const auto g31 = linear::ToTransferFunction(
        Restrict(s, T, yaw, Unit(2, kVr), Row(s, kTheta)), 0, 0);
    const auto g21 = linear::ToTransferFunction(
        Restrict(s, T, pitch, Unit(2, kVr), Row(s, kGamma)), 0, 0);
    const double k_e = side == BackEmfSide::kWheelSide ? K_e : K_e * n1;
    const double c = W * W * n1 * K_t * k_e / (2 * r * r * J_yaw * L);
    EXPECT_NEAR(g31.den.coeffs[2], c, 1e-10 * c);  // round-off of a 3x3 eigen-decomposition
    const bool printed = std::abs(g31.den.coeffs[2] - 2955) <= FourDigits(2955) &&
                         std::abs(g21.den.coeffs[2] - 4402) <= FourDigits(4402) &&
                         std::abs(g21.den.coeffs[4] + 3.423e4) <= FourDigits(3.423e4);
    EXPECT_EQ(printed, side == BackEmfSide::kWheelSide) << drive::BackEmfSideName(side);
    std::printf("%s EMF: G21 = %s, G31 = %s\n", std::string(drive::BackEmfSideName(side)).c_str(),
                linear::FormatTransferFunction(g21).c_str(),
                linear::FormatTransferFunction(g31).c_str());
  }
}

// G11 = G12, G21 = G22, G31 = -G32 on the full 11-state model (no reduction): the two motors act
// symmetrically on the forward/pitch motion and antisymmetrically on the yaw.
TEST_F(AppendixTransferFunctions, SymmetryBetweenTheMotors) {
  for (const char* out : {"wheel_angle", "gamma", "theta"}) {
    const int o = linear::OutputIndex(sys, out);
    const auto right = linear::ToTransferFunction(sys, kVr, o);
    const auto left = linear::ToTransferFunction(sys, kVl, o);
    const double sign = std::string(out) == "theta" ? -1 : 1;
    ASSERT_EQ(right.num.coeffs.size(), left.num.coeffs.size()) << out;
    double scale = 0;
    for (double c : right.num.coeffs) scale = std::max(scale, std::abs(c));
    double worst = 0;
    for (std::size_t k = 0; k < right.num.coeffs.size(); ++k) {
      EXPECT_NEAR(right.num.coeffs[k], sign * left.num.coeffs[k], 1e-10 * scale) << out << " " << k;
      worst = std::max(worst, std::abs(right.num.coeffs[k] - sign * left.num.coeffs[k]) / scale);
    }
    std::printf("%s: V_r vs V_l numerators differ by %.1e of the largest coefficient\n", out,
                worst);
    EXPECT_EQ(right.den.coeffs, left.den.coeffs) << out;  // det(sI - A): one computation
  }
}

// The appendix's loop transfer functions, from twip's torque-driven linear model at upright, as
// ratios of channels N_a(s)/N_b(s) of one subsystem (the denominators are the same), evaluated
// at test frequencies and compared with the closed forms. Table 1 symbols; s_k off the poles.
TEST(AppendixLoopTransferFunctions, HcGmHvGtAndHd) {
  using namespace tab1;
  const StateSpace sys = linear::LinearizeTorquePlant(RobotA(), Variant::kModified, State(), {});
  const Coordinates T = MeanDifference(9);
  const std::vector<int> forward{kGamma, kPhi1, kU,
                                 kGammaDot};  // gamma, mean wheel angle, u, gamma'
  const int wheel = linear::OutputIndex(sys, "wheel_angle");
  const Eigen::RowVectorXd c_wheel = Row(sys, wheel);
  const Eigen::RowVectorXd c_gamma = Row(sys, kGamma);
  const Eigen::RowVectorXd c_motor = c_wheel - c_gamma;  // theta_m = theta - psi, (A5)-(A7)
  const Eigen::VectorXd tau1 = Unit(2, 0);
  const auto num = [&](const Eigen::RowVectorXd& c, const Eigen::VectorXd& b,
                       const std::vector<int>& keep) {
    return linear::ToTransferFunction(Restrict(sys, T, keep, b, c), 0, 0).num;
  };
  const linear::Polynomial n_wheel = num(c_wheel, tau1, forward);
  const linear::Polynomial n_gamma = num(c_gamma, tau1, forward);
  const linear::Polynomial n_motor = num(c_motor, tau1, forward);
  const linear::Polynomial den = linear::ToTransferFunction(
      Restrict(sys, T, forward, tau1, c_gamma), 0, 0).den;

  const double B = (2 * m + M) * r * r + M * r * ell + 2 * J_w;             // a11 + a12
  const double A_c = (2 * m + M) * r * r + 2 * J_w + 2 * M * r * ell + M * ell * ell + J_psi;
  for (Complex s : {Complex(0, 0.7), Complex(0, 3.1), Complex(1.3, 0), Complex(-0.4, 2.2),
                    Complex(0, 25)}) {
    const auto close = [&](Complex got, Complex want, const char* what) {
      // 1e-10: both sides are round-off-exact rational functions of the same data.
      EXPECT_LT(std::abs(got - want), 1e-10 * std::abs(want)) << what << " at s = " << s;
    };
    // H_c = s theta_m / (s psi), theta_m the wheel-chassis angle of (A5) (the motor shaft turns
    // n1 times as fast): correct as printed.
    close(n_motor(s) / n_gamma(s), (-A_c * s * s + Mgl) / (B * s * s), "H_c");
    // G_m = s psi / T_psi with T_psi = -(tau1 + tau2) = -tau1 here: correct as printed.
    close(-s * n_gamma(s) / den(s),
          B * s / (a11 * (a22 * s * s - Mgl) - a12 * a12 * s * s), "G_m");
    // H_v = r s theta / psi: correct as printed.
    close(r * s * n_wheel(s) / n_gamma(s),
          r * (-(J_psi + M * ell * ell + M * r * ell) * s * s + Mgl) / (B * s), "H_v");
    // (A43) H_d as printed, [(2m+M)r^2 + 2J_w + 2Mrl + Ml^2 + J_w] s^2 - Mgl over
    // (Mrl + Ml^2 + J_w) s^2 - Mgl, is the forward-motion ratio theta_m/theta with J_psi
    // misprinted as J_w (twice). Corrected, it holds in forward motion:
    close(n_motor(s) / n_wheel(s),
          (A_c * s * s - Mgl) / ((M * r * ell + M * ell * ell + J_psi) * s * s - Mgl),
          "H_d corrected (forward motion)");
  }
  // The printed (A43) is not the model's: at high frequency it tends to 2.19, the model to 1.31.
  const Complex s_hi(0, 25);
  const Complex printed_hd =
      (((2 * m + M) * r * r + 2 * J_w + 2 * M * r * ell + M * ell * ell + J_w) * s_hi * s_hi -
       Mgl) /
      ((M * r * ell + M * ell * ell + J_w) * s_hi * s_hi - Mgl);
  EXPECT_GT(std::abs(n_motor(s_hi) / n_wheel(s_hi) - printed_hd), 0.3 * std::abs(printed_hd));
  // In steering (tau2 = -tau1, the situation (A42)-(A43) describe) the linear pitch is not
  // excited at all, so theta_m^l / theta_l = 1 rather than (A43).
  const Eigen::VectorXd steer(Eigen::Vector2d(-1, 1));
  StateSpace steered = sys;
  steered.B = sys.B * steer;
  steered.D = sys.D.col(0);
  steered.input_names = {"steer"};
  steered.input_units = {"N*m"};
  EXPECT_EQ(linear::ToTransferFunction(steered, 0, kGamma).num.coeffs, std::vector<double>{0.0});

  // G_t = s phi / T_phi with T_phi = (W/2r) tau2: correct as printed, 1/(J_yaw s).
  const std::vector<int> yaw{kTheta, kThetaDot};
  const auto gt =
      linear::ToTransferFunction(Restrict(sys, T, yaw, Unit(2, 1), Row(sys, kTheta)), 0, 0);
  for (Complex s : {Complex(0, 0.5), Complex(2.0, 1.0)}) {
    const Complex got = s * gt.num(s) / gt.den(s) / (W / (2 * r));
    EXPECT_LT(std::abs(got - 1.0 / (J_yaw * s)), 1e-12 * std::abs(1.0 / (J_yaw * s))) << s;
  }
}

// ---- linear vs nonlinear ----

// Max over 0..0.3 s of the state difference between the nonlinear voltage-driven plant and its
// linearisation at upright rest, for voltage steps (V1, V2) = a (w1, w2).
double LinearisationError(double a, double w1, double w2) {
  constexpr int N = 11;
  const Params& p = RobotA();
  const MotorParams& m = MotorA();
  const StateSpace s = linear::LinearizeVoltagePlant(p, m, Variant::kModified,
                                                     Eigen::VectorXd::Zero(N), {});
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
    std::printf("a doubling %zu: error %.3e -> %.3e, ratio %.4f\n", k, err[k - 1], err[k],
                err[k] / err[k - 1]);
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
    std::printf("equal steps, doubling %zu: ratio %.4f\n", k, err[k] / err[k - 1]);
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
