// The estimators (complementary and Kalman pitch filters, the state estimator) against their
// discrete transfer functions, statistical consistency and quantisation bounds along prescribed
// motions; and the errors of bad sensor and estimator parameters.
#include "twip/estimation/estimators.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>

#include "support/expect.hpp"
#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "support/sensors.hpp"
#include "twip/common/random.hpp"
#include "twip/estimation/sensors.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::estimation {
namespace {

using namespace twip::test;
using Eigen::Vector3d;
using std::numbers::pi;

// ---- complementary filter ----

ImuReading StaticReading(double t, double gamma, double gyro_y, double g = 9.81) {
  ImuReading r;
  r.t = t;
  r.gyro = Vector3d(0, gyro_y, 0);
  r.accel = Vector3d(-g * std::sin(gamma), 0, g * std::cos(gamma));
  return r;
}

// Fixed point of gamma = alpha (gamma + b dt) + (1 - alpha) gamma_true with alpha = tau/(tau+dt):
// gamma - gamma_true = b dt alpha/(1 - alpha) = b tau, exactly, for any dt.
TEST(ComplementaryFilter, ConstantTiltWithGyroBiasSettlesAtBiasTimesTau) {
  const double gamma = 0.1, b = 0.02, tau = 0.5;
  for (double dt : {0.001, 0.005, 0.02}) {
    ComplementaryFilter f(tau);
    const int n = static_cast<int>(40 * tau / dt);  // alpha^n = e^-40 of the initial error
    for (int k = 0; k <= n; ++k) f.Update(StaticReading(k * dt, gamma, b));
    EXPECT_NEAR(f.estimate().gamma - gamma, b * tau, 1e-12) << dt;
    EXPECT_DOUBLE_EQ(f.estimate().gamma_dot, b);  // the plain filter passes the raw rate
  }
  // With the bias known the error vanishes.
  ComplementaryFilter f(tau, b);
  for (int k = 0; k <= 5000; ++k) f.Update(StaticReading(k * 0.005, gamma, b));
  EXPECT_NEAR(f.estimate().gamma, gamma, 1e-12);
  EXPECT_NEAR(f.estimate().gamma_dot, 0, 1e-15);
}

TEST(ComplementaryFilter, InitialisesFromTheFirstAccelerometerAngle) {
  ComplementaryFilter f(0.5);
  EXPECT_FALSE(f.initialized());
  f.Update(StaticReading(3.0, -0.3, 0.7));
  EXPECT_TRUE(f.initialized());
  EXPECT_NEAR(f.estimate().gamma, -0.3, 1e-15);
  EXPECT_EQ(f.estimate().gamma_dot, 0.7);
}

// The discrete filter is linear: gamma_k = alpha gamma_{k-1} + alpha dt omega_k + (1-alpha) z_k.
// Its steady-state response to sinusoids is exact: gyro omega_k = A sin(w t_k) (accel at 0) gives
// Im(A H_g e^{j w t_k}) with H_g = alpha dt / (1 - alpha e^{-j w dt}) (the high-passed integral);
// accel angle A sin(w t_k) (gyro 0) gives H_a = (1 - alpha) / (1 - alpha e^{-j w dt}) (low pass).
TEST(ComplementaryFilter, SinusoidalResponseMatchesTheDiscreteTransferFunction) {
  const double tau = 0.3, dt = 0.005, A = 0.05, w = 2 * pi * 1.5;
  const double alpha = tau / (tau + dt);
  const std::complex<double> den = 1.0 - alpha * std::exp(std::complex<double>(0, -w * dt));
  const std::complex<double> Hg = alpha * dt / den, Ha = (1 - alpha) / den;
  ComplementaryFilter fg(tau), fa(tau);
  double worst = 0;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    fg.Update(StaticReading(t, 0, A * std::sin(w * t)));
    fa.Update(StaticReading(t, A * std::sin(w * t), 0));
    if (t < 10) continue;  // alpha^(10/dt) = 1e-29 of the transient left
    const std::complex<double> e = A * std::exp(std::complex<double>(0, w * t));
    worst = std::max(worst, std::abs(fg.estimate().gamma - (Hg * e).imag()));
    worst = std::max(worst, std::abs(fa.estimate().gamma - (Ha * e).imag()));
  }
  EXPECT_LT(worst, 1e-12);
  // The two paths are complementary: for consistent signals they sum to (nearly) the true angle.
  EXPECT_NEAR(std::abs(Ha + Hg * std::complex<double>(0, w)), 1, 0.02);
}

