// What the robot's sensors see: an IMU on the chassis (rate gyro and accelerometer) and an
// incremental encoder on each wheel motor. Noise-free physics as pure functions, then sensor
// classes that add bias, bias random walk, white noise and quantisation.
//
// Frames (docs/control-sensors.md): frame 1 has X1 forward, Y1 left (to wheel 1), Z1 up and turns
// with the heading theta. The body (chassis) frame b is frame 1 pitched by gamma about Y1:
//   x_b = (cos g, 0, -sin g), y_b = Y1, z_b = (sin g, 0, cos g)   (in frame 1, g = gamma),
// z_b along the chassis axis from the axle towards the chassis centre of mass. IMU readings are in
// the body frame, as a strapped-down IMU on the chassis reports them.
//
// Randomness is bit-for-bit repeatable for a given seed and independent of the standard
// library's distributions: std::mt19937_64 (fully specified by the standard) supplies the bits,
// and the normal deviates are made here (Marsaglia's polar method on 53-bit uniforms).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "twip/common/fields.hpp"
#include "twip/common/random.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace twip::estimation {

// ---- noise-free physics ----

/// Angular velocity of the chassis in the body frame [rad/s]: omega = theta' Z1 + gamma' Y1, so
/// (-sin(gamma) theta', gamma', cos(gamma) theta').
Eigen::Vector3d CalcImuAngularRate(const State& x);

/// Specific force f = a_P - g_vec that an ideal accelerometer at the chassis-axis point P at
/// distance d [m] from the axle midpoint reads, in the body frame [m/s^2]. g_vec = (0, 0, -g).
///
/// With s, c of gamma and a the accelerations of the true motion, P's inertial acceleration in
/// frame 1 (which turns at theta') is
///   a1 = (u' + d c gamma'' - d s (gamma'^2 + theta'^2),
///         d s theta'' + 2 d c theta' gamma' + theta' u,
///         -d s gamma'' - d c gamma'^2),
/// f1 = a1 + (0, 0, g), and f_b = (c f1x - s f1z, f1y, s f1x + c f1z).
/// At rest tilted by gamma: f_b = (-g sin(gamma), 0, g cos(gamma)).
Eigen::Vector3d CalcImuSpecificForce(const Params& p, const State& x,
                                     const AccelerationsT<double>& a, double d);

/// Angles that the motor encoders measure: each wheel relative to the chassis, phi_i - gamma
/// [rad], (wheel 1, wheel 2).
Eigen::Vector2d CalcEncoderAngles(const State& x);

/// Pitch angle that the accelerometer implies if the specific force were gravity only,
/// atan2(-f_bx, f_bz) [rad]. f_b is the body-frame specific force [m/s^2].
double AccelerometerPitch(const Eigen::Vector3d& f_b);

// ---- IMU ----

/// IMU on the chassis. Noise model per body axis (docs/control-sensors.md §3): at sample k,
///   b_k = b_{k-1} + gyro_bias_drift sqrt(t_k - t_{k-1}) N(0,1)          (b_0 = gyro_bias)
///   gyro_k  = omega(t_k) + b_k + gyro_noise N(0,1)
///   accel_k = f(t_k) + accel_bias + accel_noise N(0,1)
struct ImuParams {
  double rate = 200;      ///< sample rate [Hz]; the caller samples at it (Imu::period())
  double height = 0.1;    ///< d: distance of the IMU along the chassis axis from the axle [m]
  double gyro_noise = 0;  ///< std of the white gyro noise, per sample and axis [rad/s]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< initial gyro bias, body frame [rad/s]
  double gyro_bias_drift = 0;  ///< density of the bias random walk, per axis [rad/s/sqrt(s)]
  double accel_noise = 0;  ///< std of the white accelerometer noise, per sample and axis [m/s^2]
  /// Constant accelerometer bias, body frame [m/s^2].
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

/// The IMU's fields as a scenario's [sensors] names them (twip/common/fields.hpp). A bias is one
/// number for the three axes there; code may set the axes apart.
template <class V>
void VisitFields(ImuParams& p, V& v) {
  v.Number({.key = "imu_rate",
            .unit = "Hz",
            .doc = "IMU sample rate",
            .bound = common::Bound::kPositive},
           p.rate);
  v.Number({.key = "imu_height",
            .unit = "m",
            .doc = "IMU position on the chassis axis above the "
                   "axle"},
           p.height);
  v.Number({.key = "gyro_noise",
            .unit = "rad/s",
            .doc = "std of the white gyro noise, per "
                   "sample and axis",
            .bound = common::Bound::kNonNegative},
           p.gyro_noise);
  // The first non-finite axis, so that a validator sees it.
  const auto one = [](const Eigen::Vector3d& b) {
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(b[i])) return b[i];
    return b.x();
  };
  double gyro_bias = one(p.gyro_bias), accel_bias = one(p.accel_bias);
  v.Number({.key = "gyro_bias", .unit = "rad/s", .doc = "initial gyro bias, each body axis"},
           gyro_bias);
  v.Number({.key = "gyro_bias_drift",
            .unit = "rad/s/sqrt(s)",
            .doc = "density of the gyro bias random walk, per axis",
            .bound = common::Bound::kNonNegative},
           p.gyro_bias_drift);
  v.Number({.key = "accel_noise",
            .unit = "m/s^2",
            .doc = "std of the white accelerometer noise, "
                   "per sample and axis",
            .bound = common::Bound::kNonNegative},
           p.accel_noise);
  v.Number({.key = "accel_bias",
            .unit = "m/s^2",
            .doc = "constant accelerometer bias, each body "
                   "axis"},
           accel_bias);
  if constexpr (common::kWritesFields<V>) {
    p.gyro_bias.setConstant(gyro_bias);
    p.accel_bias.setConstant(accel_bias);
  }
}

