// The sensors (IMU and wheel encoders) and their random numbers against closed forms, finite
// differences of the inertial motion and statistical bounds (each bound is stated with its
// confidence next to the check).
#include "twip/estimation/sensors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>

#include "support/expect.hpp"
#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "support/sensors.hpp"
#include "twip/common/random.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::estimation {
namespace {

using namespace twip::test;
using Eigen::Vector3d;
using std::numbers::pi;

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
  RecordProperty("worst_specific_force_error", Sci(worst_f));  // [m/s^2]
  RecordProperty("worst_angular_rate_error", Sci(worst_w));    // [rad/s]
  EXPECT_LT(worst_f, 2e-5);                                    // [m/s^2]
  EXPECT_LT(worst_w, 1e-6);                                    // [rad/s]
}

// ---- random numbers ----

TEST(SequentialStream, UniformIsA53BitGridOnTheHalfOpenUnitInterval) {
  common::SequentialStream g(1);
  std::mt19937_64 ref(1);
  for (int i = 0; i < 1000; ++i) {
    const double u = g.Uniform01();
    EXPECT_EQ(u, static_cast<double>(ref() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0);
    EXPECT_LT(u, 1);
  }
}

// Moments of 1e6 deviates: the mean has std 1/sqrt(n) = 1e-3, the variance sqrt(2/n) = 1.4e-3,
// the 4th moment (kurtosis 3) sqrt(96/n) = 9.8e-3; bounds at 4 sigma.
TEST(SequentialStream, NormalHasStandardMoments) {
  common::SequentialStream g(2024);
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

// Pins the generator: any change of the bit source or of the normal method changes these values
// (recorded from this implementation; std::mt19937_64 is fully specified by the standard, and the
// polar method uses only IEEE arithmetic, sqrt and log).
TEST(SequentialStream, FirstDeviatesOfAFixedSeedArePinned) {
  common::SequentialStream g(12345);
  EXPECT_EQ(g.Normal(), -0x1.af67d7c87a9c6p+0);
  EXPECT_EQ(g.Normal(), -0x1.2dace9b522c84p+0);
  EXPECT_EQ(g.Normal(), 0x1.d537046ea937p+0);
  EXPECT_EQ(g.Normal(), 0x1.28003dfd77357p-1);
}

// ---- IMU noise ----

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
  // The variance relative to drift^2 t.
  RecordProperty("variance_ratio_t1", Sci(v1 / n / q));
  RecordProperty("variance_ratio_t4", Sci(v4 / n / (4 * q)));
  RecordProperty("variance_ratio_t4_one_step", Sci(v4_one_step / n / (4 * q)));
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

TEST(Imu, RejectsTimeGoingBackwards) {
  Imu imu(NoiseFree(), 1);
  imu.Sample(1.0, Table5(), State(), kNoAccel);
  imu.Sample(1.0, Table5(), State(), kNoAccel);  // equal times are fine
  ExpectThrowWith([&] { imu.Sample(0.5, Table5(), State(), kNoAccel); }, "backwards");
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

}  // namespace
}  // namespace twip::estimation
