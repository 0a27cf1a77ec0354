// Closed-form checks of the linear-systems library: poles, zeros, transfer functions, ranks,
// frequency and time responses of systems whose answers are known analytically.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "support/numbers.hpp"
#include "twip/linear/responses.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::linear {
namespace {

using test::Sci;

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

StateSpace Make(MatrixXd A, MatrixXd B, MatrixXd C, MatrixXd D) {
  StateSpace s;
  s.A = std::move(A);
  s.B = std::move(B);
  s.C = std::move(C);
  s.D = std::move(D);
  return s;
}

// Controllable canonical form of num/den, den monic of degree n, deg num < n (coefficients from
// the highest power down): x_k = s^(k-1)/den u, so y = sum_k num_(k-1) x_k.
StateSpace Canonical(const std::vector<double>& num, const std::vector<double>& den) {
  const auto n = static_cast<int>(den.size()) - 1;
  MatrixXd A = MatrixXd::Zero(n, n), B = MatrixXd::Zero(n, 1), C = MatrixXd::Zero(1, n);
  A.diagonal(1).setOnes();
  for (int k = 0; k < n; ++k) A(n - 1, k) = -den[static_cast<std::size_t>(n - k)];
  B(n - 1, 0) = 1;
  for (std::size_t k = 0; k < num.size(); ++k) C(0, static_cast<int>(num.size() - 1 - k)) = num[k];
  return Make(A, B, C, MatrixXd::Zero(1, 1));
}

// A dense, well-conditioned change of coordinates (fixed seed): I + 0.3 * U(-1, 1).
MatrixXd RandomTransform(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  MatrixXd T = MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) T(i, j) += 0.3 * u(gen);
  return T;
}

double Cond(const MatrixXd& T) {
  Eigen::JacobiSVD<MatrixXd> svd(T);
  return svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
}

// x -> T x: A -> T A T^-1, B -> T B, C -> C T^-1 (same transfer function, dense matrices).
StateSpace Transformed(const StateSpace& s, const MatrixXd& T) {
  const MatrixXd Ti = T.inverse();
  return Make(T * s.A * Ti, T * s.B, s.C * Ti, s.D);
}

void ExpectCoeffs(const Polynomial& p, const std::vector<double>& expected, double tol) {
  ASSERT_EQ(p.coeffs.size(), expected.size()) << FormatPolynomial(p, 17);
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(p.coeffs[k], expected[k], tol) << "k=" << k;
}

// ---------------------------------------------------------------------------------------------
// Mass-spring-damper m x'' + c x' + k x = F, output x.
constexpr double kM = 2, kC = 0.6, kK = 8;
const double kWn = std::sqrt(kK / kM);               // 2 rad/s
const double kZeta = kC / (2 * std::sqrt(kK * kM));  // 0.075
const double kSigma = kC / (2 * kM);                 // 0.15 1/s = zeta wn
const double kWd = std::sqrt(kK / kM - kSigma * kSigma);

StateSpace MassSpringDamper() {
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -kK / kM, -kC / kM;
  B << 0, 1 / kM;
  C << 1, 0;
  StateSpace s = Make(A, B, C, MatrixXd::Zero(1, 1));
  s.state_names = {"x", "v"};
  s.state_units = {"m", "m/s"};
  s.input_names = {"F"};
  s.input_units = {"N"};
  s.output_names = {"x"};
  s.output_units = {"m"};
  return s;
}

// Underdamped step response from rest and its derivative (the impulse response).
double MsdStep(double t) {
  return (1 / kK) *
         (1 - std::exp(-kSigma * t) * (std::cos(kWd * t) + kSigma / kWd * std::sin(kWd * t)));
}
double MsdImpulse(double t) { return std::exp(-kSigma * t) * std::sin(kWd * t) / (kM * kWd); }

TEST(StateSpace, ValidateRejectsInconsistentSizesAndNames) {
  const StateSpace good = MassSpringDamper();
  EXPECT_NO_THROW(good.Validate());
  EXPECT_EQ(good.states(), 2);
  EXPECT_EQ(good.inputs(), 1);
  EXPECT_EQ(good.outputs(), 1);
  StateSpace s = good;
  s.A = MatrixXd::Zero(2, 3);
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.B = MatrixXd::Zero(3, 1);
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.D = MatrixXd::Zero(1, 2);
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.A(0, 0) = std::nan("");
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.state_names = {"x"};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.state_names = {"x", "x"};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = good;
  s.output_units = {"m", "m"};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  EXPECT_THROW(Poles(s), std::invalid_argument);  // every function validates
}

