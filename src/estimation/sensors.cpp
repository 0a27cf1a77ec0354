#include "twip/estimation/sensors.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "twip/common/field_visitors.hpp"

namespace twip::estimation {
namespace {

Eigen::Vector3d Normal3(common::SequentialStream& rng) {
  // Drawn in a fixed order (x, y, z): no unspecified evaluation order of function arguments.
  Eigen::Vector3d n;
  n.x() = rng.Normal();
  n.y() = rng.Normal();
  n.z() = rng.Normal();
  return n;
}

}  // namespace

void ThrowIfInvalid(const std::vector<ParamError>& errors) {
  if (errors.empty()) return;
  std::string message;
  for (const ParamError& e : errors)
    message += (message.empty() ? "" : "; ") + e.field + " " + e.message;
  throw std::invalid_argument(message);
}

// ---- physics ----

Eigen::Vector3d CalcImuAngularRate(const State& x) {
  const double s = std::sin(x.gamma());
  const double c = std::cos(x.gamma());
  return {-s * x.theta_dot(), x.gamma_dot(), c * x.theta_dot()};
}

Eigen::Vector3d CalcImuSpecificForce(const Params& p, const State& x,
                                     const AccelerationsT<double>& a, double d) {
  const double s = std::sin(x.gamma());
  const double c = std::cos(x.gamma());
  const double td = x.theta_dot();
  const double gd = x.gamma_dot();
  // P = O + d (s X1 + c Z1); frame 1 turns at theta' about Z1, hence the Coriolis/centripetal
  // terms.
  const double fx = a.u_dot + d * c * a.gamma_ddot - d * s * (gd * gd + td * td);
  const double fy = d * s * a.theta_ddot + 2 * d * c * td * gd + td * x.u();
  const double fz = -d * s * a.gamma_ddot - d * c * gd * gd + p.g;  // + g: minus gravity (0,0,-g)
  return {c * fx - s * fz, fy, s * fx + c * fz};
}

Eigen::Vector2d CalcEncoderAngles(const State& x) {
  return {x.phi1() - x.gamma(), x.phi2() - x.gamma()};
}

double AccelerometerPitch(const Eigen::Vector3d& f_b) { return std::atan2(-f_b.x(), f_b.z()); }

// ---- IMU ----

std::vector<ParamError> Validate(const ImuParams& imu) { return common::ValidateFields(imu); }

Imu::Imu(const ImuParams& params, std::uint64_t seed)
    : params_(params), rng_(seed), bias_(params.gyro_bias) {
  ThrowIfInvalid(Validate(params));
}

ImuReading Imu::Sample(double t, const Params& p, const State& x, const AccelerationsT<double>& a) {
  if (!std::isfinite(t)) throw std::invalid_argument("Imu::Sample: t must be finite");
  if (started_ && t < t_prev_)
    throw std::invalid_argument("Imu::Sample: time went backwards (t = " + std::to_string(t) +
                                " after " + std::to_string(t_prev_) + ")");
  const double dt = started_ ? t - t_prev_ : 0.0;
  started_ = true;
  t_prev_ = t;
  bias_ += params_.gyro_bias_drift * std::sqrt(dt) * Normal3(rng_);
  const Eigen::Vector3d gyro_noise = Normal3(rng_);
  const Eigen::Vector3d accel_noise = Normal3(rng_);
  ImuReading r;
  r.t = t;
  r.gyro = CalcImuAngularRate(x) + bias_ + params_.gyro_noise * gyro_noise;
  r.accel = CalcImuSpecificForce(p, x, a, params_.height) + params_.accel_bias +
            params_.accel_noise * accel_noise;
  return r;
}

// ---- encoders ----

std::vector<ParamError> Validate(const EncoderParams& enc) { return common::ValidateFields(enc); }

long QuantizeEncoderAngle(double angle, int counts_per_rev) {
  if (counts_per_rev <= 0) throw std::invalid_argument("encoder_counts must be a positive integer");
  if (!std::isfinite(angle))
    throw std::invalid_argument("QuantizeEncoderAngle: angle must be finite");
  const double q = 2 * std::numbers::pi / counts_per_rev;
  if (std::abs(angle / q) > 0x1.0p62)
    throw std::invalid_argument("QuantizeEncoderAngle: angle out of the count range");
  long k = static_cast<long>(std::floor(angle / q));
  // angle / q can round across an integer; settle k against the reported angle k * q itself.
  while (static_cast<double>(k) * q > angle) --k;
  while (static_cast<double>(k + 1) * q <= angle) ++k;
  return k;
}

Encoders::Encoders(const EncoderParams& params) : params_(params) {
  ThrowIfInvalid(Validate(params));
}

double Encoders::resolution() const { return 2 * std::numbers::pi / params_.counts_per_rev; }

EncoderReading Encoders::Sample(double t, const State& x) const {
  const Eigen::Vector2d rel = CalcEncoderAngles(x);
  const double q = resolution();
  EncoderReading r;
  r.t = t;
  r.count1 = QuantizeEncoderAngle(rel[0], params_.counts_per_rev);
  r.count2 = QuantizeEncoderAngle(rel[1], params_.counts_per_rev);
  r.angle1 = static_cast<double>(r.count1) * q;
  r.angle2 = static_cast<double>(r.count2) * q;
  return r;
}

}  // namespace twip::estimation
