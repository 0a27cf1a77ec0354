#include "twip/control/linear_feedback.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "twip/control/lqr.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/state_space.hpp"

namespace twip::control {
namespace {

// Rows/columns of the 9-state linearisation that make up z (xi is added on top).
constexpr int kReduced[] = {kTheta, kGamma, kU, kThetaDot, kGammaDot};

Eigen::MatrixXd Diagonal(const std::vector<double>& w, const char* name, std::size_t n) {
  if (w.size() != n)
    throw std::invalid_argument(std::string(name) + " must have " + std::to_string(n) +
                                " entries (got " + std::to_string(w.size()) + ")");
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(static_cast<int>(n), static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(w[i]) || w[i] < 0)
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) +
                                  "] must be a finite number >= 0 (got " + std::to_string(w[i]) + ")");
    d(static_cast<int>(i), static_cast<int>(i)) = w[i];
  }
  return d;
}

}  // namespace

DesignModel UprightDesignModel(const Params& p, const std::optional<drive::MotorParams>& voltage_motor) {
  linear::StateSpace full;
  if (voltage_motor) {
    drive::MotorParams m = *voltage_motor;
    m.L = 0;
    full = linear::LinearizeVoltagePlant(p, m, Variant::kModified, Eigen::VectorXd::Zero(kStateSize),
                                         drive::VoltageInput{});
  } else {
    full = linear::LinearizeTorquePlant(p, Variant::kModified, State{}, Input{});
  }
  DesignModel d;
  d.A = Eigen::MatrixXd::Zero(6, 6);
  d.B = Eigen::MatrixXd::Zero(6, 2);
  d.A(0, 3) = 1;  // xi' = u
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) d.A(i + 1, j + 1) = full.A(kReduced[i], kReduced[j]);
    d.B.row(i + 1) = full.B.row(kReduced[i]);
  }
  return d;
}

LinearFeedbackController::LinearFeedbackController(const ControllerSpec& spec, const Params& p,
                                                   const std::optional<drive::MotorParams>& voltage_motor)
    : integral_(spec.linear.integral), dt_(1.0 / spec.rate), p_(p) {
  const DesignModel d = UprightDesignModel(p, voltage_motor);
  Eigen::MatrixXd A = d.A, B = d.B;
  if (integral_ != IntegralAction::kNone) {
    Eigen::MatrixXd Ci = Eigen::MatrixXd::Zero(1, 6);
    Ci(0, integral_ == IntegralAction::kPosition ? 0 : 3) = 1;
    const Augmented aug = AugmentWithIntegrators(A, B, Ci);
    A = aug.A;
    B = aug.B;
  }
  const auto n = static_cast<std::size_t>(A.rows());
  const ControllerKind kind = spec.kind;
  if (kind == ControllerKind::kPolePlacement) {
    if (spec.linear.poles.size() != n)
      throw std::invalid_argument("poles must have " + std::to_string(n) + " entries (got " +
                                  std::to_string(spec.linear.poles.size()) + ")");
    K_ = PlacePoles(A, B, spec.linear.poles);
    poles_ = linear::Eigenvalues(A - B * K_);
  } else {
    const Eigen::MatrixXd Q = Diagonal(spec.linear.q, "q", n);
    const Eigen::MatrixXd R = Diagonal(spec.linear.r, "r", 2);
    if (R.diagonal().minCoeff() <= 0) throw std::invalid_argument("r must be positive definite (every entry > 0)");
    if (kind == ControllerKind::kLqr) {
      const LqrResult r = Lqr(A, B, Q, R);
      K_ = r.K;
      poles_ = r.closed_loop_poles;
    } else {
      const DiscreteSystem ds = DiscretizeZoh(A, B, dt_);
      const LqrResult r = Dlqr(ds.Ad, ds.Bd, Q, R);
      K_ = r.K;
      poles_ = r.closed_loop_poles;
    }
  }
  // Bandwidth check: the fastest continuous closed-loop pole must sit below the Nyquist rate.
  double fastest = 0;
  for (const auto& s : poles_) {
    const double w = kind == ControllerKind::kDiscreteLqr ? std::abs(std::log(s)) / dt_ : std::abs(s);
    fastest = std::max(fastest, w);
  }
  if (kind != ControllerKind::kDiscreteLqr && spec.rate < fastest / std::numbers::pi)
    throw std::invalid_argument("rate " + std::to_string(spec.rate) +
                                " Hz is below the closed loop's bandwidth: its fastest pole " +
                                std::to_string(fastest) + " rad/s needs rate >= " +
                                std::to_string(fastest / std::numbers::pi) + " Hz (Nyquist)");
}

InputValues LinearFeedbackController::Compute(double, const State& x, const ReferenceValues& ref) {
  Eigen::VectorXd z(K_.cols());
  z.head<6>() << Xi(p_, x) - ref.xi, x.theta() - ref.theta, x.gamma() - ref.gamma, x.u() - ref.u,
      x.theta_dot() - ref.theta_dot, x.gamma_dot() - ref.gamma_dot;
  if (integral_ != IntegralAction::kNone) {
    last_dzeta_ = dt_ * (integral_ == IntegralAction::kPosition ? z[0] : z[3]);
    z[6] = zeta_ + last_dzeta_;
  }
  const Eigen::Vector2d u = -K_ * z;
  return {u[0], u[1]};
}

void LinearFeedbackController::Applied(const InputValues& commanded, const InputValues& applied) {
  if (commanded.ch1 == applied.ch1 && commanded.ch2 == applied.ch2) zeta_ += last_dzeta_;
}

}  // namespace twip::control