TEST(StateSpace, NamesToIndicesAndSubSystem) {
  MatrixXd A(2, 2), B(2, 2), C(3, 2), D(3, 2);
  A << -1, 2, 0, -3;
  B << 1, 2, 3, 4;
  C << 1, 0, 0, 1, 5, 6;
  D << 0, 0.5, 0, 0, 7, 0;
  StateSpace s = Make(A, B, C, D);
  s.input_names = {"tau1", "tau2"};
  s.input_units = {"N m", "N m"};
  s.output_names = {"a", "b", "c"};
  s.output_units = {"rad", "m", "m/s"};
  EXPECT_EQ(InputIndex(s, "tau2"), 1);
  EXPECT_EQ(OutputIndex(s, "c"), 2);
  try {
    InputIndex(s, "tau3");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("tau3"), std::string::npos) << what;
    EXPECT_NE(what.find("tau1, tau2"), std::string::npos) << what;
  }
  const std::vector<int> in{1}, out{2, 0};
  const StateSpace sub = SubSystem(s, in, out);
  EXPECT_EQ(sub.A, A);
  EXPECT_EQ(sub.B, B.col(1));
  ASSERT_EQ(sub.C.rows(), 2);
  EXPECT_EQ(sub.C.row(0), C.row(2));
  EXPECT_EQ(sub.C.row(1), C.row(0));
  EXPECT_EQ(sub.D(0, 0), 0.0);
  EXPECT_EQ(sub.D(1, 0), 0.5);
  EXPECT_EQ(sub.input_names, std::vector<std::string>{"tau2"});
  EXPECT_EQ(sub.output_names, (std::vector<std::string>{"c", "a"}));
  EXPECT_EQ(sub.output_units, (std::vector<std::string>{"m/s", "rad"}));
  const std::vector<int> bad{2};
  EXPECT_THROW(SubSystem(s, bad, out), std::invalid_argument);
}

// Poles -c/2m +- j sqrt(k/m - (c/2m)^2); the eigenvalues of a 2x2 companion matrix of O(1)
// entries are good to a few ulps, so 1e-12.
TEST(MassSpringDamper, PolesTransferFunctionAndDcGain) {
  const StateSpace s = MassSpringDamper();
  const auto p = Poles(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0].real(), -kSigma, 1e-12);
  EXPECT_NEAR(p[0].imag(), -kWd, 1e-12);
  EXPECT_NEAR(p[1].real(), -kSigma, 1e-12);
  EXPECT_NEAR(p[1].imag(), kWd, 1e-12);
  EXPECT_TRUE(Zeros(s, 0, 0).empty());
  EXPECT_EQ(RelativeDegree(s, 0, 0), 2);

  // (1/m) / (s^2 + c/m s + k/m); coefficients are sums and products of the poles: 1e-12.
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  ExpectCoeffs(tf.num, {1 / kM}, 1e-12);
  ExpectCoeffs(tf.den, {1, kC / kM, kK / kM}, 1e-12);
  EXPECT_EQ(FormatTransferFunction(tf), "0.5 / (s^2 + 0.3 s + 4)");

  // 1/k from one 2x2 LU solve: a few ulps.
  EXPECT_NEAR(DcGain(s)(0, 0), 1 / kK, 1e-15);
  EXPECT_EQ(ControllabilityRank(s), 2);
  EXPECT_EQ(ObservabilityRank(s), 2);
}

// At omega_n the stiffness and inertia cancel: G(j wn) = 1/(j c wn), |G| = 1/(c wn), -90 deg.
// One complex 2x2 LU solve: 1e-12.
TEST(MassSpringDamper, BodeAtNaturalFrequency) {
  const StateSpace s = MassSpringDamper();
  const std::vector<double> w{0.01, 0.5, kWn, 10, 100};
  const Bode b = BodeResponse(s, 0, 0, w);
  ASSERT_EQ(b.magnitude.size(), w.size());
  EXPECT_NEAR(b.magnitude[2], 1 / (kC * kWn), 1e-12);
  EXPECT_NEAR(b.magnitude_db[2], 20 * std::log10(1 / (kC * kWn)), 1e-11);
  EXPECT_NEAR(b.phase_deg[2], -90, 1e-10);
  // Phase of (1/m)/(k/m - w^2 + j w c/m) elsewhere: -atan2(c w, k - m w^2), continuous to -180.
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(b.phase_deg[i], -std::atan2(kC * w[i], kK - kM * w[i] * w[i]) * 180 / kPi, 1e-10)
        << w[i];
  }
  const Eigen::MatrixXcd g = FrequencyResponse(s, Complex(0, kWn));
  EXPECT_NEAR(std::abs(g(0, 0) - 1.0 / Complex(0, kC * kWn)), 0, 1e-12);
}

