#include "twip/control/smc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twip/common/field_visitors.hpp"

namespace twip::control {

ControlAffineForm CalcControlAffineForm(const Params& p, Variant variant, const State& x) {
  // The accelerations are affine in (tau1, tau2): two probes give the slopes exactly.
  const AccelerationsT<double> a = CalcAccelerations(p, variant, x, Input{0, 0});
  const AccelerationsT<double> v = CalcAccelerations(p, variant, x, Input{0.5, 0.5});   // tau_v = 1
  const AccelerationsT<double> w = CalcAccelerations(p, variant, x, Input{0.5, -0.5});  // tau_w = 1
  return {a.u_dot,      v.u_dot - a.u_dot,          a.gamma_ddot, v.gamma_ddot - a.gamma_ddot,
          a.theta_ddot, w.theta_ddot - a.theta_ddot};
}

Appendix2Coefficients CalcAppendix2Coefficients(const Params& p_in, Variant variant, double gamma) {
  Params p = p_in;
  p.b_axle = 0;  // (30) has no friction
  const auto accel = [&](double u, double td, double gd, double tau1, double tau2) {
    State x;
    x.gamma() = gamma;
    x.u() = u;
    x.theta_dot() = td;
    x.gamma_dot() = gd;
    return CalcAccelerations(p, variant, x, Input{tau1, tau2});
  };
  const AccelerationsT<double> a0 = accel(0, 0, 0, 0, 0);
  const AccelerationsT<double> td = accel(0, 1, 0, 0, 0);
  const AccelerationsT<double> gd = accel(0, 0, 1, 0, 0);
  const AccelerationsT<double> tv = accel(0, 0, 0, 0.5, 0.5);
  Appendix2Coefficients c;
  c.Lambda_u = td.u_dot - a0.u_dot;
  c.Psi_u = gd.u_dot - a0.u_dot;
  c.X_u = tv.u_dot - a0.u_dot;
  c.Phi_u = a0.u_dot / p.g;
  c.Lambda_g = td.gamma_ddot - a0.gamma_ddot;
  c.Psi_g = gd.gamma_ddot - a0.gamma_ddot;
  c.X_g = tv.gamma_ddot - a0.gamma_ddot;
  c.Phi_g = a0.gamma_ddot / p.g;
  c.Lambda_t = accel(1, 1, 0, 0, 0).theta_ddot;
  c.Psi_t = accel(0, 1, 1, 0, 0).theta_ddot;
  c.X_t = accel(0, 0, 0, 0.5, -0.5).theta_ddot;
  return c;
}

Appendix2Coefficients PrintedAppendix2Coefficients(const Params& p, double gamma) {
  const double s = std::sin(gamma), c = std::cos(gamma), m = p.m_ch, h = p.h, r = p.r_w;
  const double A_u = 3 * p.m_w + m, B_u = h * m * c, C_u = -h * m * s;
  const double A_g = p.I_yy + m * h * h, B_g = h * m * c;
  const double C_g = -0.5 * (p.I_xx + m * h * h - p.I_zz) * std::sin(2 * gamma);
  const double D_g = -h * m * s;
  const double A_t = 2 * (p.m_w * p.l * p.l + p.I2w) + p.I_xx * s * s + m * h * h * s * s +
                     p.I_zz * c * c + p.m_w * p.l * p.l;
  const double B_t = -m * h * s, C_t = -(m * h * h + p.I_xx - p.I_zz) * std::sin(2 * gamma);
  const double D_t = 1 / r;
  const double det = A_u * A_g - B_u * B_g;
  Appendix2Coefficients k;
  k.Lambda_u = (-B_u * C_g - A_g * C_u) / det;
  k.Psi_u = -C_u * A_g / det;
  k.X_u = (A_g / r + B_u) / det;
  k.Phi_u = B_u * D_g / det;
  k.Lambda_g = (-C_g * A_u + B_u * C_u) / det;
  k.Psi_g = B_g * C_u / det;
  k.X_g = (-B_g / r - A_u) / det;
  k.Phi_g = -A_u * D_g / det;
  k.Lambda_t = B_t / A_t;
  k.Psi_t = C_t / A_t;
  k.X_t = D_t / A_t;
  return k;
}

double SwitchingFunction(double s, double phi) {
  if (phi > 0) return std::clamp(s / phi, -1.0, 1.0);
  return static_cast<double>((s > 0) - (s < 0));
}

SlidingModeController::SlidingModeController(const SlidingModeSpec& spec, double rate,
                                             const Params& p,
                                             const std::optional<drive::MotorParams>& voltage_motor)
    : spec_(spec), dt_(1.0 / rate), p_(p), motor_(voltage_motor) {
  std::vector<FieldError> e = common::ValidateFields(spec);
  if (e.empty()) e = ValidateSlidingModeRules(spec);
  ThrowIfErrors(std::move(e));
}

InputValues SlidingModeController::Compute(double, const State& x, const ReferenceValues& ref) {
  const ControlAffineForm f = CalcControlAffineForm(p_, spec_.model, x);
  const SlidingModeSpec& g = spec_;
  if (!started_) xi_d_ = Xi(p_, x), u_d_ = x.u(), started_ = true;
  const double gamma_d =
      std::clamp(ref.gamma + g.speed_kp * (ref.u - x.u()), -g.max_pitch_ref, g.max_pitch_ref);
  // Error states (33).
  const double e1 = x.theta() - ref.theta, e1d = x.theta_dot() - ref.theta_dot;
  const double e3 = Xi(p_, x) - xi_d_, e3d = x.u() - u_d_;
  const double e5 = x.gamma() - gamma_d, e5d = x.gamma_dot() - ref.gamma_dot;
  s1_ = e3d + g.c1 * e3;  // (36)
  s2_ = e5d + g.c2 * e5;  // (41)
  s3_ = e1d + g.c3 * e1;  // (44)
  const double phi = g.boundary_layer;
  // (43), with the zero dynamics (40) written from the affine form: the acceleration u'_d that
  // drives s2 to zero once (38) realises it (gamma''_d = 0 for constant references).
  const double u_dot_d =
      f.a_u + (f.b_u / f.b_gamma) *
                  (-g.c2 * e5d - g.k3 * SwitchingFunction(s2_, phi) - g.k4 * s2_ - f.a_gamma);
  // (38) with its missing -c1 e3' term restored (docs/control.md).
  const double tau_v =
      (u_dot_d - f.a_u - g.c1 * e3d - g.k1 * SwitchingFunction(s1_, phi) - g.k2 * s1_) / f.b_u;
  // (46); theta''_d = 0 for a constant yaw-rate reference.
  const double tau_w =
      (-f.a_theta - g.c3 * e1d - g.k5 * SwitchingFunction(s3_, phi) - g.k6 * s3_) / f.b_theta;
  // The internal longitudinal reference moves on with u'_d (forward Euler at the tick rate).
  xi_d_ += u_d_ * dt_;
  u_d_ += u_dot_d * dt_;
  const Input tau{0.5 * (tau_v + tau_w), 0.5 * (tau_v - tau_w)};
  if (motor_) {
    const drive::VoltageInput v = drive::CalcVoltageForTorque(p_, *motor_, x, tau);
    return {v.V1, v.V2};
  }
  return {tau.tau1, tau.tau2};
}

}  // namespace twip::control