// ---- Kalman filter ----

// Stationary tilted robot, constant gyro bias, white noise: after 30 s the bias is learned.
TEST(PitchKalmanFilter, EstimatesAConstantGyroBias) {
  const Params& p = Table5();
  ImuParams ip;
  ip.gyro_noise = 0.005;
  ip.gyro_bias = Vector3d(0.003, 0.02, -0.01);
  ip.accel_noise = 0.05;
  Imu imu(ip, 77);
  PitchKalmanParams kp = PitchKalmanParams::FromImu(ip, p.g);
  kp.gyro_bias_drift = 1e-4;  // tuning: let the bias move a little
  PitchKalmanFilter f(kp);
  const State x = MakeState(0.07, 0, 0, 0);
  for (int k = 0; k <= 6000; ++k) f.Update(imu.Sample(k * 0.005, p, x, kNoAccel));
  const double sd_b = std::sqrt(f.covariance()(1, 1));
  RecordProperty("gyro_bias", Sci(f.estimate().gyro_bias));  // true 0.02 rad/s
  RecordProperty("gyro_bias_std", Sci(sd_b));
  RecordProperty("gamma_error", Sci(f.estimate().gamma - 0.07));
  RecordProperty("gamma_std", Sci(std::sqrt(f.covariance()(0, 0))));
  EXPECT_NEAR(f.estimate().gyro_bias, 0.02, 1e-3);
  EXPECT_NEAR(f.estimate().gyro_bias, 0.02, 4 * sd_b);
  EXPECT_NEAR(f.estimate().gamma, 0.07, 4 * std::sqrt(f.covariance()(0, 0)));
}

// With the filter's model equal to the sensor's (true initial bias drawn from the filter's
// prior), the error e = [gamma - gamma_hat, b - b_hat] at any step is N(0, P), so over M seeds
// sum e^T P^-1 e ~ chi^2(2M): mean 2M, std 2 sqrt(M); the bound is 4 std (M = 400: [1840, 2160]).
// Each component alone: sum e_i^2 / P_ii ~ chi^2(M).
TEST(PitchKalmanFilter, ErrorIsConsistentWithItsCovariance) {
  const Params& p = Table5();
  const int M = 400;
  ImuParams ip;
  ip.gyro_noise = 0.005;
  ip.gyro_bias_drift = 0.002;
  ip.accel_noise = 0.05;
  PitchKalmanParams kp = PitchKalmanParams::FromImu(ip, p.g);
  kp.initial_bias_std = 0.02;
  std::mt19937_64 gen(555);
  common::SequentialStream prior(556);
  const State x = MakeState(-0.12, 0, 0, 0);
  double nees = 0, ng = 0, nb = 0;
  for (int s = 0; s < M; ++s) {
    ImuParams seeded = ip;
    seeded.gyro_bias = Vector3d(0, kp.initial_bias_std * prior.Normal(), 0);
    Imu imu(seeded, gen());
    PitchKalmanFilter f(kp);
    for (int k = 0; k <= 2000; ++k) f.Update(imu.Sample(k * 0.005, p, x, kNoAccel));
    const Eigen::Vector2d e(x.gamma() - f.estimate().gamma,
                            imu.gyro_bias().y() - f.estimate().gyro_bias);
    nees += e.dot(f.covariance().inverse() * e);
    ng += e[0] * e[0] / f.covariance()(0, 0);
    nb += e[1] * e[1] / f.covariance()(1, 1);
  }
  RecordProperty("anees", Sci(nees / M));                 // expected 2
  RecordProperty("normalised_gamma_error", Sci(ng / M));  // expected 1
  RecordProperty("normalised_bias_error", Sci(nb / M));   // expected 1
  EXPECT_NEAR(nees, 2 * M, 4 * 2 * std::sqrt(M));
  EXPECT_NEAR(ng, M, 4 * std::sqrt(2.0 * M));
  EXPECT_NEAR(nb, M, 4 * std::sqrt(2.0 * M));
}