// Exact ZOH: the samples are the analytic step response up to the round-off of expm and of
// 2000 recursion steps (~1e-15 each on values ~0.1): 1e-10.
TEST(MassSpringDamper, StepImpulseAndInitialResponsesMatchClosedForms) {
  const StateSpace s = MassSpringDamper();
  const double dt = 0.01, t_end = 20;
  const TimeResponse step = StepResponse(s, 0, t_end, dt);
  ASSERT_EQ(step.t.size(), 2001u);  // t_end = 2000 dt is included
  EXPECT_DOUBLE_EQ(step.t.back(), t_end);
  double worst = 0;
  for (std::size_t k = 0; k < step.t.size(); ++k) {
    const double t = step.t[k];
    const auto i = static_cast<Eigen::Index>(k);
    worst = std::max(worst, std::abs(step.y(i, 0) - MsdStep(t)));
    EXPECT_NEAR(step.y(i, 0), MsdStep(t), 1e-10) << t;
    EXPECT_NEAR(step.x(i, 1), MsdImpulse(t), 1e-10) << t;  // velocity = d/dt position
  }
  RecordProperty("step_worst_error", Sci(worst));

  // The impulse response is the derivative of the step response: against the closed form
  // (1e-10 as above), and against central differences of the step samples, whose error is
  // dt^2/6 |y'''| <= dt^2/6 * wn^2/(m wd) (every derivative of e^(-sigma t) sin(wd t) is
  // bounded by wn^n e^(-sigma t)).
  const TimeResponse imp = ImpulseResponse(s, 0, t_end, dt);
  const double bound = dt * dt / 6 * kWn * kWn / (kM * kWd) + 1e-12;
  for (std::size_t k = 0; k < imp.t.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    EXPECT_NEAR(imp.y(i, 0), MsdImpulse(imp.t[k]), 1e-10);
    if (k > 0 && k + 1 < imp.t.size()) {
      EXPECT_NEAR(imp.y(i, 0), (step.y(i + 1, 0) - step.y(i - 1, 0)) / (2 * dt), bound) << imp.t[k];
    }
  }

  // Released from x = 1 m at rest: e^(-sigma t) (cos wd t + sigma/wd sin wd t).
  const TimeResponse ini = InitialResponse(s, VectorXd::Unit(2, 0), t_end, dt);
  for (std::size_t k = 0; k < ini.t.size(); ++k) {
    const double t = ini.t[k];
    EXPECT_NEAR(ini.y(static_cast<Eigen::Index>(k), 0),
                std::exp(-kSigma * t) * (std::cos(kWd * t) + kSigma / kWd * std::sin(kWd * t)),
                1e-10);
  }
}

