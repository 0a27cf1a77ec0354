#include "twip/control/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace twip::control {

CascadePidController::CascadePidController(const CascadePidSpec& g, double rate, const Params& p)
    : g_(g), dt_(1.0 / rate), p_(p) {
  const std::pair<const char*, double> gains[] = {
      {"balance_kp", g.balance_kp},   {"balance_ki", g.balance_ki},
      {"balance_kd", g.balance_kd},   {"velocity_kp", g.velocity_kp},
      {"velocity_ki", g.velocity_ki}, {"position_kp", g.position_kp},
      {"steering_kp", g.steering_kp}, {"steering_ki", g.steering_ki},
      {"heading_kp", g.heading_kp},   {"max_pitch_ref", g.max_pitch_ref}};
  for (const auto& [name, v] : gains) {
    if (!std::isfinite(v) || v < 0)
      throw std::invalid_argument(std::string(name) + " must be a finite number >= 0 (got " +
                                  std::to_string(v) + ")");
  }
  if (g.balance_kp <= 0 || g.balance_kd <= 0)
    throw std::invalid_argument("balance_kp and balance_kd must be > 0 to balance");
}

InputValues CascadePidController::Compute(double, const State& x, const ReferenceValues& ref) {
  const double e_u = ref.u + g_.position_kp * (ref.xi - Xi(p_, x)) - x.u();
  last_d_velocity_ = e_u * dt_;
  const double gamma_ref =
      std::clamp(ref.gamma + g_.velocity_kp * e_u + g_.velocity_ki * (int_velocity_ + last_d_velocity_),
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
