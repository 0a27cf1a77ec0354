// Exact linearisation of the robot by forward-mode automatic differentiation, and its operating
// points (equilibria).
//
// The Jacobians are those of twip::CalcTimeDerivatives (torque-driven plant) and
// twip::drive::CalcDrivenTimeDerivatives (voltage-driven plant) evaluated with
// Eigen::AutoDiffScalar: exact to round-off, no finite-difference step. Nothing here restates the
// equations of motion.
#pragma once

#include <Eigen/Core>
#include <array>

#include "twip/drive/dc_motor.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace twip::linear {

/// Linearisation of the torque-driven plant x' = f(x, tau) about (x0, u0):
/// A = df/dx, B = df/dtau at that point, for perturbations dx = x - x0, du = tau - u0.
///
/// States: twip::kStateNames (x, y [m], theta, gamma, phi1, phi2 [rad], u [m/s], theta_dot,
/// gamma_dot [rad/s]); inputs "tau1", "tau2" [N*m] (wheel 1 left, wheel 2 right); outputs: every
/// state, then "wheel_angle" = (phi1 + phi2)/2 [rad] (the appendix's mean wheel angle theta), so
/// C = [I; 0 0 0 0 1/2 1/2 0 0 0], D = 0.
/// (x0, u0) need not be an equilibrium (then f(x0, u0) != 0 is the affine term the model drops;
/// check it with CheckEquilibrium). At a steady turn the x, y rows are linearised at the current
/// heading x0.theta(): the robot's path is not LTI in x, y along a turning trajectory (the heading
/// keeps changing), while every other row is (they do not depend on x, y, theta).
/// Throws std::invalid_argument for invalid params (twip::Validate) or a non-finite point.
StateSpace LinearizeTorquePlant(const Params& p, Variant variant, const State& x0, const Input& u0);

/// Linearisation of the voltage-driven plant (twip::drive::CalcDrivenTimeDerivatives) about
/// (x0, v0): x0 has DrivenStateSize(m) components (11 with the currents i1, i2 [A] when m.L > 0,
/// 9 when L = 0). Inputs "V1", "V2" [V] (V1 = V_l on motor 1 / wheel 1, V2 = V_r on wheel 2).
/// States twip::drive::kDrivenStateNames (first 9 when L = 0); outputs as for
/// LinearizeTorquePlant (every state, then "wheel_angle"). A voltage beyond +-V_max is clamped, so
/// its column of B is zero there. The same remarks on operating points and steady turns apply.
/// Throws std::invalid_argument for invalid params, a wrong size of x0 or a non-finite point.
StateSpace LinearizeVoltagePlant(const Params& p, const drive::MotorParams& m, Variant variant,
                                 const Eigen::VectorXd& x0, const drive::VoltageInput& v0);

/// An operating point of the torque-driven plant.
struct TorqueOperatingPoint {
  State x;  ///< state [SI, see StateIndex]
  Input u;  ///< wheel torques [N m]
};

/// An operating point of the voltage-driven plant.
struct VoltageOperatingPoint {
  Eigen::VectorXd x;      ///< driven state, DrivenStateSize(m) components [SI]
  drive::VoltageInput v;  ///< terminal voltages [V]
};

/// Steady motion of the torque-driven plant at forward speed u0 [m/s] and heading rate
/// theta_dot0 [rad/s]: (0, 0) upright rest, (u0, 0) straight line, (u0, theta_dot0) steady turn.
/// Solves (Newton, autodiff Jacobian) for the pitch gamma and the torques tau1, tau2 that make
/// u' = theta'' = gamma'' = 0 with gamma' = 0. x, y, theta, phi1, phi2 are set to 0 (nothing
/// depends on them but the x, y kinematics; the caller may change them). Of the equilibria the
/// one near upright is returned. With b_axle = 0 a steady motion needs zero torque; with
/// b_axle > 0 each wheel's torque equals the friction b_axle (phi_i' - gamma').
/// Throws std::invalid_argument (with the reason) for invalid params, non-finite speeds, or
/// when no such equilibrium exists (no convergence, or a pitch beyond +-pi/2).
TorqueOperatingPoint FindEquilibrium(const Params& p, Variant variant, double u0 = 0,
                                     double theta_dot0 = 0);

/// The same for the voltage-driven plant: solves for the pitch, the voltages V1, V2 [V] and (if
/// L > 0) the steady currents i1, i2 [A]. Also throws std::invalid_argument when the voltages
/// needed exceed the supply limit V_max.
VoltageOperatingPoint FindEquilibrium(const Params& p, const drive::MotorParams& m, Variant variant,
                                      double u0 = 0, double theta_dot0 = 0);

/// The plant linearised at the steady motion (u0 [m/s], theta_dot0 [rad/s]) of FindEquilibrium:
/// LinearizeVoltagePlant when `motor` is given, else LinearizeTorquePlant, at the operating point
/// that FindEquilibrium returns for that plant (which is also returned through `x0` [SI] and
/// `input0` [V or N m] when they are not null). Throws std::invalid_argument as those do.
StateSpace LinearizeAtSteadyMotion(const Params& p, const drive::MotorParams* motor,
                                   Variant variant, double u0 = 0, double theta_dot0 = 0,
                                   Eigen::VectorXd* x0 = nullptr,
                                   std::array<double, 2>* input0 = nullptr);

/// Residual of the equilibrium conditions at a user-given point of the torque-driven plant:
/// (gamma_dot [rad/s], u_dot [m/s^2], theta_ddot [rad/s^2], gamma_ddot [rad/s^2]), all zero at a
/// steady motion. Returns it if every entry is within tol (absolute, in those units); otherwise
/// throws std::invalid_argument naming the largest entry and its value.
Eigen::VectorXd CheckEquilibrium(const Params& p, Variant variant, const State& x, const Input& u,
                                 double tol = 1e-9);

/// The same for the voltage-driven plant; with L > 0 the residual also has the current rates
/// (i1_dot, i2_dot [A/s]).
Eigen::VectorXd CheckEquilibrium(const Params& p, const drive::MotorParams& m, Variant variant,
                                 const Eigen::VectorXd& x, const drive::VoltageInput& v,
                                 double tol = 1e-9);

}  // namespace twip::linear