// Overshoot exp(-zeta pi / sqrt(1 - zeta^2)) at t_p = pi/wd. With dt = 1e-3 the sampled peak
// is low by at most |y''| (dt/2)^2/2 ~ 5e-7 relative and the last sample (t = 100 s, e^-15)
// is within 3e-7 of 1/k: 1e-5 relative.
TEST(MassSpringDamper, StepCharacteristicsMatchSecondOrderFormulas) {
  const StateSpace s = MassSpringDamper();
  const double dt = 1e-3;
  const TimeResponse step = StepResponse(s, 0, 100, dt);
  const StepInfo info = StepCharacteristics(step, 0);
  ASSERT_TRUE(info.settles);
  const double os = 100 * std::exp(-kZeta * kPi / std::sqrt(1 - kZeta * kZeta));
  RecordProperty("overshoot_percent", Sci(info.overshoot_percent));
  RecordProperty("overshoot_percent_closed_form", Sci(os));
  RecordProperty("final_value", Sci(info.final_value));
  EXPECT_NEAR(info.overshoot_percent, os, 1e-5 * os);
  EXPECT_NEAR(info.final_value, 1 / kK, 1e-6 / kK);
  EXPECT_NEAR(info.peak_time, kPi / kWd, dt);  // the peak sample is within one step of t_p
  EXPECT_EQ(info.undershoot_percent, 0.0);

  // Rise time: no closed form; the 10 % and 90 % crossings of the analytic response found by
  // bisection. Linear interpolation between samples errs by ~ dt^2 |y''|/(8 |y'|) ~ 1e-7 s.
  auto crossing = [](double level) {
    double lo = 0, hi = kPi / kWd;  // monotonic up to the first peak
    for (int i = 0; i < 200; ++i)
      (MsdStep(0.5 * (lo + hi)) < level / kK ? lo : hi) = 0.5 * (lo + hi);
    return lo;
  };
  EXPECT_NEAR(info.rise_time, crossing(0.9) - crossing(0.1), 1e-5);
  // Settling: t_env, where the envelope e^(-sigma t) / sqrt(1-zeta^2) of |y k - 1| falls to 2 %,
  // bounds it from above; the last exit from the band is about half a period before t_env at
  // most (the extrema of |y - 1/k| are pi/wd apart), so allow one period.
  const double t_env = std::log(1 / (0.02 * std::sqrt(1 - kZeta * kZeta))) / kSigma;
  EXPECT_LE(info.settling_time, t_env);
  EXPECT_GE(info.settling_time, t_env - 2 * kPi / kWd);

  // With the exact final value 1/k instead of the last sample (off by ~e^-15 = 3e-7 of it,
  // which moves the percentage by ~5e-5): the same within 1e-4.
  const StepInfo exact = StepCharacteristics(step, 0, DcGain(s)(0, 0));
  EXPECT_NEAR(exact.overshoot_percent, info.overshoot_percent, 1e-4);
}

