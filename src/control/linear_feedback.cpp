#include "twip/control/linear_feedback.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "twip/linear/lqr.hpp"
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
  const auto pick = [](const Eigen::MatrixXd& M, const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j) out(i, j) = M(rows[i], cols[j]);
    return out;
  };
  // Inputs (tau_v, tau_w): B_vw = B T^-1 with T = [[1, 1], [1, -1]], T^-1 = T / 2.
  Eigen::Matrix2d T;
  T << 1, 1, 1, -1;
  const Eigen::MatrixXd Bvw = B * (0.5 * T);
  const std::vector<std::complex<double>> p_lon(poles.begin(), poles.end() - 2), p_head(poles.end() - 2, poles.end());
  const Eigen::MatrixXd Klon = linear::PlacePoles(pick(A, lon, lon), pick(Bvw, lon, {0}), p_lon);
  const Eigen::MatrixXd Khead = linear::PlacePoles(pick(A, head, head), pick(Bvw, head, {1}), p_head);
  Eigen::MatrixXd Kvw = Eigen::MatrixXd::Zero(2, n);
  for (std::size_t j = 0; j < lon.size(); ++j) Kvw(0, lon[j]) = Klon(0, static_cast<int>(j));
  for (std::size_t j = 0; j < head.size(); ++j) Kvw(1, head[j]) = Khead(0, static_cast<int>(j));
  return 0.5 * T * Kvw;  // u = T^-1 (tau_v, tau_w) = -(T/2) Kvw z
}

// The LQR or discrete LQR design of (A, B, Q, R[, dt]), remembered for the last few inputs of
// this thread: a scenario's controller is designed once when the file is read (to reject a bad
// design with the file's line) and again when its run starts, and a Riccati solve is ~4 % of a
// sweep's instructions. Inputs are compared exactly, so a hit returns what a solve would.
linear::LqrResult CachedRiccatiDesign(ControllerKind kind, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R, double dt) {
  struct Entry {
    ControllerKind kind;
    Eigen::MatrixXd A, B, Q, R;
    double dt;
    linear::LqrResult result;
  };
  constexpr std::size_t kEntries = 16;  // a lane group's runs (8) are read, then started
  thread_local std::vector<Entry> cache;
  thread_local std::size_t oldest = 0;
  const auto same = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    return x.rows() == y.rows() && x.cols() == y.cols() && x == y;
  };
  for (const Entry& e : cache)
    if (e.kind == kind && e.dt == dt && same(e.A, A) && same(e.B, B) && same(e.Q, Q) && same(e.R, R))
      return e.result;
  linear::LqrResult r;
  if (kind == ControllerKind::kLqr) {
    r = linear::Lqr(A, B, Q, R);
  } else {
    const linear::DiscreteSystem ds = linear::DiscretizeZoh(A, B, dt);
    r = linear::Dlqr(ds.Ad, ds.Bd, Q, R);
  }
  Entry e{kind, A, B, Q, R, dt, r};
  if (cache.size() < kEntries) {
    cache.push_back(std::move(e));
  } else {
    cache[oldest] = std::move(e);
    oldest = (oldest + 1) % kEntries;
  }
  return r;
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
    const linear::Augmented aug = linear::AugmentWithIntegrators(A, B, Ci);
    A = aug.A;
    B = aug.B;
  }
  const auto n = static_cast<std::size_t>(A.rows());
  const ControllerKind kind = spec.kind;
  if (kind == ControllerKind::kPolePlacement) {
    if (spec.linear.poles.size() != n)
      throw std::invalid_argument("poles must have " + std::to_string(n) + " entries (got " +
                                  std::to_string(spec.linear.poles.size()) + ")");
    K_ = PlaceDecoupled(A, B, spec.linear.poles);
    poles_ = linear::Eigenvalues(A - B * K_);
  } else {
    const Eigen::MatrixXd Q = Diagonal(spec.linear.q, "q", n);
    const Eigen::MatrixXd R = Diagonal(spec.linear.r, "r", 2);
    if (R.diagonal().minCoeff() <= 0) throw std::invalid_argument("r must be positive definite (every entry > 0)");
    const linear::LqrResult r = CachedRiccatiDesign(kind, A, B, Q, R, dt_);
    K_ = r.K;
    poles_ = r.closed_loop_poles;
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
  // At most 7 entries on the stack: this runs at every tick of every run of a sweep, where a
  // heap vector and Eigen's general matrix-vector product cost 5 % of the time.
  std::array<double, 7> z{Xi(p_, x) - ref.xi, x.theta() - ref.theta, x.gamma() - ref.gamma, x.u() - ref.u,
                          x.theta_dot() - ref.theta_dot, x.gamma_dot() - ref.gamma_dot, 0.0};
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
