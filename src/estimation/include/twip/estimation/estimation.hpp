// What the controller knows: the sensors of [sensors] and the estimator of [estimator], as one
// object the closed loop feeds with the true state at the sensors' sample times.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>

#include "twip/estimation/estimators.hpp"
#include "twip/estimation/sensors.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::estimation {

/// The scenario's [sensors] table. Without it (or with enabled = false) the estimator kind must
/// be "true_state".
struct SensorSpec {
  bool enabled = false;    ///< a scenario's [sensors] table sets it (enabled = false clears it)
  std::uint64_t seed = 1;  ///< seeds every noise source (each sensor derives its own stream)
  ImuParams imu{.rate = 500};
  EncoderParams encoders{.rate = 500};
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

namespace fields {
inline constexpr std::string_view kEstimatorKinds[] = {"true_state", "complementary", "kalman"};
inline constexpr std::string_view kHeadingRateSources[] = {"encoders", "gyro"};
}  // namespace fields

/// [sensors]
template <class V>
void VisitFields(SensorSpec& s, V& v) {
  v.Bool({.key = "enabled",
          .doc = "simulate the sensors (the table's presence enables them)",
          .default_text = "true in a [sensors] table"},
         s.enabled);
  v.Integer({.key = "seed",
             .unit = "1",
             .doc = "seeds every noise source",
             .bound = common::Bound::kNonNegative,
             .range_text = "must be an integer >= 0"},
            s.seed);
  VisitFields(s.imu, v);
  VisitFields(s.encoders, v);
}

/// [estimator]
template <class V>
void VisitFields(EstimatorSpec& e, V& v) {
  v.Choice({.key = "type",
            .doc = "what the controller sees: the true state, or a filter of the "
                   "sensors (needs [sensors])",
            .choices = fields::kEstimatorKinds,
            .choice_what = "estimator type"},
           e.kind);
  v.Number({.key = "time_constant",
            .unit = "s",
            .doc = "complementary filter time constant",
            .bound = common::Bound::kPositive},
           e.params.time_constant);
  v.Choice({.key = "heading_rate",
            .doc = "heading rate from the encoders or from the gyro",
            .choices = fields::kHeadingRateSources,
            .choice_what = "heading-rate source"},
           e.params.heading_rate);
  v.Integer({.key = "rate_window",
             .unit = "1",
             .doc = "encoder periods the wheel rates are "
                    "differenced over",
             .bound = common::Bound::kRange,
             .lo = 1,
             .hi = 1000,
             .range_text = "must be an integer in [1, 1000] (encoder periods)"},
            e.params.rate_window);
  v.Number({.key = "accel_pitch_std",
            .unit = "rad",
            .doc = "Kalman: std of the accelerometer "
                   "pitch",
            .bound = common::Bound::kPositive},
           e.accel_pitch_std);
  v.Number({.key = "initial_bias_std",
            .unit = "rad/s",
            .doc = "Kalman: prior std of the gyro "
                   "bias",
            .bound = common::Bound::kPositive},
           e.initial_bias_std);
  v.Number({.key = "accel_inflation",
            .unit = "1",
            .doc = "Kalman: inflation gain of the "
                   "measurement noise under acceleration",
            .bound = common::Bound::kNonNegative},
           e.accel_inflation);
}

/// The last raw readings, for the record.
struct Measurements {
  double gyro_y = 0;                  ///< gyro about the chassis y axis [rad/s]
  double accel_pitch = 0;             ///< atan2(-f_x, f_z) of the accelerometer [rad]
  double encoder1 = 0, encoder2 = 0;  ///< quantised phi_i - gamma [rad]
};

class Estimation {
 public:
  /// Throws std::invalid_argument naming the field for invalid sensor or estimator settings.
  /// With `custom`, it is fed the readings and asked for the estimate instead of the built-in
  /// estimator of `estimator` (which is then not built); it must outlive this object.
  Estimation(const SensorSpec& sensors, const EstimatorSpec& estimator, const Params& p,
             const State& x0, Estimator* custom = nullptr);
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

  /// Whether the estimate comes from the sensors (a built-in or custom estimator).
  bool Estimates() const;

  Measurements Last() const { return last_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SensorSpec sensors_;
  EstimatorSpec estimator_;
  Measurements last_;
};

}  // namespace twip::estimation