// First order 1/(tau s + 1): rise time tau ln 9, settling time (2 %) tau ln 50, no overshoot.
// Linear interpolation of an exponential between samples errs by ~ dt^2/(8 tau) = 2.5e-7 s.
TEST(StepCharacteristics, FirstOrderClosedForms) {
  const double tau = 0.5;
  const StateSpace s = Make(MatrixXd::Constant(1, 1, -1 / tau), MatrixXd::Constant(1, 1, 1 / tau),
                            MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  const TimeResponse step = StepResponse(s, 0, 30 * tau, 1e-3);
  for (const StepInfo& info : {StepCharacteristics(step, 0), StepCharacteristics(step, 0, 1.0)}) {
    ASSERT_TRUE(info.settles);
    EXPECT_NEAR(info.final_value, 1, 1e-12);  // last sample: 1 - e^-30
    EXPECT_NEAR(info.rise_time, tau * std::log(9.0), 1e-6);
    EXPECT_NEAR(info.settling_time, tau * std::log(50.0), 1e-6);
    EXPECT_EQ(info.overshoot_percent, 0.0);
  }
  // The same record cut at 2.5 tau: around its last sample the band is entered at 2.3 tau, 92 %
  // of the record, so it does not count as settled.
  EXPECT_FALSE(StepCharacteristics(StepResponse(s, 0, 2.5 * tau, 1e-3), 0).settles);
}

// ---------------------------------------------------------------------------------------------
// Double integrator x'' = u.
StateSpace DoubleIntegrator(bool position_output) {
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  C << (position_output ? 1 : 0), (position_output ? 0 : 1);
  return Make(A, B, C, MatrixXd::Zero(1, 1));
}

TEST(DoubleIntegrator, TransferFunctionGainAndRanks) {
  const StateSpace s = DoubleIntegrator(true);
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  // 1/s^2 exactly: A is already in Schur form, its eigenvalues are exactly 0.
  EXPECT_EQ(tf.num.coeffs, std::vector<double>{1});
  EXPECT_EQ(tf.den.coeffs, (std::vector<double>{1, 0, 0}));
  EXPECT_EQ(FormatTransferFunction(tf), "1 / s^2");
  EXPECT_EQ(DcGain(s)(0, 0), kInf);
  EXPECT_EQ(ControllabilityRank(s), 2);
  EXPECT_EQ(ObservabilityRank(s), 2);
  EXPECT_EQ(ObservabilityRank(DoubleIntegrator(false)), 1);  // velocity alone misses position
  // The velocity channel is s/s^2 = 1/s: still an infinite DC gain, positive from s -> 0+.
  EXPECT_EQ(DcGain(DoubleIntegrator(false))(0, 0), kInf);
  StateSpace neg = DoubleIntegrator(false);
  neg.C *= -1;
  EXPECT_EQ(DcGain(neg)(0, 0), -kInf);
  const TimeResponse step = StepResponse(s, 0, 2, 0.5);
  for (std::size_t k = 0; k < step.t.size(); ++k) {  // t^2/2; ZOH is exact for polynomials too
    EXPECT_NEAR(step.y(static_cast<Eigen::Index>(k), 0), step.t[k] * step.t[k] / 2, 1e-14);
  }
  EXPECT_FALSE(StepCharacteristics(step, 0).settles);
}

// A mode at s = 0 that the channel cannot see: G = 1/(s+1) from a singular A. The non-minimal
// transfer function is s/(s (s+1)); its limit at 0 is 1.
TEST(DcGain, SingularAWithCancelledIntegratorIsFinite) {
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 0, 0, -1;
  B << 0, 1;
  C << 0, 1;
  const StateSpace s = Transformed(Make(A, B, C, MatrixXd::Zero(1, 1)), RandomTransform(2, 7));
  EXPECT_NEAR(DcGain(s)(0, 0), 1, 1e-12);  // ratio of two computed coefficients: ~1e-15
}

// ---------------------------------------------------------------------------------------------
// (s+3)/((s+1)(s+2)(s+5)) = (s+3)/(s^3 + 8 s^2 + 17 s + 10) in dense coordinates.
TEST(KnownZero, ZerosPolesAndTransferFunctionInDenseRealisation) {
  const MatrixXd T = RandomTransform(3, 42);
  ASSERT_LT(Cond(T), 10);  // so that 1e-9 leaves ~1e5 of margin over eps * cond * |A|
  const StateSpace s = Transformed(Canonical({1, 3}, {1, 8, 17, 10}), T);
  EXPECT_GT((s.A.array() != 0).count(), 8);  // really dense
  const auto z = Zeros(s, 0, 0);
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0].real(), -3, 1e-9);
  EXPECT_EQ(z[0].imag(), 0);
  const auto p = Poles(s);
  ASSERT_EQ(p.size(), 3u);
  const double expected[] = {-5, -2, -1};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(p[static_cast<std::size_t>(i)].real(), expected[i], 1e-9);
    EXPECT_EQ(p[static_cast<std::size_t>(i)].imag(), 0);
  }
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  ExpectCoeffs(tf.num, {1, 3}, 1e-9);
  ExpectCoeffs(tf.den, {1, 8, 17, 10}, 1e-9);
  EXPECT_EQ(FormatTransferFunction(tf), "(s + 3) / (s^3 + 8 s^2 + 17 s + 10)");
  EXPECT_NEAR(DcGain(s)(0, 0), 0.3, 1e-12);
  const Complex j(0, 1);
  const Complex g = (j + 3.0) / ((j + 1.0) * (j + 2.0) * (j + 5.0));
  EXPECT_NEAR(std::abs(FrequencyResponse(s, j)(0, 0) - g), 0, 1e-12);
  EXPECT_NEAR(std::abs(tf.num(j) / tf.den(j) - g), 0, 1e-9);
}

// With feedthrough: 2/(s+1) + 1 = (s+3)/(s+1); relative degree 0, the gain is D.
TEST(KnownZero, FeedthroughGivesFullDegreeNumerator) {
  const StateSpace s = Make(MatrixXd::Constant(1, 1, -1), MatrixXd::Ones(1, 1),
                            MatrixXd::Constant(1, 1, 2), MatrixXd::Ones(1, 1));
  EXPECT_EQ(RelativeDegree(s, 0, 0), 0);
  const auto z = Zeros(s, 0, 0);
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0].real(), -3, 1e-14);  // a 2x2 pencil: a few ulps
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  ExpectCoeffs(tf.num, {1, 3}, 1e-14);
  ExpectCoeffs(tf.den, {1, 1}, 0);
}

// (s+1)/((s+1)(s+2)) realised with an unobservable mode at -1: the cancellation is kept, so the
// denominator has degree = states and -1 is both a pole and a zero. Simple, well separated
// roots in coordinates with cond(T) ~ 1.4: round-off ~1e-15, checked to 1e-10.
TEST(Cancellation, KeptInTheNonMinimalTransferFunction) {
  const StateSpace s = Transformed(Canonical({1, 1}, {1, 3, 2}), RandomTransform(2, 3));
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  EXPECT_EQ(tf.den.degree(), s.states());
  ExpectCoeffs(tf.den, {1, 3, 2}, 1e-10);
  ExpectCoeffs(tf.num, {1, 1}, 1e-10);
  const auto z = Zeros(s, 0, 0);
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0].real(), -1, 1e-10);
  EXPECT_EQ(ObservabilityRank(s), 1);
  EXPECT_EQ(ControllabilityRank(s), 2);
}

