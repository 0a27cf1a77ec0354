#include "twip/estimation/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace twip::estimation {
namespace {

// Seconds since the previous reading; throws if time went backwards.
double Elapsed(const char* who, double t, double t_prev, bool started) {
  if (!std::isfinite(t))
    throw std::invalid_argument(std::string(who) + ": reading time must be finite");
  if (started && t < t_prev)
    throw std::invalid_argument(std::string(who) + ": readings out of order (t = " +
                                std::to_string(t) + " after " + std::to_string(t_prev) + ")");
  return started ? t - t_prev : 0.0;
}

// Angle difference wrapped to [-pi, pi], for the innovation of an angle measurement.
double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// sin(x)/x, with its series near 0 (where the quotient loses precision).
double Sinc(double x) { return std::abs(x) < 1e-4 ? 1 - x * x / 6 : std::sin(x) / x; }

void CheckNonNegative(std::vector<ParamError>& e, const char* field, double v) {
  if (!std::isfinite(v) || !(v >= 0))
    e.push_back({field, "must be finite and >= 0 (got " + std::to_string(v) + ")"});
}
void CheckPositive(std::vector<ParamError>& e, const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0))
    e.push_back({field, "must be finite and > 0 (got " + std::to_string(v) + ")"});
}

}  // namespace

// ---- complementary filter ----

ComplementaryFilter::ComplementaryFilter(double time_constant, double gyro_bias)
    : tau_(time_constant), bias_(gyro_bias) {
  std::vector<ParamError> e;
  CheckPositive(e, "complementary.time_constant", time_constant);
  if (!std::isfinite(gyro_bias)) e.push_back({"complementary.gyro_bias", "must be finite"});
  ThrowIfInvalid(e);
  est_.gyro_bias = bias_;
}

const PitchEstimate& ComplementaryFilter::Update(const ImuReading& r) {
  const double dt = Elapsed("ComplementaryFilter", r.t, t_prev_, initialized_);
  t_prev_ = r.t;
  const double gamma_acc = AccelerometerPitch(r.accel);
  const double rate = r.gyro.y() - bias_;
  if (!initialized_) {
    initialized_ = true;
    est_.gamma = gamma0_.value_or(gamma_acc);
  } else {
    const double alpha = tau_ / (tau_ + dt);
    // Blend on the wrapped difference so that a pitch near +-pi does not average to 0.
    const double predicted = est_.gamma + rate * dt;
    est_.gamma = predicted + (1 - alpha) * WrapAngle(gamma_acc - predicted);
  }
  est_.gamma_dot = rate;
  est_.gyro_bias = bias_;
  return est_;
}

// ---- Kalman filter ----

PitchKalmanParams PitchKalmanParams::FromImu(const ImuParams& imu, double g) {
  PitchKalmanParams k;
  k.gyro_noise = imu.gyro_noise;
  k.gyro_bias_drift = imu.gyro_bias_drift;
  k.accel_noise = std::max(imu.accel_noise, 1e-3);
  k.g = g;
  return k;
}

std::vector<ParamError> Validate(const PitchKalmanParams& k) {
  std::vector<ParamError> e;
  CheckNonNegative(e, "kalman.gyro_noise", k.gyro_noise);
  CheckNonNegative(e, "kalman.gyro_bias_drift", k.gyro_bias_drift);
  CheckPositive(e, "kalman.accel_noise", k.accel_noise);
  CheckPositive(e, "kalman.g", k.g);
  if (!std::isfinite(k.initial_bias)) e.push_back({"kalman.initial_bias", "must be finite"});
  CheckPositive(e, "kalman.initial_bias_std", k.initial_bias_std);
  CheckNonNegative(e, "kalman.accel_inflation", k.accel_inflation);
  return e;
}

PitchKalmanFilter::PitchKalmanFilter(const PitchKalmanParams& params) : params_(params) {
  ThrowIfInvalid(Validate(params));
}

