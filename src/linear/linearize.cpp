#include "twip/linear/linearize.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>
#include <vector>

#include "twip/common/text.hpp"

namespace twip::linear {
namespace {

// Forward-mode AD with K fixed-size derivatives: constants get zero derivatives (a dynamic size
// would leave them empty).
template <int K>
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, K, 1>>;

constexpr std::string_view kWheelAngle = "wheel_angle";

void Require(const std::vector<ParamError>& errors, const char* what) {
  if (errors.empty()) return;
  std::string msg = std::string(what) + ": invalid parameters:";
  for (const ParamError& e : errors) msg += " " + e.field + " " + e.message + ";";
  throw std::invalid_argument(msg);
}

// Jacobians of xd = f(x, u1, u2) at (x0, u0), seeding the N states and 2 inputs as the K = N + 2
// independent variables.
template <int N, class F>
void FillJacobians(F&& f, const Eigen::Matrix<double, N, 1>& x0, double u1, double u2,
                   StateSpace& sys) {
  constexpr int K = N + 2;
  Eigen::Matrix<AD<K>, N, 1> x;
  for (int i = 0; i < N; ++i) x[i] = AD<K>(x0[i], K, i);
  const Eigen::Matrix<AD<K>, N, 1> xd = f(x, AD<K>(u1, K, N), AD<K>(u2, K, N + 1));
  sys.A.resize(N, N);
  sys.B.resize(N, 2);
  for (int i = 0; i < N; ++i) {
    sys.A.row(i) = xd[i].derivatives().template head<N>().transpose();
    sys.B.row(i) = xd[i].derivatives().template tail<2>().transpose();
  }
}

// Names and units of states and inputs; outputs every state and the mean wheel angle.
template <std::size_t N>
void NameSignals(const std::array<std::string_view, N>& names,
                 const std::array<std::string_view, N>& units, int n, const char* in1,
                 const char* in2, const char* in_unit, StateSpace& sys) {
  for (int i = 0; i < n; ++i) {
    sys.state_names.emplace_back(names[i]);
    sys.state_units.emplace_back(units[i]);
  }
  sys.input_names = {in1, in2};
  sys.input_units = {in_unit, in_unit};
  sys.output_names = sys.state_names;
  sys.output_units = sys.state_units;
  sys.output_names.emplace_back(kWheelAngle);
  sys.output_units.emplace_back("rad");
  sys.C = Eigen::MatrixXd::Zero(n + 1, n);
  sys.C.topRows(n).setIdentity();
  sys.C(n, kPhi1) = 0.5;
  sys.C(n, kPhi2) = 0.5;
  sys.D = Eigen::MatrixXd::Zero(n + 1, 2);
}

template <int N>
StateSpace LinearizeVoltage(const Params& p, const drive::MotorParams& m, Variant variant,
                            const Eigen::VectorXd& x0, const drive::VoltageInput& v0) {
  StateSpace sys;
  const Eigen::Matrix<double, N, 1> x = x0;
  FillJacobians<N>(
      [&](const auto& xa, const auto& v1, const auto& v2) {
        using S = std::decay_t<decltype(v1)>;
        return drive::CalcDrivenTimeDerivatives(p, m, variant, xa, drive::VoltageInputT<S>{v1, v2});
      },
      x, v0.V1, v0.V2, sys);
  NameSignals(drive::kDrivenStateNames, drive::kDrivenStateUnits, N, "V1", "V2", "V", sys);
  sys.Validate();
  return sys;
}

// Newton's method for residual(z) = 0 with the Jacobian by AD. Returns the last iterate; the
// caller checks the residual there (so a failure is reported in the problem's own terms).
template <int K, class F>
Eigen::Matrix<double, K, 1> SolveNewton(F&& residual, Eigen::Matrix<double, K, 1> z,
                                        const char* what) {
  for (int iter = 0; iter < 50; ++iter) {
    Eigen::Matrix<AD<K>, K, 1> za;
    for (int k = 0; k < K; ++k) za[k] = AD<K>(z[k], K, k);
    const Eigen::Matrix<AD<K>, K, 1> r = residual(za);
    Eigen::Matrix<double, K, 1> rv;
    Eigen::Matrix<double, K, K> J;
    for (int k = 0; k < K; ++k) {
      rv[k] = r[k].value();
      J.row(k) = r[k].derivatives().transpose();
    }
    if (!rv.allFinite() || !J.allFinite())
      throw std::invalid_argument(std::string(what) + ": non-finite residual in Newton's method");
    if (rv.isZero(0)) break;
    const Eigen::FullPivLU<Eigen::Matrix<double, K, K>> lu(J);
    if (!lu.isInvertible())
      throw std::invalid_argument(std::string(what) +
                                  ": singular Jacobian, no isolated equilibrium");
    const Eigen::Matrix<double, K, 1> step = lu.solve(rv);
    z -= step;
    // Quadratic convergence: once the step is at round-off the residual is too.
    if (step.norm() <= 1e-15 * (1 + z.norm())) break;
  }
  return z;
}

std::string Num(double v) { return common::FormatSignificant(v, 6); }

void CheckSpeeds(double u0, double theta_dot0) {
  if (!std::isfinite(u0) || !std::isfinite(theta_dot0))
    throw std::invalid_argument("FindEquilibrium: speeds u0, theta_dot0 must be finite");
}

void CheckPitch(double gamma) {
  if (!(std::abs(gamma) < std::numbers::pi / 2))
    throw std::invalid_argument("FindEquilibrium: no equilibrium, the pitch needed (" + Num(gamma) +
                                " rad) is beyond +-pi/2");
}

// Throws unless every residual entry is within tol.
Eigen::VectorXd Report(const Eigen::VectorXd& r, std::span<const std::string_view> names,
                       double tol) {
  Eigen::Index k = 0;
  const double worst = r.cwiseAbs().maxCoeff(&k);
  if (!(worst <= tol))
    throw std::invalid_argument("not an equilibrium: " + std::string(names[k]) + " = " + Num(r[k]) +
                                " (tolerance " + Num(tol) + ")");
  return r;
}

constexpr std::array<std::string_view, 6> kResidualNames{"gamma_dot",  "u_dot",  "theta_ddot",
                                                         "gamma_ddot", "i1_dot", "i2_dot"};

template <int N>
VoltageOperatingPoint FindVoltageEquilibrium(const Params& p, const drive::MotorParams& m,
                                             Variant variant, double u0, double theta_dot0) {
  // Unknowns: gamma, V1, V2 (and i1, i2); residuals: u', theta'', gamma'' (and i1', i2').
  constexpr int K = N - 6;
  drive::MotorParams unlimited = m;  // the supply limit is checked on the solution instead
  unlimited.V_max = std::numeric_limits<double>::infinity();
  const auto residual = [&](const Eigen::Matrix<AD<K>, K, 1>& z) {
    Eigen::Matrix<AD<K>, N, 1> x = Eigen::Matrix<AD<K>, N, 1>::Zero();
    x[kGamma] = z[0];
    x[kU] = u0;
    x[kThetaDot] = theta_dot0;
    if constexpr (N == drive::kDrivenStateSize) {
      x[drive::kI1] = z[3];
      x[drive::kI2] = z[4];
    }
    const Eigen::Matrix<AD<K>, N, 1> xd = drive::CalcDrivenTimeDerivatives(
        p, unlimited, variant, x, drive::VoltageInputT<AD<K>>{z[1], z[2]});
    Eigen::Matrix<AD<K>, K, 1> r;
    r.template head<3>() << xd[kU], xd[kThetaDot], xd[kGammaDot];
    if constexpr (K > 3) r.template tail<2>() = xd.template tail<2>();
    return r;
  };
  const Eigen::Matrix<double, K, 1> z =
      SolveNewton<K>(residual, Eigen::Matrix<double, K, 1>::Zero(), "FindEquilibrium");
  CheckPitch(z[0]);
  VoltageOperatingPoint op;
  op.x = Eigen::VectorXd::Zero(N);
  op.x[kGamma] = z[0];
  op.x[kU] = u0;
  op.x[kThetaDot] = theta_dot0;
  if constexpr (N == drive::kDrivenStateSize) {
    op.x[drive::kI1] = z[3];
    op.x[drive::kI2] = z[4];
  }
  op.v = {z[1], z[2]};
  if (std::abs(op.v.V1) > m.V_max || std::abs(op.v.V2) > m.V_max)
    throw std::invalid_argument("FindEquilibrium: no equilibrium, it needs V1 = " + Num(op.v.V1) +
                                " V, V2 = " + Num(op.v.V2) +
                                " V, beyond the supply limit V_max = " + Num(m.V_max) + " V");
  CheckEquilibrium(p, m, variant, op.x, op.v);
  return op;
}

template <int N>
Eigen::VectorXd VoltageResidual(const Params& p, const drive::MotorParams& m, Variant variant,
                                const Eigen::VectorXd& x, const drive::VoltageInput& v) {
  const Eigen::Matrix<double, N, 1> xs = x;
  const Eigen::Matrix<double, N, 1> xd = drive::CalcDrivenTimeDerivatives(p, m, variant, xs, v);
  Eigen::VectorXd r(N - 5);
  r.head<4>() << xs[kGammaDot], xd[kU], xd[kThetaDot], xd[kGammaDot];
  if constexpr (N > kStateSize) r.tail<2>() = xd.template tail<2>();
  return r;
}

void CheckDrivenSize(const drive::MotorParams& m, const Eigen::VectorXd& x, const char* what) {
  if (x.size() != drive::DrivenStateSize(m))
    throw std::invalid_argument(std::string(what) + ": the driven state needs " +
                                std::to_string(drive::DrivenStateSize(m)) +
                                " components for these motors (L " + (m.L > 0 ? "> 0" : "= 0") +
                                "), got " + std::to_string(x.size()));
  if (!x.allFinite()) throw std::invalid_argument(std::string(what) + ": non-finite state");
}

}  // namespace

StateSpace LinearizeTorquePlant(const Params& p, Variant variant, const State& x0,
                                const Input& u0) {
  Require(Validate(p), "LinearizeTorquePlant");
  if (!x0.allFinite() || !std::isfinite(u0.tau1) || !std::isfinite(u0.tau2))
    throw std::invalid_argument("LinearizeTorquePlant: non-finite operating point");
  StateSpace sys;
  const Eigen::Matrix<double, kStateSize, 1> x = x0;
  FillJacobians<kStateSize>(
      [&](const auto& xa, const auto& t1, const auto& t2) {
        using S = std::decay_t<decltype(t1)>;
        const StateT<S> xs = xa;
        return Eigen::Matrix<S, kStateSize, 1>(
            CalcTimeDerivatives(p, variant, xs, InputT<S>{t1, t2}));
      },
      x, u0.tau1, u0.tau2, sys);
  NameSignals(kStateNames, kStateUnits, kStateSize, "tau1", "tau2", "N*m", sys);
  sys.Validate();
  return sys;
}

StateSpace LinearizeVoltagePlant(const Params& p, const drive::MotorParams& m, Variant variant,
                                 const Eigen::VectorXd& x0, const drive::VoltageInput& v0) {
  Require(Validate(p), "LinearizeVoltagePlant");
  Require(drive::Validate(m), "LinearizeVoltagePlant");
  CheckDrivenSize(m, x0, "LinearizeVoltagePlant");
  if (!std::isfinite(v0.V1) || !std::isfinite(v0.V2))
    throw std::invalid_argument("LinearizeVoltagePlant: non-finite voltages");
  return m.L > 0 ? LinearizeVoltage<drive::kDrivenStateSize>(p, m, variant, x0, v0)
                 : LinearizeVoltage<kStateSize>(p, m, variant, x0, v0);
}

TorqueOperatingPoint FindEquilibrium(const Params& p, Variant variant, double u0,
                                     double theta_dot0) {
  Require(Validate(p), "FindEquilibrium");
  CheckSpeeds(u0, theta_dot0);
  // Unknowns gamma, tau1, tau2; residuals u', theta'', gamma''.
  const auto residual = [&](const Eigen::Matrix<AD<3>, 3, 1>& z) {
    StateT<AD<3>> x;
    x.gamma() = z[0];
    x.u() = u0;
    x.theta_dot() = theta_dot0;
    const AccelerationsT<AD<3>> a = CalcAccelerations(p, variant, x, InputT<AD<3>>{z[1], z[2]});
    return Eigen::Matrix<AD<3>, 3, 1>(a.u_dot, a.theta_ddot, a.gamma_ddot);
  };
  const Eigen::Vector3d z = SolveNewton<3>(residual, Eigen::Vector3d::Zero(), "FindEquilibrium");
  CheckPitch(z[0]);
  TorqueOperatingPoint op;
  op.x.gamma() = z[0];
  op.x.u() = u0;
  op.x.theta_dot() = theta_dot0;
  op.u = {z[1], z[2]};
  CheckEquilibrium(p, variant, op.x, op.u);
  return op;
}

VoltageOperatingPoint FindEquilibrium(const Params& p, const drive::MotorParams& m, Variant variant,
                                      double u0, double theta_dot0) {
  Require(Validate(p), "FindEquilibrium");
  Require(drive::Validate(m), "FindEquilibrium");
  CheckSpeeds(u0, theta_dot0);
  return m.L > 0 ? FindVoltageEquilibrium<drive::kDrivenStateSize>(p, m, variant, u0, theta_dot0)
                 : FindVoltageEquilibrium<kStateSize>(p, m, variant, u0, theta_dot0);
}

Eigen::VectorXd CheckEquilibrium(const Params& p, Variant variant, const State& x, const Input& u,
                                 double tol) {
  const AccelerationsT<double> a = CalcAccelerations(p, variant, x, u);
  Eigen::VectorXd r(4);
  r << x.gamma_dot(), a.u_dot, a.theta_ddot, a.gamma_ddot;
  return Report(r, kResidualNames, tol);
}

Eigen::VectorXd CheckEquilibrium(const Params& p, const drive::MotorParams& m, Variant variant,
                                 const Eigen::VectorXd& x, const drive::VoltageInput& v,
                                 double tol) {
  CheckDrivenSize(m, x, "CheckEquilibrium");
  const Eigen::VectorXd r = m.L > 0 ? VoltageResidual<drive::kDrivenStateSize>(p, m, variant, x, v)
                                    : VoltageResidual<kStateSize>(p, m, variant, x, v);
  return Report(r, kResidualNames, tol);
}

StateSpace LinearizeAtSteadyMotion(const Params& p, const drive::MotorParams* motor,
                                   Variant variant, double u0, double theta_dot0,
                                   Eigen::VectorXd* x0, std::array<double, 2>* input0) {
  if (motor) {
    const VoltageOperatingPoint op = FindEquilibrium(p, *motor, variant, u0, theta_dot0);
    if (x0) *x0 = op.x;
    if (input0) *input0 = {op.v.V1, op.v.V2};
    return LinearizeVoltagePlant(p, *motor, variant, op.x, op.v);
  }
  const TorqueOperatingPoint op = FindEquilibrium(p, variant, u0, theta_dot0);
  if (x0) *x0 = op.x;
  if (input0) *input0 = {op.u.tau1, op.u.tau2};
  return LinearizeTorquePlant(p, variant, op.x, op.u);
}

}  // namespace twip::linear
