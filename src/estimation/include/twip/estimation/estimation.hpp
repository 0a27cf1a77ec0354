// What the controller knows: the sensors of [sensors] and the estimator of [estimator], as one
// object the closed loop feeds with the true state at the sensors' sample times.
#pragma once

#include <limits>
#include <memory>

#include <cstdint>
#include <optional>
#include <string_view>

#include "twip/estimation/estimators.hpp"
#include "twip/estimation/sensors.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::estimation {

/// The scenario's [sensors] table. Without it (or with enabled = false) the estimator kind must
/// be "true_state".
struct SensorSpec {
  bool enabled = false;
  std::uint64_t seed = 1;  ///< seeds every noise source (each sensor derives its own stream)
  ImuParams imu;
  EncoderParams encoders;
};

enum class EstimatorKind {
  kTrueState,      ///< "true_state": the controller sees the plant's true state
  kComplementary,  ///< "complementary": complementary filter on gyro and accelerometer pitch
  kKalman,         ///< "kalman": Kalman filter on pitch and gyro bias
};
std::string_view EstimatorKindName(EstimatorKind k);
std::optional<EstimatorKind> ParseEstimatorKind(std::string_view name);

/// The scenario's [estimator] table.
struct EstimatorSpec {
  EstimatorKind kind = EstimatorKind::kTrueState;
  /// Filter settings (the pitch filter kind follows `kind`): complementary time constant,
  /// heading-rate source, encoder rate window.
  StateEstimatorParams params;
  /// Kalman filter tuning: the accelerometer pitch's standard deviation [rad] (its measurement
  /// noise R = accel_pitch_std^2; motion accelerations make it far larger than the sensor noise
  /// alone), the prior standard deviation of the gyro bias [rad/s], and the inflation gain of R
  /// under acceleration (PitchKalmanParams::accel_inflation). The process noise comes from
  /// [sensors] (gyro_noise, gyro_bias_drift).
  double accel_pitch_std = 0.05;
  double initial_bias_std = 0.02;
  double accel_inflation = 0;
};


/// The last raw readings, for the record.
struct Measurements {
  double gyro_y = 0;       ///< gyro about the chassis y axis [rad/s]
  double accel_pitch = 0;  ///< atan2(-f_x, f_z) of the accelerometer [rad]
  double encoder1 = 0, encoder2 = 0;  ///< quantised phi_i - gamma [rad]
};

class Estimation {
 public:
  /// Throws std::invalid_argument naming the field for invalid sensor or estimator settings.
  Estimation(const SensorSpec& sensors, const EstimatorSpec& estimator, const Params& p,
             const State& x0);
  ~Estimation();
  Estimation(const Estimation&) = delete;
  Estimation& operator=(const Estimation&) = delete;

  /// Sample periods [s]; infinity when the sensor is off.
  double ImuPeriod() const;
  double EncoderPeriod() const;

  /// Sensor samples at time t [s] of the true state x (and its true accelerations a).
  void SampleImu(double t, const Params& p, const State& x, const AccelerationsT<double>& a);
  void SampleEncoders(double t, const State& x);

  /// The controller's state estimate; x_true is returned for EstimatorKind::kTrueState.
  State Estimate(const State& x_true) const;

  Measurements Last() const { return last_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SensorSpec sensors_;
  EstimatorSpec estimator_;
  Measurements last_;
};

}  // namespace twip::estimation
