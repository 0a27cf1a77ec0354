// State estimation from the IMU and the wheel encoders: two pitch filters (complementary, and a
// two-state Kalman filter that also estimates the gyro bias) and a full 9-state estimator that a
// controller reads, with wheel rates from the encoders and the pose by dead reckoning.
//
// All filters take readings in time order (std::invalid_argument otherwise) and initialise the
// pitch from the first reading's accelerometer angle. Equations: docs/control-sensors.md §5-§7.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <variant>
#include <vector>

#include "twip/estimation/sensors.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace twip::estimation {

/// Estimated pitch motion.
struct PitchEstimate {
  double gamma = 0;      ///< pitch from upright [rad]
  double gamma_dot = 0;  ///< pitch rate [rad/s]
  double gyro_bias = 0;  ///< bias of the body-y gyro axis used for gamma_dot [rad/s]
};

/// Complementary filter: integrated gyro high-passed, accelerometer angle low-passed, both with
/// the time constant tau. On each reading, with dt since the previous one,
///   gamma <- alpha (gamma + (omega_y - b) dt) + (1 - alpha) gamma_acc,   alpha = tau / (tau + dt),
///   gamma_acc = atan2(-f_bx, f_bz),   gamma_dot = omega_y - b,
/// b a known (calibrated) bias, 0 for the plain filter. An uncompensated constant gyro bias
/// e leaves the steady-state error exactly e tau on a constant tilt (docs §5).
class ComplementaryFilter {
 public:
  /// tau [s] must be finite and > 0; gyro_bias [rad/s] finite. Throws std::invalid_argument.
  explicit ComplementaryFilter(double time_constant, double gyro_bias = 0);
  const PitchEstimate& Update(const ImuReading& r);
  const PitchEstimate& estimate() const { return est_; }
  bool initialized() const { return initialized_; }
  double time_constant() const { return tau_; }
  /// The next reading initialises again: the pitch from gamma0 [rad] when given (a known start),
  /// else from the accelerometer.
  void Reset(std::optional<double> gamma0 = std::nullopt) {
    initialized_ = false;
    gamma0_ = gamma0;
  }

 private:
  double tau_;
  double bias_;
  PitchEstimate est_;
  bool initialized_ = false;
  std::optional<double> gamma0_;
  double t_prev_ = 0;
};

/// Noise model and tuning of PitchKalmanFilter. Units as in ImuParams.
struct PitchKalmanParams {
  double gyro_noise = 0;       ///< sigma_g: white gyro noise std per sample [rad/s]
  double gyro_bias_drift = 0;  ///< sigma_d: bias random-walk density [rad/s/sqrt(s)]
  double accel_noise = 1e-3;  ///< sigma_a: accelerometer noise std per sample and axis, > 0 [m/s^2]
  double g = 9.81;            ///< gravity [m/s^2], the scale of the accelerometer angle
  double initial_bias = 0;    ///< prior mean of the gyro bias [rad/s]
  double initial_bias_std = 0.05;  ///< prior std of the gyro bias [rad/s]
  /// Dimensionless gain k of the measurement-variance inflation for accelerating motion (0: off):
  /// R = (sigma_a/g)^2 + (k e / g)^2 with e = max(0, | |f| - g | - 3 sigma_a) [m/s^2].
  double accel_inflation = 0;

  /// The IMU's noise values (what a calibrated model of the sensor would say), the gravity g,
  /// and the default tuning; an accel_noise below 1e-3 m/s^2 (e.g. a noise-free simulation) is
  /// raised to 1e-3 m/s^2 so that the filter stays well posed.
  static PitchKalmanParams FromImu(const ImuParams& imu, double g);
};

/// Checks: noise values finite and >= 0, accel_noise and g > 0, initial bias finite, its std > 0,
/// accel_inflation >= 0. Fields named "kalman.<field>".
std::vector<ParamError> Validate(const PitchKalmanParams& k);

/// Kalman filter on [gamma, b] (b the body-y gyro bias). Discrete model between readings k-1, k
/// (dt = t_k - t_{k-1}), matching the Imu noise model exactly:
///   gamma_k = gamma_{k-1} + (omega_y,k - b_k - n_k) dt,  b_k = b_{k-1} + w_k,
///   n_k ~ N(0, sigma_g^2) per sample, w_k ~ N(0, sigma_d^2 dt);
/// the estimate predicts with b_{k-1}, so F = [[1, -dt], [0, 1]] and
///   Q = [[sigma_g^2 dt^2 + sigma_d^2 dt^3, -sigma_d^2 dt^2], [-sigma_d^2 dt^2, sigma_d^2 dt]].
/// Measurement z = atan2(-f_bx, f_bz) = gamma + v, H = [1, 0], var(v) = (sigma_a/g)^2 to first
/// order at any tilt, plus the optional inflation of PitchKalmanParams::accel_inflation.
/// Output: gamma, gamma_dot = omega_y - b, b.
class PitchKalmanFilter {
 public:
  /// Throws std::invalid_argument naming the field on bad params.
  explicit PitchKalmanFilter(const PitchKalmanParams& params);
  const PitchEstimate& Update(const ImuReading& r);
  const PitchEstimate& estimate() const { return est_; }
  /// Error covariance of [gamma, b] [rad^2, rad^2/s, rad^2/s^2].
  const Eigen::Matrix2d& covariance() const { return P_; }
  bool initialized() const { return initialized_; }
  const PitchKalmanParams& params() const { return params_; }
  /// The next reading initialises again: the pitch from gamma0 [rad] when given (a known start),
  /// else from the accelerometer.
  void Reset(std::optional<double> gamma0 = std::nullopt) {
    initialized_ = false;
    gamma0_ = gamma0;
  }

