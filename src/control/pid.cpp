#include "twip/control/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "twip/common/field_visitors.hpp"

namespace twip::control {

CascadePidController::CascadePidController(const CascadePidSpec& g, double rate, const Params& p)
    : g_(g), dt_(1.0 / rate), p_(p) {
  std::vector<FieldError> e = common::ValidateFields(g);
  if (e.empty()) e = ValidateCascadePidRules(g);
  ThrowIfErrors(std::move(e));
}

InputValues CascadePidController::Compute(double, const State& x, const ReferenceValues& ref) {
  const double e_u = ref.u + g_.position_kp * (ref.xi - Xi(p_, x)) - x.u();
  last_d_velocity_ = e_u * dt_;
  const double gamma_ref = std::clamp(
      ref.gamma + g_.velocity_kp * e_u + g_.velocity_ki * (int_velocity_ + last_d_velocity_),
      -g_.max_pitch_ref, g_.max_pitch_ref);
  const double e_g = x.gamma() - gamma_ref;
  last_d_balance_ = e_g * dt_;
  const double tau_v = g_.balance_kp * e_g + g_.balance_ki * (int_balance_ + last_d_balance_) +
                       g_.balance_kd * (x.gamma_dot() - ref.gamma_dot);
  const double e_r = ref.theta_dot + g_.heading_kp * (ref.theta - x.theta()) - x.theta_dot();
  last_d_steering_ = e_r * dt_;
  const double tau_d = g_.steering_kp * e_r + g_.steering_ki * (int_steering_ + last_d_steering_);
  return {0.5 * (tau_v - tau_d), 0.5 * (tau_v + tau_d)};
}

void CascadePidController::Applied(const InputValues& commanded, const InputValues& applied) {
  if (commanded.ch1 != applied.ch1 || commanded.ch2 != applied.ch2) return;  // saturated: hold
  int_velocity_ += last_d_velocity_;
  int_balance_ += last_d_balance_;
  int_steering_ += last_d_steering_;
}

}  // namespace twip::control
