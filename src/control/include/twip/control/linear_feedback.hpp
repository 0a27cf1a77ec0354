// State feedback from the linearised plant: LQR (continuous or discrete) and pole placement, with
// optional integral action on position or speed.
#pragma once

#include <Eigen/Dense>

#include "twip/control/controller.hpp"

namespace twip::control {

/// The design model about upright rest on z = [xi, theta, gamma, u, theta_dot, gamma_dot] (SI),
/// inputs (tau1, tau2) [N m] or, with `voltage_motor`, (V1, V2) [V] with the inductance neglected
/// (the electrical pole R/L lies far above the mechanical ones). Exact reduction of the 9-state
/// linearisation (linear::LinearizeTorquePlant / LinearizeVoltagePlant): at rest nothing depends on
/// x, y, phi1, phi2 except through xi' = u. The 9 states are not controllable as such (x, y and
/// phi2 - phi1 versus theta), z is.
struct DesignModel {
  Eigen::MatrixXd A;  ///< 6 x 6
  Eigen::MatrixXd B;  ///< 6 x 2
};
DesignModel UprightDesignModel(const Params& p,
                               const std::optional<drive::MotorParams>& voltage_motor);

/// u = -K (z - z_ref) with z_ref from the references. Pole placement takes the poles of the
/// longitudinal part (xi, gamma, u, gamma_dot, and the integral) first and the heading's two last,
/// each placed with its own input (tau_v = tau1 + tau2, tau_w = tau1 - tau2), which is unique and
/// keeps the wheels symmetric. Integral action appends the state
/// zeta' = xi - xi_ref (position) or u - u_ref (speed), integrated at the controller's rate and
/// held while the command saturates (anti-windup).
class LinearFeedbackController : public Controller {
 public:
  /// Throws std::invalid_argument naming the field for weights of the wrong size, negative or
  /// not positive semidefinite (q) / definite (r), poles of the wrong count or not in conjugate
  /// pairs, or a sample rate below the closed loop's bandwidth (rate < max|pole| / pi).
  LinearFeedbackController(const ControllerSpec& spec, const Params& p,
                           const std::optional<drive::MotorParams>& voltage_motor);
  InputValues Compute(double t, const State& x_hat, const ReferenceValues& ref) override;
  void Applied(const InputValues& commanded, const InputValues& applied) override;
  std::vector<std::complex<double>> DesignPoles() const override { return poles_; }
  Eigen::MatrixXd Gain() const override { return K_; }

 private:
  IntegralAction integral_;
  double dt_;
  Params p_;
  Eigen::MatrixXd K_;
  std::vector<std::complex<double>> poles_;
  double zeta_ = 0, last_dzeta_ = 0;
};

}  // namespace twip::control