// (s^2 + 4)/(s^3 + 8 s^2 + 17 s + 10) in dense coordinates: the zeros +-2j come back with a
// real part of round-off size, which the clean-up turns into an exactly zero s coefficient.
TEST(RoundOff, ExactlyZeroCoefficientSurvivesSimilarity) {
  const StateSpace s = Transformed(Canonical({1, 0, 4}, {1, 8, 17, 10}), RandomTransform(3, 11));
  const Polynomial raw = PolyFromRoots(Zeros(s, 0, 0));
  ASSERT_EQ(raw.coeffs.size(), 3u);
  RecordProperty("raw_s_coefficient", Sci(raw.coeffs[1]));  // without the clean-up
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  ASSERT_EQ(tf.num.coeffs.size(), 3u);
  EXPECT_EQ(tf.num.coeffs[1], 0.0);
  EXPECT_FALSE(std::signbit(tf.num.coeffs[1]));
  EXPECT_NEAR(tf.num.coeffs[0], 1, 1e-9);
  EXPECT_NEAR(tf.num.coeffs[2], 4, 1e-9);
  EXPECT_EQ(FormatTransferFunction(tf), "(s^2 + 4) / (s^3 + 8 s^2 + 17 s + 10)");
}

// ---------------------------------------------------------------------------------------------
// Shaped like the robot's pitch channel: an integrator, one unstable real pole, a fast motor-like
// pole and two slow stable ones.
TEST(RobotShaped, RootsOfPolyFromRootsRoundTrip) {
  const std::vector<Complex> r{-463.9, -8.6, -3.1, 0.0, 2.2};
  const Polynomial p = PolyFromRoots(r);
  ASSERT_EQ(p.degree(), 5);
  EXPECT_EQ(p.coeffs.back(), 0.0);  // integrator: no constant term
  const auto back = Roots(p);
  ASSERT_EQ(back.size(), r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    // Well-separated simple roots of a balanced companion matrix: relative error ~ eps * the
    // root's condition (< 1e3 here), 1e-11 relative.
    EXPECT_NEAR(back[i].real(), r[i].real(), 1e-11 * std::max(1.0, std::abs(r[i])));
    EXPECT_EQ(back[i].imag(), 0);
  }
  EXPECT_EQ(back[3], Complex(0.0));  // deflated exactly from the zero constant coefficient
  // With a complex pair (a lightly damped mode) too.
  const std::vector<Complex> rc{{-1.5, -4.0}, {-1.5, 4.0}, -470.0, 0.0, 3.0};
  const auto backc = Roots(PolyFromRoots(rc, -2.5));
  ASSERT_EQ(backc.size(), rc.size());
  for (std::size_t i = 0; i < rc.size(); ++i) {
    // the order: -470, -1.5-4j, -1.5+4j, 0, 3
    const Complex want = std::vector<Complex>{-470.0, {-1.5, -4.0}, {-1.5, 4.0}, 0.0, 3.0}[i];
    EXPECT_NEAR(std::abs(backc[i] - want), 0, 1e-11 * std::max(1.0, std::abs(want)));
  }
}

