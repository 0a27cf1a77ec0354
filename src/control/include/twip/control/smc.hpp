// The sliding-mode controller of Ghaffari et al. (2015), Section 3, and the control-oriented form
// of the dynamics it is built on, (30)-(32) with the coefficients of Appendix 2.
#pragma once

#include "twip/control/controller.hpp"

namespace twip::control {

/// The dynamics written affine in tau_v = tau1 + tau2 and tau_w = tau1 - tau2 (the paper's
/// split, Section 3): u' = a_u + b_u tau_v, gamma'' = a_gamma + b_gamma tau_v,
/// theta'' = a_theta + b_theta tau_w. Exact for the model (CalcAccelerations is affine in the
/// torques, axle friction included in the a terms), evaluated by it, so there is one set of
/// equations. Units: a_u [m/s^2], a_gamma, a_theta [rad/s^2], b_u [m/s^2/(N m)],
/// b_gamma, b_theta [rad/s^2/(N m)].
struct ControlAffineForm {
  double a_u, b_u, a_gamma, b_gamma, a_theta, b_theta;
};
ControlAffineForm CalcControlAffineForm(const Params& p, Variant variant, const State& x);

/// The coefficients of (30): u' = Lambda_u theta'^2 + Psi_u gamma'^2 + X_u tau_v + Phi_u g,
/// gamma'' = Lambda_g theta'^2 + Psi_g gamma'^2 + X_g tau_v + Phi_g g,
/// theta'' = Lambda_t theta' u + Psi_t gamma' theta' + X_t tau_w, at pitch gamma.
struct Appendix2Coefficients {
  double Lambda_u, Psi_u, X_u, Phi_u;
  double Lambda_g, Psi_g, X_g, Phi_g;
  double Lambda_t, Psi_t, X_t;
};
/// From the model (probing CalcAccelerations with unit velocities and torques; without axle
/// friction, which (30) does not have). For `variant` kConventional, Lambda_t = 0.
Appendix2Coefficients CalcAppendix2Coefficients(const Params& p, Variant variant, double gamma);
/// As printed in Appendix 2 (with its A_u = 3 m_w + m_ch, the sign of B_u C_gamma in Lambda_u,
/// D_theta = 1/r and A_theta's m_w l^2), for comparison: docs/control.md lists the differences.
Appendix2Coefficients PrintedAppendix2Coefficients(const Params& p, double gamma);

/// sat(s / phi), or sgn(s) for phi = 0 (sgn(0) = 0).
double SwitchingFunction(double s, double phi);

/// Section 3 with the corrections of docs/control.md: rotational control (44)-(46), longitudinal
/// control (36)-(38) and the zero-dynamics controller (39)-(43), on the affine form of
/// `spec.model`. As in Yue et al. [8], whom the paper follows, u'_d of (43) is the desired
/// acceleration of the longitudinal loop: u_d and xi_d of e3 = xi - xi_d, e4 = u - u_d are its
/// integrals (from the initial u, xi), so (38) makes s1 -> 0 and the pitch follows (40). The
/// design regulates pitch and heading; speed and position settle wherever the transient leaves
/// them (two zero closed-loop eigenvalues, docs/control.md). Our addition, off by default: an outer
/// speed loop gamma_d = ref.gamma + speed_kp (u_ref - u), clamped to +-max_pitch_ref.
/// Commands torques; with voltage output they become motor voltages through
/// drive::CalcVoltageForTorque.
class SlidingModeController : public Controller {
 public:
  SlidingModeController(const SlidingModeSpec& spec, double rate, const Params& p,
                        const std::optional<drive::MotorParams>& voltage_motor);
  InputValues Compute(double t, const State& x_hat, const ReferenceValues& ref) override;

  /// The three sliding variables of the last Compute() (s1, s2, s3).
  double s1() const { return s1_; }
  double s2() const { return s2_; }
  double s3() const { return s3_; }

 private:
  SlidingModeSpec spec_;
  double dt_;
  Params p_;
  bool started_ = false;
  double xi_d_ = 0, u_d_ = 0;  // the longitudinal loop's internal reference [m], [m/s]
  std::optional<drive::MotorParams> motor_;
  double s1_ = 0, s2_ = 0, s3_ = 0;
};

}  // namespace twip::control