const PitchEstimate& PitchKalmanFilter::Update(const ImuReading& r) {
  const PitchKalmanParams& k = params_;
  const double dt = Elapsed("PitchKalmanFilter", r.t, t_prev_, initialized_);
  t_prev_ = r.t;

  // Measurement variance: first-order angle noise of atan2 (isotropic: (sigma_a/g)^2 at any
  // tilt), inflated when |f| departs from g by more than the noise explains (acceleration).
  const double sa = k.accel_noise / k.g;
  const double excess = std::max(0.0, std::abs(r.accel.norm() - k.g) - 3 * k.accel_noise);
  const double R = sa * sa + std::pow(k.accel_inflation * excess / k.g, 2);
  const double z = AccelerometerPitch(r.accel);

  if (!initialized_) {
    initialized_ = true;
    est_.gamma = gamma0_.value_or(z);
    est_.gyro_bias = k.initial_bias;
    // A known start is exact up to round-off; an accelerometer start is one measurement.
    P_ << (gamma0_ ? 1e-12 : R), 0, 0, k.initial_bias_std * k.initial_bias_std;
  } else {
    // Predict with the bias of the previous step (see the header for Q).
    est_.gamma += (r.gyro.y() - est_.gyro_bias) * dt;
    Eigen::Matrix2d F;
    F << 1, -dt, 0, 1;
    const double qg = k.gyro_noise * k.gyro_noise;
    const double qd = k.gyro_bias_drift * k.gyro_bias_drift;
    Eigen::Matrix2d Q;
    Q << qg * dt * dt + qd * dt * dt * dt, -qd * dt * dt, -qd * dt * dt, qd * dt;
    P_ = F * P_ * F.transpose() + Q;

    // Update with the accelerometer angle (scalar measurement, Joseph form for symmetry).
    const double S = P_(0, 0) + R;
    const Eigen::Vector2d K = P_.col(0) / S;
    const double innovation = WrapAngle(z - est_.gamma);
    est_.gamma += K[0] * innovation;
    est_.gyro_bias += K[1] * innovation;
    const Eigen::RowVector2d H(1, 0);
    const Eigen::Matrix2d IKH = Eigen::Matrix2d::Identity() - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  }
  est_.gamma_dot = r.gyro.y() - est_.gyro_bias;
  return est_;
}

// ---- full-state estimator ----

namespace {

std::variant<ComplementaryFilter, PitchKalmanFilter> MakeFilter(const Params& robot,
                                                                const ImuParams& imu,
                                                                const StateEstimatorParams& p) {
  if (p.pitch_filter == PitchFilterKind::kComplementary)
    return ComplementaryFilter(p.time_constant);
  return PitchKalmanFilter(p.kalman ? *p.kalman : PitchKalmanParams::FromImu(imu, robot.g));
}

const StateEstimatorParams& CheckEstimatorParams(const Params& robot, const ImuParams& imu,
                                                 const EncoderParams& enc,
                                                 const StateEstimatorParams& p) {
  std::vector<ParamError> e = Validate(imu);
  for (ParamError& x : Validate(enc)) e.push_back(std::move(x));
  if (!(robot.r_w > 0) || !std::isfinite(robot.r_w)) e.push_back({"r_w", "must be finite and > 0"});
  if (!(robot.l > 0) || !std::isfinite(robot.l)) e.push_back({"l", "must be finite and > 0"});
  if (p.rate_window < 1)
    e.push_back({"estimator.rate_window",
                 "must be a positive integer (got " + std::to_string(p.rate_window) + ")"});
  if (p.pitch_filter != PitchFilterKind::kComplementary &&
      p.pitch_filter != PitchFilterKind::kKalman)
    e.push_back({"estimator.pitch_filter", "must be complementary or kalman"});
  if (p.heading_rate != HeadingRateSource::kEncoders && p.heading_rate != HeadingRateSource::kGyro)
    e.push_back({"estimator.heading_rate", "must be encoders or gyro"});
  ThrowIfInvalid(e);
  return p;
}

}  // namespace