/// Checks every field against its bound (VisitFields): rate > 0, height and biases finite, the
/// noise and drift values >= 0. Fields are named by their [sensors] keys ("imu_rate"). Empty for
/// a valid set.
std::vector<ParamError> Validate(const ImuParams& imu);

/// One IMU sample, body frame.
struct ImuReading {
  double t = 0;                                     ///< sample time [s]
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< angular rate [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< specific force [m/s^2]
};

/// A noisy IMU with its own random generator.
class Imu {
 public:
  /// Throws std::invalid_argument naming the fields ("imu.rate must be finite and > 0 (got 0)").
  Imu(const ImuParams& params, std::uint64_t seed);

  /// Reading at time t [s] for the true state x and its true accelerations a (CalcAccelerations).
  /// Times must not decrease (std::invalid_argument otherwise); the bias walk is advanced by the
  /// time since the previous sample (none before the first). Nine normal deviates are drawn per
  /// sample whatever the noise settings (bias walk xyz, gyro xyz, accel xyz), so switching one
  /// noise off leaves the others' sequences unchanged.
  ImuReading Sample(double t, const Params& p, const State& x, const AccelerationsT<double>& a);

  const ImuParams& params() const { return params_; }
  double period() const { return 1 / params_.rate; }          ///< [s]
  const Eigen::Vector3d& gyro_bias() const { return bias_; }  ///< current bias, body frame [rad/s]

 private:
  ImuParams params_;
  common::SequentialStream rng_;
  Eigen::Vector3d bias_;
  double t_prev_ = 0;
  bool started_ = false;
};

// ---- wheel encoders ----

/// Incremental encoders on the two wheel motors (chassis-mounted, so they see phi_i - gamma).
struct EncoderParams {
  double rate = 200;          ///< sample rate [Hz]
  int counts_per_rev = 2048;  ///< N: counts per wheel revolution (after the gearbox, at the wheel)
};

/// The encoders' fields as a scenario's [sensors] names them.
template <class V>
void VisitFields(EncoderParams& p, V& v) {
  v.Number({.key = "encoder_rate",
            .unit = "Hz",
            .doc = "encoder sample rate",
            .bound = common::Bound::kPositive},
           p.rate);
  v.Integer({.key = "encoder_counts",
             .unit = "1",
             .doc = "counts per wheel revolution",
             .bound = common::Bound::kRange,
             .lo = 1,
             .hi = 1 << 30,
             .range_text = "must be a positive integer (counts per wheel revolution)"},
            p.counts_per_rev);
}

/// Checks every field against its bound: rate > 0, counts_per_rev in [1, 2^30]. Fields are named
/// by their [sensors] keys ("encoder_rate").
std::vector<ParamError> Validate(const EncoderParams& enc);

/// Encoder count of an angle: floor(angle / q) with q = 2 pi / N, made exact with respect to the
/// reported angle count * q, so that count * q <= angle < (count + 1) * q holds in doubles
/// (an angle computed as k * q gives exactly k).
long QuantizeEncoderAngle(double angle, int counts_per_rev);

/// One sample of both encoders.
struct EncoderReading {
  double t = 0;       ///< sample time [s]
  long count1 = 0;    ///< wheel 1 (left) count, floor((phi1 - gamma) / q)
  long count2 = 0;    ///< wheel 2 (right) count
  double angle1 = 0;  ///< count1 * q: the quantised phi1 - gamma [rad]
  double angle2 = 0;  ///< count2 * q [rad]
};

/// Ideal quantising encoders: zero count at phi_i - gamma = 0, no noise, no missed counts.
class Encoders {
 public:
  /// Throws std::invalid_argument naming the field on bad params.
  explicit Encoders(const EncoderParams& params);
  EncoderReading Sample(double t, const State& x) const;
  const EncoderParams& params() const { return params_; }
  double period() const { return 1 / params_.rate; }  ///< [s]
  double resolution() const;                          ///< q = 2 pi / N [rad]

 private:
  EncoderParams params_;
};

/// Throws SpecError (a std::invalid_argument: "FIELD: message; ...") if errors is not empty.
void ThrowIfInvalid(const std::vector<ParamError>& errors);

}  // namespace twip::estimation