TEST(PitchKalmanFilter, InflatesTheMeasurementVarianceWhenAccelerating) {
  PitchKalmanParams kp;
  kp.accel_noise = 0.05;
  kp.accel_inflation = 1;
  PitchKalmanFilter calm(kp), shaken(kp);
  ImuReading r = StaticReading(0, 0.1, 0);
  calm.Update(r);
  r.accel *= 1.2;  // |f| = 1.2 g: e = 0.2 g - 3 sigma_a
  shaken.Update(r);
  const double sa = kp.accel_noise / kp.g, e = 0.2 * kp.g - 3 * kp.accel_noise;
  EXPECT_NEAR(calm.covariance()(0, 0), sa * sa, 1e-18);
  EXPECT_NEAR(shaken.covariance()(0, 0), sa * sa + std::pow(e / kp.g, 2), 1e-15);
}

// ---- state estimator ----

// A prescribed true motion: constant speed u and turn rate theta', pitch gamma(t) (no dynamics:
// the sensors only need the state and its accelerations).
struct Trajectory {
  double u = 0.5, td = 0.4;
  double x0 = 1, y0 = -2, theta0 = 0.3, phi10 = 0.1, phi20 = -0.2;
  double pitch_amp = 0, pitch_w = 0;  // gamma = pitch_amp sin(pitch_w t)
  State At(const Params& p, double t) const {
    State x;
    x.u() = u;
    x.theta_dot() = td;
    x.theta() = theta0 + td * t;
    const double R = u / td;
    x.x() = x0 + R * (std::sin(x.theta()) - std::sin(theta0));
    x.y() = y0 - R * (std::cos(x.theta()) - std::cos(theta0));
    x.gamma() = pitch_amp * std::sin(pitch_w * t);
    x.gamma_dot() = pitch_amp * pitch_w * std::cos(pitch_w * t);
    const WheelRatesT<double> w = CalcWheelRates(p, x);
    x.phi1() = phi10 + w.phi1_dot * t;
    x.phi2() = phi20 + w.phi2_dot * t;
    return x;
  }
  AccelerationsT<double> Accel(double t) const {
    return {0, 0, -pitch_amp * pitch_w * pitch_w * std::sin(pitch_w * t)};
  }
};

struct EstimatorErrors {
  double u = 0, td = 0, theta = 0, pos = 0, phi = 0, gamma = 0;
};

// Records the worst errors of a run in the test's XML report, their names prefixed.
void RecordErrors(const std::string& prefix, const EstimatorErrors& e) {
  const auto record = [&](const char* name, double v) {
    ::testing::Test::RecordProperty(prefix + "_" + name, Sci(v));
  };
  record("u", e.u);              // [m/s]
  record("theta_dot", e.td);     // [rad/s]
  record("theta", e.theta);      // [rad]
  record("position", e.pos);     // [m]
  record("wheel_angle", e.phi);  // [rad]
  record("gamma", e.gamma);      // [rad]
}

// Runs IMU and encoders at 200 Hz for t_end along `traj` and returns the worst errors of the
// estimate, taken after the rate window has filled.
EstimatorErrors RunEstimator(const Trajectory& traj, const StateEstimatorParams& sp,
                             const ImuParams& ip, double t_end) {
  const Params& p = Table5();
  const EncoderParams ep{};
  Imu imu(ip, 11);
  const Encoders enc(ep);
  StateEstimator est(p, ip, ep, sp);
  est.Reset(traj.At(p, 0));
  EstimatorErrors e;
  const double T = enc.period();
  const int n = static_cast<int>(std::lround(t_end / T));
  for (int k = 0; k <= n; ++k) {
    const double t = k * T;
    const State x = traj.At(p, t);
    est.OnImu(imu.Sample(t, p, x, traj.Accel(t)));
    est.OnEncoders(enc.Sample(t, x));
    if (k < sp.rate_window) continue;
    const State xe = est.Estimate();
    e.u = std::max(e.u, std::abs(xe.u() - x.u()));
    e.td = std::max(e.td, std::abs(xe.theta_dot() - x.theta_dot()));
    e.theta = std::max(e.theta, std::abs(xe.theta() - x.theta()));
    e.pos = std::max(e.pos, std::hypot(xe.x() - x.x(), xe.y() - x.y()));
    e.phi = std::max({e.phi, std::abs(xe.phi1() - x.phi1()), std::abs(xe.phi2() - x.phi2())});
    e.gamma = std::max(e.gamma, std::abs(xe.gamma() - x.gamma()));
  }
  return e;
}

