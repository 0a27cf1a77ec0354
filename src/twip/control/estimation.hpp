// What the controller knows: the sensors of [sensors] and the estimator of [estimator], as one
// object the closed loop feeds with the true state at the sensors' sample times.
#pragma once

#include <limits>
#include <memory>

#include "twip/control/loop_spec.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::control {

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

}  // namespace twip::control
