// The closed loop as a scenario describes it: controller, sensors, estimator, disturbances and
// references (the [controller], [sensors], [estimator], [disturbance] and [reference] tables).
// Plain values; sim/closed_loop.hpp runs them.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "twip/control/controller.hpp"
#include "twip/control/estimators.hpp"
#include "twip/control/reference.hpp"
#include "twip/control/sensors.hpp"

namespace twip::control {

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

/// A force on the chassis over [t, t + duration), frame 1 (it turns with the robot) [N].
struct PushSpec {
  double t = 1;            ///< [s]
  double duration = 0.1;   ///< [s]
  double force_x = 0;      ///< forward [N]
  double force_y = 0;      ///< to the left [N]
  double height = 0.25;    ///< point of the chassis axis above the axle [m]
};

/// A point mass put on the chassis axis at time t (the chassis' mass, centre of mass and inertia
/// change; the state is continuous). The controller keeps its nominal design.
struct PayloadSpec {
  double t = 1;        ///< [s]
  double mass = 0;     ///< [kg] (negative: removed)
  double height = 0.3; ///< on the chassis axis above the axle [m]
};

/// The scenario's [disturbance] table.
struct DisturbanceSpec {
  std::optional<PushSpec> push;
  std::optional<PayloadSpec> payload;
  double slope = 0;            ///< floor inclination [rad], |slope| < pi/2
  double slope_direction = 0;  ///< azimuth of the uphill direction from X0 [rad]
};

/// Everything of a closed-loop scenario beyond the open-loop plant.
struct ClosedLoopSpec {
  ControllerSpec controller;
  SensorSpec sensors;
  EstimatorSpec estimator;
  DisturbanceSpec disturbance;
  ReferenceSpec reference;
};

}  // namespace twip::control