// The paper's printed pitch transfer function, realised in dense coordinates, comes back in the
// paper's format with the integrator's constant term and the s term of the numerator exactly 0.
TEST(RobotShaped, PaperTransferFunctionFormat) {
  const std::vector<double> num{2.963e4, 0, -3.003e5};
  const std::vector<double> den{1, 473.8, 4402, -5994, -3.423e4, 0};
  // A diagonal-plus-small transform: the companion form itself has cond ~1e5, a dense T on top
  // would only test the conditioning of the example.
  MatrixXd T = MatrixXd::Identity(5, 5) + 0.05 * (RandomTransform(5, 5) - MatrixXd::Identity(5, 5));
  const StateSpace s = Transformed(Canonical(num, den), T);
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  EXPECT_EQ(FormatTransferFunction(tf),
            "(2.963e+04 s^2 - 3.003e+05) / (s^5 + 473.8 s^4 + 4402 s^3 - 5994 s^2 - 3.423e+04 s)");
  EXPECT_EQ(tf.den.coeffs.back(), 0.0);
  EXPECT_EQ(tf.num.coeffs[1], 0.0);
  // Relative agreement of every nonzero coefficient (the zeros +-sqrt(10.13) and the poles are
  // well conditioned): 1e-9.
  for (std::size_t k = 0; k < num.size(); ++k)
    EXPECT_NEAR(tf.num.coeffs[k], num[k], 1e-9 * std::abs(num[k]));
  for (std::size_t k = 0; k < den.size(); ++k)
    EXPECT_NEAR(tf.den.coeffs[k], den[k], 1e-9 * std::abs(den[k]));
  EXPECT_EQ(DcGain(s)(0, 0), kInf);  // -3.003e5 / -3.423e4 > 0 as s -> 0+
  const ChannelZeros z = AnalyzeChannel(s, 0, 0);
  EXPECT_EQ(z.relative_degree, 3);
  EXPECT_NEAR(z.leading_coefficient, 2.963e4, 1e-9 * 2.963e4);  // h_3 = c A^2 b
  EXPECT_NEAR(MarkovParameter(s, 0, 0, 3), 2.963e4, 1e-9 * 2.963e4);
  ASSERT_EQ(z.zeros.size(), 2u);  // +-sqrt(3.003e5 / 2.963e4)
  EXPECT_NEAR(z.zeros[1].real(), std::sqrt(3.003e5 / 2.963e4), 1e-10);
  EXPECT_NEAR(z.zeros[0].real(), -std::sqrt(3.003e5 / 2.963e4), 1e-10);
  EXPECT_EQ(ControllabilityRank(s), 5);
  EXPECT_EQ(ObservabilityRank(s), 5);
}

// Poles -1e-4, -1e5, -2e5, -3e5: s^4 + 6e5 s^3 + 1.1e11 s^2 + 6e15 s + 6e11. The s^3
// coefficient is 1e-10 of the largest, yet it is no round-off (it is the sum of the poles), so
// the clean-up must keep it.
TEST(RoundOff, WidelySpreadRootsKeepTheirSmallCoefficients) {
  const MatrixXd A = Eigen::Vector4d(-1e-4, -1e5, -2e5, -3e5).asDiagonal();
  const StateSpace s = Transformed(
      Make(A, MatrixXd::Ones(4, 1), MatrixXd::Ones(1, 4), MatrixXd::Zero(1, 1)),
      MatrixXd::Identity(4, 4) + 0.05 * (RandomTransform(4, 9) - MatrixXd::Identity(4, 4)));
  const Polynomial den = CharacteristicPolynomial(s);
  ASSERT_EQ(den.coeffs.size(), 5u);
  // The fast poles are computed to ~eps relative, the slow one to ~eps |A| = 7e-11 absolute,
  // 7e-7 relative: the constant term (proportional to the slow pole) to 1e-6, the others 1e-9.
  const double expected[] = {1, 6e5 + 1e-4, 1.1e11 + 6e1, 6e15 + 1.1e7, 6e11};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(den.coeffs[k], expected[k], 1e-9 * expected[k]) << k;
  EXPECT_NEAR(den.coeffs[4], expected[4], 1e-6 * expected[4]);
  EXPECT_EQ(ToTransferFunction(s, 0, 0).den.coeffs, den.coeffs);
}

// A channel that sees nothing: the output reads a mode the input does not drive.
TEST(ZeroChannel, IdenticallyZeroTransferFunction) {
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << -1, 0, 0, -2;
  B << 1, 0;
  C << 0, 1;
  const StateSpace s = Transformed(Make(A, B, C, MatrixXd::Zero(1, 1)), RandomTransform(2, 5));
  EXPECT_EQ(RelativeDegree(s, 0, 0), -1);
  EXPECT_TRUE(Zeros(s, 0, 0).empty());
  const TransferFunction tf = ToTransferFunction(s, 0, 0);
  EXPECT_EQ(tf.num.coeffs, std::vector<double>{0});
  EXPECT_EQ(FormatTransferFunction(tf), "0 / (s^2 + 3 s + 2)");
  EXPECT_NEAR(DcGain(s)(0, 0), 0, 1e-15);  // LU solve: c b-like round-off only
}

