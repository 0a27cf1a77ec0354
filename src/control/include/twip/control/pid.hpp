// Cascade PID in the structure of the motor appendix: a balance loop on pitch, a velocity loop on
// the wheel speed that sets the pitch reference, and a steering loop on the yaw rate.
#pragma once

#include "twip/control/controller.hpp"

namespace twip::control {

/// Balance: tau_v = Kp e + Ki int(e) + Kd (gamma' - gamma'_ref), e = gamma - gamma_ref, where
/// gamma_ref = clamp(ref.gamma + Kp_v e_u + Ki_v int(e_u), +-max_pitch_ref) from the velocity loop
/// on e_u = u_ref + Kp_x (xi_ref - xi) - u (leaning forward accelerates forward).
/// Steering: tau_d = Kp_s e_r + Ki_s int(e_r), e_r = theta'_ref + Kp_h (theta_ref - theta) -
/// theta'. Commands: ch1 = (tau_v - tau_d)/2, ch2 = (tau_v + tau_d)/2 (theta'' grows with ch2 -
/// ch1), in the unit of the output (N m or V). Anti-windup by conditional integration: a tick whose
/// command the limits changed does not integrate.
class CascadePidController : public Controller {
 public:
  CascadePidController(const CascadePidSpec& spec, double rate, const Params& p);
  InputValues Compute(double t, const State& x_hat, const ReferenceValues& ref) override;
  void Applied(const InputValues& commanded, const InputValues& applied) override;

 private:
  CascadePidSpec g_;
  double dt_;
  Params p_;
  double int_velocity_ = 0, int_balance_ = 0, int_steering_ = 0;
  double last_d_velocity_ = 0, last_d_balance_ = 0, last_d_steering_ = 0;
};

}  // namespace twip::control