 private:
  PitchKalmanParams params_;
  PitchEstimate est_;
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Zero();
  bool initialized_ = false;
  std::optional<double> gamma0_;
  double t_prev_ = 0;
};

/// Which pitch filter the state estimator uses.
enum class PitchFilterKind { kComplementary, kKalman };

/// Where the estimator's heading rate comes from.
enum class HeadingRateSource {
  /// r (phi2' - phi1') / (2 l) from the encoder rates: no bias, no drift, exact under rolling
  /// without slip; its noise is the quantisation r q / (l T_window).
  kEncoders,
  /// The gyro, cos(gamma) omega_z - sin(gamma) omega_x (exact for omega = theta' Z1 + gamma' Y1
  /// and defined at any pitch); carries the x/z gyro biases, which are not estimated.
  kGyro,
};

/// Settings of StateEstimator.
struct StateEstimatorParams {
  PitchFilterKind pitch_filter = PitchFilterKind::kKalman;
  double time_constant = 0.5;  ///< complementary filter tau [s]
  /// Kalman filter model and tuning; none: PitchKalmanParams::FromImu(imu, robot.g).
  std::optional<PitchKalmanParams> kalman;
  HeadingRateSource heading_rate = HeadingRateSource::kEncoders;
  /// Number of encoder periods M the wheel rates are differenced over (>= 1): a moving average of
  /// the per-period rates, resolution q / (M T), delay M T / 2.
  int rate_window = 1;
};

/// What a closed loop asks of a state estimator (sim::SimulateClosedLoop): the sensor readings
/// in time order, and the controller's state estimate at each tick. StateEstimator is the
/// built-in one; a library user can supply their own.
class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual void OnImu(const ImuReading& r) = 0;
  virtual void OnEncoders(const EncoderReading& r) = 0;
  /// The estimate of the full state now (after the readings so far).
  virtual State Estimate() const = 0;
};

/// Full-state estimate for a controller, from the IMU and the encoders (docs §7):
///   gamma, gamma' from the pitch filter;
///   phi_i = angle_i + gamma (the encoders see phi_i - gamma);
///   phi_i' = Delta angle_i / Delta t over the last rate_window encoder periods + gamma';
///   u = r (phi1' + phi2') / 2;  theta' from HeadingRateSource;
///   pose by dead reckoning at each encoder reading: Delta s = r (Delta phi1 + Delta phi2) / 2
///   (Delta phi_i = Delta angle_i + Delta gamma_hat), Delta theta = r (Delta angle2 - Delta
///   angle1) / (2 l) (encoders) or theta' Delta t (gyro), and the exact arc
///   Delta (x, y) = Delta s sinc(Delta theta / 2) (cos, sin)(theta + Delta theta / 2).
/// Until the first readings the values come from Reset's x0 (zero by default).
class StateEstimator final : public Estimator {
 public:
  /// Throws std::invalid_argument naming the field on bad parameters.
  StateEstimator(const Params& robot, const ImuParams& imu, const EncoderParams& encoders,
                 const StateEstimatorParams& params = {});

  /// Starts again from the known state x0: pose, wheel angles and speeds until measured; the
  /// pitch filter re-initialises from the next IMU reading.
  void Reset(const State& x0);
  void OnImu(const ImuReading& r) override;
  void OnEncoders(const EncoderReading& r) override;
  State Estimate() const override;
  /// The pitch part (gamma, gamma', the pitch filter's gyro bias).
  PitchEstimate Pitch() const;

 private:
  Params robot_;
  StateEstimatorParams params_;
  std::variant<ComplementaryFilter, PitchKalmanFilter> filter_;
  State x0_;
  double x_ = 0, y_ = 0, theta_ = 0;      // dead-reckoned pose at the last encoder reading
  std::deque<EncoderReading> window_;     // the last rate_window + 1 encoder readings
  double gamma_at_encoders_ = 0;          // pitch estimate at the last encoder reading
  double rel_rate1_ = 0, rel_rate2_ = 0;  // phi_i' - gamma' [rad/s]
  std::optional<ImuReading> last_imu_;
};

}  // namespace twip::estimation