// ---------------------------------------------------------------------------------------------
// diag(-1, -2, -3) with the third mode not driven: rank 2, in any coordinates.
TEST(Controllability, DecoupledUndrivenModeLowersTheRank) {
  const MatrixXd A = VectorXd::LinSpaced(3, -1, -3).asDiagonal();
  MatrixXd B(3, 1), C = MatrixXd::Ones(1, 3);
  B << 1, 1, 0;
  const StateSpace s = Make(A, B, C, MatrixXd::Zero(1, 1));
  EXPECT_EQ(ControllabilityRank(s), 2);
  EXPECT_EQ(ObservabilityRank(s), 3);
  EXPECT_EQ(ControllabilityRank(Transformed(s, RandomTransform(3, 1))), 2);
  StateSpace full = s;
  full.B(2, 0) = 1;
  EXPECT_EQ(ControllabilityRank(full), 3);
  full.B(2, 0) = 1e-3;  // weak but real coupling, far above rtol
  EXPECT_EQ(ControllabilityRank(full), 3);
  // Two inputs, one on each of two modes: rank 2 at the first step, the third mode unreached.
  StateSpace two = s;
  two.B = MatrixXd::Zero(3, 2);
  two.B(0, 0) = 1;
  two.B(1, 1) = 1;
  two.D = MatrixXd::Zero(1, 2);
  EXPECT_EQ(ControllabilityRank(two), 2);
  // Repeated eigenvalues: diag(-1, -1) with one input can never be controlled.
  const StateSpace rep = Make(-MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Ones(1, 2),
                              MatrixXd::Zero(1, 1));
  EXPECT_EQ(ControllabilityRank(rep), 1);
}

// ---------------------------------------------------------------------------------------------
// 1/(s+1)^3: |G| = (1+w^2)^(-3/2), phase -3 atan(w), which passes -180 deg at w = sqrt(3):
// the unwrapping must continue to -270 rather than jump to +180.
TEST(Bode, PhaseIsUnwrappedPastMinus180) {
  const StateSpace s = Canonical({1}, {1, 3, 3, 1});
  const std::vector<double> w = LogSpace(0.01, 100, 81);
  const Bode b = BodeResponse(s, 0, 0, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    // A triple pole at -1 evaluated at j w: relative round-off of a 3x3 complex solve, 1e-12.
    const double mag = std::pow(1 + w[i] * w[i], -1.5);
    EXPECT_NEAR(b.magnitude[i], mag, 1e-12 * mag);
    EXPECT_NEAR(b.phase_deg[i], -3 * std::atan(w[i]) * 180 / kPi, 1e-9) << w[i];
  }
  EXPECT_LT(b.phase_deg.back(), -260);
}

TEST(LogSpace, EndpointsExactAndRatioConstant) {
  const auto v = LogSpace(0.1, 1000, 9);
  ASSERT_EQ(v.size(), 9u);
  EXPECT_EQ(v.front(), 0.1);
  EXPECT_EQ(v.back(), 1000.0);
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_NEAR(v[i] / v[i - 1], std::sqrt(10.0), 1e-13);
  EXPECT_EQ(LogSpace(3, 3, 1), std::vector<double>{3});
  EXPECT_THROW(LogSpace(0, 1, 5), std::invalid_argument);
  EXPECT_THROW(LogSpace(2, 1, 5), std::invalid_argument);
}

TEST(Polynomial, EvaluationDegreeAndFormatting) {
  const Polynomial p{{0, -1, 0.5, -1}};  // -s^2 + 0.5 s - 1 (a leading zero is ignored)
  EXPECT_EQ(p.degree(), 2);
  EXPECT_EQ(p(Complex(2, 0)), Complex(-4.0, 0));
  EXPECT_EQ(FormatPolynomial(p), "-s^2 + 0.5 s - 1");
  EXPECT_EQ(FormatPolynomial(Polynomial{{123456.0, 0.0}}), "1.235e+05 s");
  EXPECT_EQ(FormatPolynomial(Polynomial{{1.0, 2.0}}, 4, "z"), "z + 2");
  EXPECT_EQ(FormatPolynomial(Polynomial{{0.0}}), "0");
  EXPECT_EQ(Polynomial{}.degree(), -1);
  EXPECT_EQ(FormatTransferFunction({Polynomial{{2.5}}, Polynomial{{1.0}}}), "2.5");
  const std::vector<Complex> unpaired{Complex(1, 1)};
  EXPECT_THROW(PolyFromRoots(unpaired), std::invalid_argument);
  EXPECT_THROW(Roots(Polynomial{{0.0, 0.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace twip::linear