// Noise off, upright steady turn, 10 s (s = 5 m, 4 rad of heading). With q = 2 pi/N, window M,
// period T, every quantisation error e in [0, q):
//   wheel-rate error < q/(M T), so |u error| < r q/(M T), |theta' error| < r q/(l M T);
//   theta (encoders) = theta0 + r (Q2 - Q1 differences)/(2 l): |error| < r q / l, not growing;
//   position: the distance increments telescope to r q (2 + |Delta theta|) (summation by parts)
//   plus the heading error times the distance, s r q / l;  phi_i = Q_i + gamma: error < q.
TEST(StateEstimator, ReproducesASteadyTurnToQuantisationBounds) {
  const Params& p = Table5();
  const Trajectory traj;
  const double q = 2 * pi / 2048, T = 1.0 / 200, r = p.r_w, l = p.l;
  const double dist = traj.u * 10, turn = traj.td * 10;
  for (int M : {1, 10}) {
    for (HeadingRateSource src : {HeadingRateSource::kEncoders, HeadingRateSource::kGyro}) {
      StateEstimatorParams sp;
      sp.pitch_filter = PitchFilterKind::kComplementary;
      sp.heading_rate = src;
      sp.rate_window = M;
      const EstimatorErrors e = RunEstimator(traj, sp, NoiseFree(), 10);
      const bool enc = src == HeadingRateSource::kEncoders;
      RecordErrors(std::string(enc ? "encoders" : "gyro") + "_M" + std::to_string(M), e);
      EXPECT_LT(e.u, r * q / (M * T)) << M;
      EXPECT_LT(e.phi, q);
      EXPECT_LT(e.gamma, 1e-15);  // upright, no noise: both paths of the filter are exact
      if (enc) {
        EXPECT_LT(e.td, r * q / (l * M * T)) << M;
        EXPECT_LT(e.theta, r * q / l);
        EXPECT_LT(e.pos, r * q * (2 + turn + dist / l));
      } else {
        EXPECT_LT(e.td, 1e-14);     // cos(0) omega_z = theta' exactly
        EXPECT_LT(e.theta, 1e-12);  // theta' dt summed: round-off only
        EXPECT_LT(e.pos, r * q * (2 + turn));
      }
    }
  }
}

// Pitching at 0.05 rad, 1 Hz, while turning, noise off, complementary filter, IMU on the axle.
// The filter's own error is that of the rectangle-rule gyro integration, local error
// A w^2 dt^2 / 2 filtered by alpha / (1 - alpha z^-1): amplitude 7.5e-4 rad in steady state
// (about 1e-3 with the start-up transient), bounded here by 2e-3; then |phi error| < q + |gamma
// error|, and the rate differencing lags gamma': |u error| < r (q/(M T) + max|gamma''| M T / 2)
// with gamma' itself exact (gyro).
TEST(StateEstimator, WheelAnglesAndSpeedFollowAPitchingChassis) {
  const Params& p = Table5();
  Trajectory traj;
  traj.pitch_amp = 0.05;
  traj.pitch_w = 2 * pi;
  const double q = 2 * pi / 2048, T = 1.0 / 200, r = p.r_w;
  const double gdd = traj.pitch_amp * traj.pitch_w * traj.pitch_w;
  for (int M : {1, 4}) {
    StateEstimatorParams sp;
    sp.pitch_filter = PitchFilterKind::kComplementary;
    sp.time_constant = 0.5;
    sp.rate_window = M;
    ImuParams ip = NoiseFree();
    ip.height = 0;  // on the axle: no lever-arm acceleration in the accelerometer angle
    const EstimatorErrors e = RunEstimator(traj, sp, ip, 5);
    RecordErrors("M" + std::to_string(M), e);
    EXPECT_LT(e.gamma, 2e-3);
    EXPECT_LT(e.phi, q + e.gamma);
    EXPECT_LT(e.u, r * (q / (M * T) + gdd * M * T / 2));
  }
}

