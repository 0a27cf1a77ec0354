// Sensors and estimators against closed forms, finite differences of the inertial motion and
// statistical bounds (each bound is stated with its confidence next to the check).
#include "twip/estimation/sensors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_states.hpp"
#include "twip/estimation/estimators.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::estimation {
namespace {

using Eigen::Vector3d;
using std::numbers::pi;

constexpr AccelerationsT<double> kNoAccel{0, 0, 0};

// Expects that `f` throws std::invalid_argument whose message contains `text`.
template <class F>
void ExpectThrowsWith(F f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << text << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

// ---- noise-free physics: closed forms ----

TEST(ImuPhysics, AtRestTiltedReadsGravityInBodyFrame) {
  const Params& p = Table5();
  for (double gamma : {0.0, 0.3, -1.2, 2.5}) {
    const State x = MakeState(gamma, 0, 0, 0);
    const Vector3d f = CalcImuSpecificForce(p, x, kNoAccel, 0.17);
    EXPECT_NEAR(f.x(), -p.g * std::sin(gamma), 1e-14);
    EXPECT_NEAR(f.y(), 0, 1e-14);
    EXPECT_NEAR(f.z(), p.g * std::cos(gamma), 1e-14);
    EXPECT_NEAR(AccelerometerPitch(f), gamma, 1e-15);
    EXPECT_EQ(CalcImuAngularRate(x), Vector3d::Zero());
  }
}

// Steady turn at constant tilt: the axle midpoint circles with radius R = u/theta' about the
// centre at +R on Y1; the IMU point is at (d s, -R) from it horizontally (frame 1), so its
// centripetal acceleration is -theta'^2 (d s, -R) = (-theta'^2 d s, theta' u).
TEST(ImuPhysics, SteadyTurnHasCentripetalAcceleration) {
  const Params& p = Table5();
  const double u = 0.8, td = 0.5, d = 0.15;
  for (double gamma : {0.0, 0.1, -0.4}) {
    const double s = std::sin(gamma), c = std::cos(gamma);
    const State x = MakeState(gamma, u, td, 0);
    const Vector3d f1(-td * td * d * s, td * u, p.g);  // frame 1, with gravity
    const Vector3d f = CalcImuSpecificForce(p, x, kNoAccel, d);
    EXPECT_NEAR(f.x(), c * f1.x() - s * f1.z(), 1e-14);
    EXPECT_NEAR(f.y(), td * u, 1e-14);
    EXPECT_NEAR(f.z(), s * f1.x() + c * f1.z(), 1e-14);
    const Vector3d w = CalcImuAngularRate(x);
    EXPECT_NEAR(w.x(), -s * td, 1e-15);
    EXPECT_NEAR(w.y(), 0, 1e-15);
    EXPECT_NEAR(w.z(), c * td, 1e-15);
  }
}

// Classic RK4 of the free dynamics under constant torques, n substeps of h/n (h may be < 0).
State Integrate(const Params& p, State x, const Input& in, double h, int n) {
  const double k = h / n;
  for (int i = 0; i < n; ++i) {
    const State k1 = CalcTimeDerivatives(p, Variant::kModified, x, in);
    const State k2 = CalcTimeDerivatives(p, Variant::kModified, State(x + k / 2 * k1), in);
    const State k3 = CalcTimeDerivatives(p, Variant::kModified, State(x + k / 2 * k2), in);
    const State k4 = CalcTimeDerivatives(p, Variant::kModified, State(x + k * k3), in);
    x = x + k / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

// Body axes (columns x_b, y_b, z_b) in the inertial frame.
Eigen::Matrix3d BodyToInertial(const State& x) {
  const double s = std::sin(x.gamma()), c = std::cos(x.gamma());
  const double st = std::sin(x.theta()), ct = std::cos(x.theta());
  Eigen::Matrix3d R;
  R.col(0) << c * ct, c * st, -s;
  R.col(1) << -st, ct, 0;
  R.col(2) << s * ct, s * st, c;
  return R;
}

// The IMU point's inertial position (axle height omitted: a constant).
Vector3d PointPosition(const State& x, double d) {
  const double s = std::sin(x.gamma()), c = std::cos(x.gamma());
  return {x.x() + d * s * std::cos(x.theta()), x.y() + d * s * std::sin(x.theta()), d * c};
}

// Independent check of both formulas: along a trajectory integrated (RK4, 20 substeps) from random
// states under random torques, the second central difference of the point's inertial position
// plus gravity, rotated into the body, is the specific force; R^T (R(+h) - R(-h)) / (2h) is the
// skew matrix of the body rate. Truncation errors h^2/12 P'''' and h^2/6 R''' (seen to scale as
// h^2: 8.6e-5 m/s^2 and 3.2e-5 rad/s at h = 1e-3 s) are ~5e-6 m/s^2 at h = 2.5e-4 s and ~3e-7
// rad/s at h = 1e-4 s; round-off eps |P| / h^2 ~ 4e-10 m/s^2.
TEST(ImuPhysics, MatchesFiniteDifferencesOfInertialMotion) {
  const Params& p = Table5();
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const double ha = 2.5e-4, hw = 1e-4, d = 0.12;
  double worst_f = 0, worst_w = 0;
  for (int trial = 0; trial < 50; ++trial) {
    State x = MakeState(0.8 * U(gen), 1.5 * U(gen), 2 * U(gen), 3 * U(gen), pi * U(gen));
    const Input in{2 * U(gen), 2 * U(gen)};
    const State xp = Integrate(p, x, in, ha, 20);
    const State xm = Integrate(p, x, in, -ha, 20);
    const Vector3d acc =
        (PointPosition(xp, d) - 2 * PointPosition(x, d) + PointPosition(xm, d)) / (ha * ha);
    const Eigen::Matrix3d R = BodyToInertial(x);
    const Vector3d f_fd = R.transpose() * (acc + Vector3d(0, 0, p.g));
    const Vector3d f =
        CalcImuSpecificForce(p, x, CalcAccelerations(p, Variant::kModified, x, in), d);
    const Eigen::Matrix3d W = R.transpose() *
                              (BodyToInertial(Integrate(p, x, in, hw, 20)) -
                               BodyToInertial(Integrate(p, x, in, -hw, 20))) /
                              (2 * hw);
    const Vector3d w_fd(W(2, 1), W(0, 2), W(1, 0));
    worst_f = std::max(worst_f, (f - f_fd).cwiseAbs().maxCoeff());
    worst_w = std::max(worst_w, (CalcImuAngularRate(x) - w_fd).cwiseAbs().maxCoeff());
  }
  std::printf("finite differences: |f error| <= %.3g m/s^2, |omega error| <= %.3g rad/s\n", worst_f,
              worst_w);
  EXPECT_LT(worst_f, 2e-5);  // [m/s^2]
  EXPECT_LT(worst_w, 1e-6);  // [rad/s]
}

// ---- random numbers ----

TEST(GaussianSource, UniformIsA53BitGridOnTheHalfOpenUnitInterval) {
  GaussianSource g(1);
  std::mt19937_64 ref(1);
  for (int i = 0; i < 1000; ++i) {
    const double u = g.Uniform();
    EXPECT_EQ(u, static_cast<double>(ref() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0);
    EXPECT_LT(u, 1);
  }
}

// Moments of 1e6 deviates: the mean has std 1/sqrt(n) = 1e-3, the variance sqrt(2/n) = 1.4e-3,
// the 4th moment (kurtosis 3) sqrt(96/n) = 9.8e-3; bounds at 4 sigma.
TEST(GaussianSource, NormalHasStandardMoments) {
  GaussianSource g(2024);
  const int n = 1000000;
  double m1 = 0, m2 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = g.Normal();
    m1 += z;
    m2 += z * z;
    m4 += z * z * z * z;
  }
  EXPECT_NEAR(m1 / n, 0, 4e-3);
  EXPECT_NEAR(m2 / n, 1, 4 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m4 / n, 3, 4 * std::sqrt(96.0 / n));
}

// ---- IMU noise ----

ImuParams NoiseFree() {
  ImuParams p;
  p.height = 0.1;
  return p;
}

// White noise only: over n = 1e5 samples the sample mean has std sigma/sqrt(n) and the sample std
// has std sigma/sqrt(2(n-1)); both within 4 of their standard errors.
TEST(Imu, WhiteNoiseHasTheSetMeanAndStd) {
  const Params& p = Table5();
  ImuParams ip = NoiseFree();
  ip.gyro_noise = 0.01;
  ip.accel_noise = 0.05;
  Imu imu(ip, 99);
  const State x = MakeState(0.2, 0, 0, 0);
  const Vector3d f_true = CalcImuSpecificForce(p, x, kNoAccel, ip.height);
  const int n = 100000;
  Vector3d sg = Vector3d::Zero(), sg2 = Vector3d::Zero(), sa = Vector3d::Zero(),
           sa2 = Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ImuReading r = imu.Sample(k * imu.period(), p, x, kNoAccel);
    const Vector3d ea = r.accel - f_true;
    sg += r.gyro;
    sg2 += r.gyro.cwiseAbs2();
    sa += ea;
    sa2 += ea.cwiseAbs2();
  }
  for (int i = 0; i < 3; ++i) {
    const double mg = sg[i] / n, ma = sa[i] / n;
    const double std_g = std::sqrt((sg2[i] - n * mg * mg) / (n - 1));
    const double std_a = std::sqrt((sa2[i] - n * ma * ma) / (n - 1));
    EXPECT_NEAR(mg, 0, 4 * ip.gyro_noise / std::sqrt(n)) << i;
    EXPECT_NEAR(std_g, ip.gyro_noise, 4 * ip.gyro_noise / std::sqrt(2.0 * (n - 1))) << i;
    EXPECT_NEAR(ma, 0, 4 * ip.accel_noise / std::sqrt(n)) << i;
    EXPECT_NEAR(std_a, ip.accel_noise, 4 * ip.accel_noise / std::sqrt(2.0 * (n - 1))) << i;
  }
}

TEST(Imu, ConstantBiasesAddToTheReadings) {
  const Params& p = Table5();
  ImuParams ip = NoiseFree();
  ip.gyro_bias = Vector3d(0.01, -0.02, 0.03);
  ip.accel_bias = Vector3d(-0.1, 0.2, 0.05);
  Imu imu(ip, 1);
  const State x = MakeState(0.1, 0.5, 0.3, -0.2);
  const AccelerationsT<double> a{0.4, -0.1, 1.5};
  const ImuReading r = imu.Sample(0.5, p, x, a);
  EXPECT_EQ(r.t, 0.5);
  EXPECT_NEAR((r.gyro - CalcImuAngularRate(x) - ip.gyro_bias).norm(), 0, 1e-15);
  EXPECT_NEAR((r.accel - CalcImuSpecificForce(p, x, a, ip.height) - ip.accel_bias).norm(), 0,
              1e-14);
}

// The bias random walk: var(b(t) - b(0)) = drift^2 t per axis, however the time is sampled.
// Over n = 3 axes x 2000 seeds the sample variance has relative std sqrt(2/n) = 1.8%; 4 sigma.
TEST(Imu, BiasRandomWalkVarianceGrowsAsDriftSquaredTimesTime) {
  const Params& p = Table5();
  ImuParams ip = NoiseFree();
  ip.gyro_bias_drift = 0.01;
  const State x = MakeState(0, 0, 0, 0);
  const int seeds = 2000;
  const int n = 3 * seeds;
  const double tol = 4 * std::sqrt(2.0 / n);
  double v1 = 0, v4 = 0, v4_one_step = 0;
  for (int s = 0; s < seeds; ++s) {
    Imu imu(ip, 1000 + s);
    for (int k = 0; k <= 800; ++k) {
      const ImuReading r = imu.Sample(k * 0.005, p, x, kNoAccel);
      if (k == 200) v1 += r.gyro.squaredNorm();
      if (k == 800) v4 += r.gyro.squaredNorm();
    }
    Imu coarse(ip, 5000 + s);
    coarse.Sample(0, p, x, kNoAccel);
    v4_one_step += coarse.Sample(4, p, x, kNoAccel).gyro.squaredNorm();
  }
  const double q = ip.gyro_bias_drift * ip.gyro_bias_drift;
  EXPECT_NEAR(v1 / n / (q * 1), 1, tol);
  EXPECT_NEAR(v4 / n / (q * 4), 1, tol);
  EXPECT_NEAR(v4_one_step / n / (q * 4), 1, tol);
  std::printf(
      "bias walk variance / (drift^2 t): t=1 %.4f, t=4 %.4f, t=4 one step %.4f (tol %.3f)\n",
      v1 / n / q, v4 / n / (4 * q), v4_one_step / n / (4 * q), tol);
}

ImuParams Noisy() {
  ImuParams ip;
  ip.gyro_noise = 0.01;
  ip.gyro_bias = Vector3d::Constant(0.01);
  ip.gyro_bias_drift = 0.001;
  ip.accel_noise = 0.05;
  return ip;
}

TEST(Imu, SameSeedGivesBitIdenticalReadingsAndAnotherSeedDoesNot) {
  const Params& p = Table5();
  Imu a(Noisy(), 42), b(Noisy(), 42), c(Noisy(), 43);
  const State x = MakeState(0.05, 0.2, 0.1, 0.3);
  int differing = 0;
  for (int k = 0; k < 1000; ++k) {
    const ImuReading ra = a.Sample(k * 0.005, p, x, kNoAccel);
    const ImuReading rb = b.Sample(k * 0.005, p, x, kNoAccel);
    const ImuReading rc = c.Sample(k * 0.005, p, x, kNoAccel);
    ASSERT_EQ(ra.gyro, rb.gyro) << k;  // bit-identical, not merely close
    ASSERT_EQ(ra.accel, rb.accel) << k;
    differing += (ra.gyro != rc.gyro) && (ra.accel != rc.accel);
  }
  EXPECT_EQ(differing, 1000);
}

// Pins the generator: any change of the bit source or of the normal method changes these values
// (recorded from this implementation; std::mt19937_64 is fully specified by the standard, and the
// polar method uses only IEEE arithmetic, sqrt and log).
TEST(GaussianSource, FirstDeviatesOfAFixedSeedArePinned) {
  GaussianSource g(12345);
  EXPECT_EQ(g.Normal(), -0x1.af67d7c87a9c6p+0);
  EXPECT_EQ(g.Normal(), -0x1.2dace9b522c84p+0);
  EXPECT_EQ(g.Normal(), 0x1.d537046ea937p+0);
  EXPECT_EQ(g.Normal(), 0x1.28003dfd77357p-1);
}

TEST(Imu, RejectsTimeGoingBackwards) {
  Imu imu(NoiseFree(), 1);
  imu.Sample(1.0, Table5(), State(), kNoAccel);
  imu.Sample(1.0, Table5(), State(), kNoAccel);  // equal times are fine
  ExpectThrowsWith([&] { imu.Sample(0.5, Table5(), State(), kNoAccel); }, "backwards");
}

// ---- encoders ----

TEST(Encoders, QuantisationErrorIsInTheHalfOpenCountInterval) {
  const Encoders enc(EncoderParams{});
  const double q = enc.resolution();
  EXPECT_DOUBLE_EQ(q, 2 * pi / 2048);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> U(-60, 60);
  for (int i = 0; i < 100000; ++i) {
    State x;
    x.gamma() = U(gen) / 50;
    x.phi1() = U(gen);
    x.phi2() = U(gen);
    const EncoderReading r = enc.Sample(0.1, x);
    const Eigen::Vector2d rel = CalcEncoderAngles(x);
    ASSERT_GE(rel[0] - r.angle1, 0);
    ASSERT_LT(rel[0] - r.angle1, q);
    ASSERT_GE(rel[1] - r.angle2, 0);
    ASSERT_LT(rel[1] - r.angle2, q);
    ASSERT_EQ(r.angle1, r.count1 * q);
  }
}

TEST(Encoders, ExactCountsAtKnownMultiples) {
  for (int N : {1, 7, 360, 2048, 100000}) {
    const double q = 2 * pi / N;
    for (long k = -3L * N; k <= 3L * N; k += std::max(1, N / 500)) {
      ASSERT_EQ(QuantizeEncoderAngle(static_cast<double>(k) * q, N), k) << N;
      ASSERT_EQ(QuantizeEncoderAngle((static_cast<double>(k) + 0.5) * q, N), k) << N;
      ASSERT_EQ(QuantizeEncoderAngle((static_cast<double>(k) + 0.999) * q, N), k) << N;
    }
  }
  // Through the sensor: the encoder sees phi_i - gamma (gamma = 0.25 exactly representable).
  const Encoders enc(EncoderParams{.rate = 100, .counts_per_rev = 1000});
  const double q = enc.resolution();
  State x;
  x.gamma() = 0.25;
  x.phi1() = 0.25 + 37.5 * q;
  x.phi2() = 0.25 - 12.5 * q;
  const EncoderReading r = enc.Sample(2.0, x);
  EXPECT_EQ(r.count1, 37);
  EXPECT_EQ(r.count2, -13);  // floor, not truncation towards zero
  EXPECT_EQ(r.t, 2.0);
}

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
  std::printf("Kalman bias after 30 s: %.6f (true 0.02), std %.2e; gamma error %.2e, std %.2e\n",
              f.estimate().gyro_bias, sd_b, f.estimate().gamma - 0.07,
              std::sqrt(f.covariance()(0, 0)));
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
  GaussianSource prior(556);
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
  std::printf(
      "Kalman consistency over %d seeds: ANEES %.3f (chi2 bound 2 +- %.3f), gamma %.3f, "
      "bias %.3f (1 +- %.3f)\n",
      M, nees / M, 8 / std::sqrt(M), ng / M, nb / M, 4 * std::sqrt(2.0 / M));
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
      std::printf(
          "M=%2d %s: |du| %.3g (bound %.3g), |dtheta'| %.3g (%.3g), |dtheta| %.3g, "
          "|dpos| %.3g, |dphi| %.3g\n",
          M, enc ? "encoders" : "gyro    ", e.u, r * q / (M * T), e.td,
          enc ? r * q / (l * M * T) : 0.0, e.theta, e.pos, e.phi);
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
    std::printf("pitching M=%d: |dgamma| %.3g, |dphi| %.3g, |du| %.3g (bound %.3g)\n", M, e.gamma,
                e.phi, e.u, r * (q / (M * T) + gdd * M * T / 2));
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
  std::printf("kalman + noise: |dgamma| %.3g, |du| %.3g, |dtheta'| %.3g, |dpos| %.3g\n", e.gamma,
              e.u, e.td, e.pos);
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

// ---- bad parameters ----

TEST(SensorParams, BadValuesThrowNamingTheField) {
  ImuParams ip;
  ip.rate = 0;
  ExpectThrowsWith([&] { Imu(ip, 1); }, "imu_rate must be > 0");
  ip = ImuParams{};
  ip.gyro_noise = -1;
  ExpectThrowsWith([&] { Imu(ip, 1); }, "gyro_noise must be >= 0");
  ip = ImuParams{};
  ip.accel_noise = std::nan("");
  ExpectThrowsWith([&] { Imu(ip, 1); }, "accel_noise");
  ip = ImuParams{};
  ip.gyro_bias_drift = -0.1;
  ExpectThrowsWith([&] { Imu(ip, 1); }, "gyro_bias_drift");
  ip = ImuParams{};
  ip.gyro_bias.y() = INFINITY;
  ExpectThrowsWith([&] { Imu(ip, 1); }, "gyro_bias must be a finite number");
  ip = ImuParams{};
  ip.rate = -5;
  ip.accel_noise = -1;
  ASSERT_EQ(Validate(ip).size(), 2u);  // every violation is reported
  EXPECT_EQ(Validate(ip)[0].field, "imu_rate");
  EXPECT_EQ(Validate(ip)[1].field, "accel_noise");

  ExpectThrowsWith([] { Encoders(EncoderParams{.rate = 200, .counts_per_rev = 0}); },
                   "encoder_counts must be a positive integer");
  ExpectThrowsWith([] { Encoders(EncoderParams{.rate = -1, .counts_per_rev = 10}); },
                   "encoder_rate must be > 0");

  ExpectThrowsWith([] { ComplementaryFilter(0); }, "complementary.time_constant");
  PitchKalmanParams kp;
  kp.accel_noise = 0;
  ExpectThrowsWith([&] { PitchKalmanFilter{kp}; }, "kalman.accel_noise must be finite and > 0");
  kp = PitchKalmanParams{};
  kp.initial_bias_std = -1;
  ExpectThrowsWith([&] { PitchKalmanFilter{kp}; }, "kalman.initial_bias_std");

  StateEstimatorParams sp;
  sp.rate_window = 0;
  ExpectThrowsWith([&] { StateEstimator(Table5(), ImuParams{}, EncoderParams{}, sp); },
                   "estimator.rate_window must be a positive integer");
  sp = StateEstimatorParams{};
  sp.pitch_filter = PitchFilterKind::kComplementary;
  sp.time_constant = -1;
  ExpectThrowsWith([&] { StateEstimator(Table5(), ImuParams{}, EncoderParams{}, sp); },
                   "complementary.time_constant");
  ExpectThrowsWith([&] { StateEstimator(Table5(), ip, EncoderParams{}); }, "imu_rate");
}

TEST(StateEstimator, RejectsReadingsOutOfOrder) {
  StateEstimator est(Table5(), ImuParams{}, EncoderParams{});
  est.OnEncoders(EncoderReading{.t = 1.0});
  ExpectThrowsWith([&] { est.OnEncoders(EncoderReading{.t = 0.5}); }, "out of order");
  est.OnImu(StaticReading(1.0, 0, 0));
  ExpectThrowsWith([&] { est.OnImu(StaticReading(0.9, 0, 0)); }, "out of order");
}

}  // namespace
}  // namespace twip::estimation
