#include "twip/control/linear_feedback.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sample_rate.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/lqr.hpp"
#include "twip/linear/state_space.hpp"

namespace twip::control {
namespace {

// Rows/columns of the 9-state linearisation that make up z (xi is added on top).
constexpr int kReduced[] = {kTheta, kGamma, kU, kThetaDot, kGammaDot};

// The diagonal matrix of weights already checked by ValidateLinearFeedbackRules.
Eigen::MatrixXd Diagonal(const std::vector<double>& w) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(static_cast<int>(w.size()), static_cast<int>(w.size()));
  for (std::size_t i = 0; i < w.size(); ++i) d(static_cast<int>(i), static_cast<int>(i)) = w[i];
  return d;
}

// Runs a design step of the generic linear tools; their std::invalid_argument names no field of
// the spec, so it is rethrown naming `field`.
template <class F>
auto Designed(const char* field, F&& design) {
  try {
    return design();
  } catch (const std::invalid_argument& e) {
    throw SpecError(field, e.what());
  }
}

// Pole placement in the robot's own coordinates. At upright rest the longitudinal states
// (xi, gamma, u, gamma_dot and an integral) are driven by tau_v = tau1 + tau2 alone and the heading
// (theta, theta_dot) by tau_w = tau1 - tau2 alone, so each part is a single-input placement with a
// unique gain: poles[0 .. n-3] go to the longitudinal part, the last two to the heading. (A
// two-input placement of all poles at once is not unique and generally couples the wheels
// asymmetrically, exciting the heading during a balancing manoeuvre.)
Eigen::MatrixXd PlaceDecoupled(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const std::vector<std::complex<double>>& poles) {
  const int n = static_cast<int>(A.rows());
  std::vector<int> lon{0, 2, 3, 5}, head{1, 4};
  if (n == 7) lon.push_back(6);
  const auto pick = [](const Eigen::MatrixXd& M, const std::vector<int>& rows,
                       const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j) out(i, j) = M(rows[i], cols[j]);
    return out;
  };
  // Inputs (tau_v, tau_w): B_vw = B T^-1 with T = [[1, 1], [1, -1]], T^-1 = T / 2.
  Eigen::Matrix2d T;
  T << 1, 1, 1, -1;
  const Eigen::MatrixXd Bvw = B * (0.5 * T);
  const std::vector<std::complex<double>> p_lon(poles.begin(), poles.end() - 2),
      p_head(poles.end() - 2, poles.end());
  const Eigen::MatrixXd Klon = linear::PlacePoles(pick(A, lon, lon), pick(Bvw, lon, {0}), p_lon);
  const Eigen::MatrixXd Khead =
      linear::PlacePoles(pick(A, head, head), pick(Bvw, head, {1}), p_head);
  Eigen::MatrixXd Kvw = Eigen::MatrixXd::Zero(2, n);
  for (std::size_t j = 0; j < lon.size(); ++j) Kvw(0, lon[j]) = Klon(0, static_cast<int>(j));
  for (std::size_t j = 0; j < head.size(); ++j) Kvw(1, head[j]) = Khead(0, static_cast<int>(j));
  return 0.5 * T * Kvw;  // u = T^-1 (tau_v, tau_w) = -(T/2) Kvw z
}

linear::LqrResult RiccatiDesign(ControllerKind kind, const Eigen::MatrixXd& A,
                                const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                const Eigen::MatrixXd& R, double dt) {
  if (kind == ControllerKind::kLqr) return linear::Lqr(A, B, Q, R);
  const linear::DiscreteSystem ds = linear::DiscretizeZoh(A, B, dt);
  return linear::Dlqr(ds.Ad, ds.Bd, Q, R);
}

}  // namespace

DesignModel UprightDesignModel(const Params& p,
                               const std::optional<drive::MotorParams>& voltage_motor) {
  linear::StateSpace full;
  if (voltage_motor) {
    drive::MotorParams m = *voltage_motor;
    m.L = 0;
    full = linear::LinearizeVoltagePlant(p, m, Variant::kModified,
                                         Eigen::VectorXd::Zero(kStateSize), drive::VoltageInput{});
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

LinearFeedbackController::LinearFeedbackController(
    const ControllerSpec& spec, const Params& p,
    const std::optional<drive::MotorParams>& voltage_motor)
    : integral_(spec.linear.integral), dt_(1.0 / spec.rate), p_(p) {
  ThrowIfErrors(ValidateLinearFeedbackRules(spec.kind, spec.linear));
  const DesignModel d = UprightDesignModel(p, voltage_motor);
  Eigen::MatrixXd A = d.A, B = d.B;
  if (integral_ != IntegralAction::kNone) {
    Eigen::MatrixXd Ci = Eigen::MatrixXd::Zero(1, 6);
    Ci(0, integral_ == IntegralAction::kPosition ? 0 : 3) = 1;
    const linear::Augmented aug =
        Designed("integral", [&] { return linear::AugmentWithIntegrators(A, B, Ci); });
    A = aug.A;
    B = aug.B;
  }
  const ControllerKind kind = spec.kind;
  if (kind == ControllerKind::kPolePlacement) {
    K_ = Designed("poles", [&] { return PlaceDecoupled(A, B, spec.linear.poles); });
    poles_ = linear::Eigenvalues(A - B * K_);
  } else {
    const Eigen::MatrixXd Q = Diagonal(EffectiveQ(spec.linear)), R = Diagonal(spec.linear.r);
    const linear::LqrResult r = Designed("q", [&] { return RiccatiDesign(kind, A, B, Q, R, dt_); });
    K_ = r.K;
    poles_ = r.closed_loop_poles;
  }
  // Bandwidth check: the fastest continuous closed-loop pole must sit below the Nyquist rate.
  double fastest = 0;
  for (const auto& s : poles_) {
    const double w =
        kind == ControllerKind::kDiscreteLqr ? std::abs(std::log(s)) / dt_ : std::abs(s);
    fastest = std::max(fastest, w);
  }
  if (kind != ControllerKind::kDiscreteLqr)
    detail::CheckSampleRate(spec.rate, fastest, "the closed loop's", "its fastest pole", "rad/s");
}

InputValues LinearFeedbackController::Compute(double, const State& x, const ReferenceValues& ref) {
  // At most 7 entries on the stack: this runs at every tick of every run of a sweep, where a
  // heap vector and Eigen's general matrix-vector product are a measurable part of the time
  // (docs/performance.md).
  std::array<double, 7> z{Xi(p_, x) - ref.xi,
                          x.theta() - ref.theta,
                          x.gamma() - ref.gamma,
                          x.u() - ref.u,
                          x.theta_dot() - ref.theta_dot,
                          x.gamma_dot() - ref.gamma_dot,
                          0.0};
  if (integral_ != IntegralAction::kNone) {
    last_dzeta_ = dt_ * (integral_ == IntegralAction::kPosition ? z[0] : z[3]);
    z[6] = zeta_ + last_dzeta_;
  }
  double u1 = 0, u2 = 0;  // u = -K z
  for (Eigen::Index j = 0; j < K_.cols(); ++j) {
    u1 += K_(0, j) * z[static_cast<std::size_t>(j)];
    u2 += K_(1, j) * z[static_cast<std::size_t>(j)];
  }
  return {-u1, -u2};
}

void LinearFeedbackController::Applied(const InputValues& commanded, const InputValues& applied) {
  if (commanded.ch1 == applied.ch1 && commanded.ch2 == applied.ch2) zeta_ += last_dzeta_;
}

}  // namespace twip::control