// With noise and the Kalman filter (sensor model known to the filter): pitch within a few of
// its noise-limited std, speed within quantisation plus r |gamma' error|.
TEST(StateEstimator, KalmanWithNoiseTracksPitchAndSpeed) {
  const Params& p = Table5();
  Trajectory traj;
  traj.pitch_amp = 0.02;
  traj.pitch_w = 2 * pi * 0.5;
  ImuParams ip = Noisy();
  StateEstimatorParams sp;
  sp.pitch_filter = PitchFilterKind::kKalman;
  sp.rate_window = 10;
  const EstimatorErrors e = RunEstimator(traj, sp, ip, 20);
  RecordErrors("kalman", e);
  EXPECT_LT(e.gamma, 0.01);
  EXPECT_LT(e.u, p.r_w * (2 * pi / 2048 / (10 * 0.005)) + p.r_w * 0.06);
}

TEST(StateEstimator, BeforeAnyReadingReturnsTheResetState) {
  const Params& p = Table5();
  StateEstimator est(p, NoiseFree(), EncoderParams{});
  const State x0 = Trajectory{}.At(p, 0);
  est.Reset(x0);
  const State xe = est.Estimate();
  EXPECT_NEAR((xe - x0).norm(), 0, 1e-15);
}

TEST(StateEstimator, RejectsReadingsOutOfOrder) {
  StateEstimator est(Table5(), ImuParams{}, EncoderParams{});
  est.OnEncoders(EncoderReading{.t = 1.0});
  ExpectThrowWith([&] { est.OnEncoders(EncoderReading{.t = 0.5}); }, "out of order");
  est.OnImu(StaticReading(1.0, 0, 0));
  ExpectThrowWith([&] { est.OnImu(StaticReading(0.9, 0, 0)); }, "out of order");
}

// ---- bad parameters ----

TEST(SensorParams, BadValuesThrowNamingTheField) {
  ImuParams ip;
  ip.rate = 0;
  ExpectThrowWith([&] { Imu(ip, 1); }, "imu_rate must be > 0");
  ip = ImuParams{};
  ip.gyro_noise = -1;
  ExpectThrowWith([&] { Imu(ip, 1); }, "gyro_noise must be >= 0");
  ip = ImuParams{};
  ip.accel_noise = std::nan("");
  ExpectThrowWith([&] { Imu(ip, 1); }, "accel_noise");
  ip = ImuParams{};
  ip.gyro_bias_drift = -0.1;
  ExpectThrowWith([&] { Imu(ip, 1); }, "gyro_bias_drift");
  ip = ImuParams{};
  ip.gyro_bias.y() = INFINITY;
  ExpectThrowWith([&] { Imu(ip, 1); }, "gyro_bias must be a finite number");
  ip = ImuParams{};
  ip.rate = -5;
  ip.accel_noise = -1;
  ASSERT_EQ(Validate(ip).size(), 2u);  // every violation is reported
  EXPECT_EQ(Validate(ip)[0].field, "imu_rate");
  EXPECT_EQ(Validate(ip)[1].field, "accel_noise");

  ExpectThrowWith([] { Encoders(EncoderParams{.rate = 200, .counts_per_rev = 0}); },
                  "encoder_counts must be a positive integer");
  ExpectThrowWith([] { Encoders(EncoderParams{.rate = -1, .counts_per_rev = 10}); },
                  "encoder_rate must be > 0");

  ExpectThrowWith([] { ComplementaryFilter(0); }, "complementary.time_constant");
  PitchKalmanParams kp;
  kp.accel_noise = 0;
  ExpectThrowWith([&] { PitchKalmanFilter{kp}; }, "kalman.accel_noise must be finite and > 0");
  kp = PitchKalmanParams{};
  kp.initial_bias_std = -1;
  ExpectThrowWith([&] { PitchKalmanFilter{kp}; }, "kalman.initial_bias_std");

  StateEstimatorParams sp;
  sp.rate_window = 0;
  ExpectThrowWith([&] { StateEstimator(Table5(), ImuParams{}, EncoderParams{}, sp); },
                  "estimator.rate_window must be a positive integer");
  sp = StateEstimatorParams{};
  sp.pitch_filter = PitchFilterKind::kComplementary;
  sp.time_constant = -1;
  ExpectThrowWith([&] { StateEstimator(Table5(), ImuParams{}, EncoderParams{}, sp); },
                  "complementary.time_constant");
  ExpectThrowWith([&] { StateEstimator(Table5(), ip, EncoderParams{}); }, "imu_rate");
}

}  // namespace
}  // namespace twip::estimation