StateEstimator::StateEstimator(const Params& robot, const ImuParams& imu,
                               const EncoderParams& encoders, const StateEstimatorParams& params)
    : robot_(robot),
      params_(CheckEstimatorParams(robot, imu, encoders, params)),
      filter_(MakeFilter(robot, imu, params)) {
  Reset(State());
}

void StateEstimator::Reset(const State& x0) {
  x0_ = x0;
  x_ = x0.x();
  y_ = x0.y();
  theta_ = x0.theta();
  window_.clear();
  const WheelRatesT<double> w = CalcWheelRates(robot_, x0);
  rel_rate1_ = w.phi1_dot - x0.gamma_dot();
  rel_rate2_ = w.phi2_dot - x0.gamma_dot();
  last_imu_.reset();
  std::visit([&x0](auto& f) { f.Reset(x0.gamma()); }, filter_);
}

PitchEstimate StateEstimator::Pitch() const {
  return std::visit(
      [this](const auto& f) {
        return f.initialized() ? f.estimate() : PitchEstimate{x0_.gamma(), x0_.gamma_dot(), 0.0};
      },
      filter_);
}

void StateEstimator::OnImu(const ImuReading& r) {
  std::visit([&r](auto& f) { f.Update(r); }, filter_);
  last_imu_ = r;
}

void StateEstimator::OnEncoders(const EncoderReading& r) {
  const double gamma = Pitch().gamma;
  if (!window_.empty()) {
    const EncoderReading& prev = window_.back();
    const double dt = Elapsed("StateEstimator::OnEncoders", r.t, prev.t, true);
    // Dead reckoning over the last period: both wheels' absolute angle increments.
    const double d1 = r.angle1 - prev.angle1;
    const double d2 = r.angle2 - prev.angle2;
    const double ds = robot_.r_w * ((d1 + d2) / 2 + (gamma - gamma_at_encoders_));
    const double dtheta = params_.heading_rate == HeadingRateSource::kEncoders
                              ? robot_.r_w * (d2 - d1) / (2 * robot_.l)
                              : Estimate().theta_dot() * dt;
    const double chord = ds * Sinc(dtheta / 2);
    x_ += chord * std::cos(theta_ + dtheta / 2);
    y_ += chord * std::sin(theta_ + dtheta / 2);
    theta_ += dtheta;
  }
  window_.push_back(r);
  gamma_at_encoders_ = gamma;
  while (static_cast<int>(window_.size()) > params_.rate_window + 1) window_.pop_front();
  const EncoderReading& oldest = window_.front();
  const double span = r.t - oldest.t;
  if (window_.size() >= 2 && span > 0) {
    rel_rate1_ = (r.angle1 - oldest.angle1) / span;
    rel_rate2_ = (r.angle2 - oldest.angle2) / span;
  }
}

State StateEstimator::Estimate() const {
  const PitchEstimate pitch = Pitch();
  const double r = robot_.r_w;
  State x;
  x.x() = x_;
  x.y() = y_;
  x.theta() = theta_;
  x.gamma() = pitch.gamma;
  x.gamma_dot() = pitch.gamma_dot;
  if (window_.empty()) {
    x.phi1() = x0_.phi1();
    x.phi2() = x0_.phi2();
  } else {
    x.phi1() = window_.back().angle1 + pitch.gamma;
    x.phi2() = window_.back().angle2 + pitch.gamma;
  }
  const double phi1_dot = rel_rate1_ + pitch.gamma_dot;
  const double phi2_dot = rel_rate2_ + pitch.gamma_dot;
  x.u() = r * (phi1_dot + phi2_dot) / 2;
  if (params_.heading_rate == HeadingRateSource::kEncoders) {
    x.theta_dot() = r * (phi2_dot - phi1_dot) / (2 * robot_.l);
  } else if (last_imu_) {
    const Eigen::Vector3d& w = last_imu_->gyro;
    x.theta_dot() = std::cos(pitch.gamma) * w.z() - std::sin(pitch.gamma) * w.x();
  } else {
    x.theta_dot() = x0_.theta_dot();
  }
  return x;
}

}  // namespace twip::estimation
