// The closed loop: every example balances with sensors and limits on; the sliding-mode
// controller's coefficients against Appendix 2 and its surfaces' closed-form decay; LQR on the
// nonlinear plant against the linear closed loop; a slope's closed-form lean; the power balance
// of the actuators; bit-for-bit repeatability; and the errors of bad closed-loop tables. (The
// examples' round trip through ToToml is in scenario_round_trip_test.cpp.)
#include "twip/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "support/expect.hpp"
#include "support/files.hpp"
#include "support/robots.hpp"
#include "support/scenario.hpp"
#include "twip/control/linear_feedback.hpp"
#include "twip/control/smc.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

const sim::TrackingMetric& Metric(const sim::SimulationResult& r, const std::string& name) {
  for (const sim::TrackingMetric& m : r.closed_loop->tracking)
    if (m.name == name) return m;
  throw std::runtime_error("no metric " + name);
}

// ---- every controller balances the robot (the "done when") ----

class Examples : public ::testing::TestWithParam<const char*> {};

TEST_P(Examples, BalancesFromPointTwoRadWithSensorsAndLimits) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / GetParam());
  ASSERT_TRUE(sc.run.loop);
  EXPECT_TRUE(sc.run.loop->sensors.enabled);
  EXPECT_NE(sc.run.loop->estimator.kind, estimation::EstimatorKind::kTrueState);
  EXPECT_DOUBLE_EQ(sc.run.initial.gamma(), 0.2);
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.closed_loop);
  EXPECT_FALSE(r.closed_loop->fell);
  EXPECT_DOUBLE_EQ(r.samples.back().t, sc.run.solver.duration);
  // Upright within sensor bias and noise over the last second.
  for (const sim::Sample& s : r.samples)
    if (s.t > sc.run.solver.duration - 1) {
      EXPECT_LT(std::abs(s.x.gamma()), 0.03) << "t = " << s.t;
    }
  // The limits are on; the torque-commanding examples are tuned so that they engage.
  if (sc.run.loop->controller.output == InputQuantity::kTorque) {
    EXPECT_GT(r.closed_loop->saturation_time, 0);
    EXPECT_LE(r.closed_loop->peak_torque, sc.run.loop->controller.torque_limit * (1 + 1e-12));
  } else {
    EXPECT_LE(r.closed_loop->peak_voltage, sc.run.plant.motor->V_max);
  }
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

INSTANTIATE_TEST_SUITE_P(Controllers, Examples,
                         ::testing::Values("balance_lqr.toml", "balance_dlqr.toml",
                                           "balance_place.toml", "balance_pid.toml",
                                           "balance_smc.toml", "balance_pid_voltage.toml",
                                           "balance_lqr_voltage.toml"));

// Every controller also drives the voltage-driven robot (appendix A, 12 V, inductance simulated)
// on the true state; the SMC's torques go through the static motor inverse.
class VoltageControllers : public ::testing::TestWithParam<const char*> {};

TEST_P(VoltageControllers, BalanceTheMotorDrivenRobot) {
  const std::string text =
      std::string(
          "[robot]\npreset = \"appendix-a\"\n[motor]\npreset = \"appendix-a\"\nV_max = 12.0\n") +
      "[initial]\ngamma = 0.2\n[simulation]\nduration = 8.0\noutput_step = 0.01\n"
      "integrator = \"rk4\"\nstep = 2.5e-4\n[events]\npitch_limit = \"pi/2\"\n"
      "[controller]\noutput = \"voltage\"\nrate = 500\n" +
      GetParam();
  const scenario::Scenario sc = scenario::Parse(text, "<voltage>");
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_TRUE(r.closed_loop);
  EXPECT_FALSE(r.closed_loop->fell) << GetParam();
  EXPECT_LT(std::abs(r.samples.back().x.gamma()), 0.01) << GetParam();
  EXPECT_GT(r.closed_loop->peak_current, 0);
  EXPECT_LT(std::abs(r.samples.back().x.theta()), 1e-9) << "symmetric start, no turning";
}

INSTANTIATE_TEST_SUITE_P(
    Controllers, VoltageControllers,
    ::testing::Values("type = \"smc\"\nspeed_kp = 0.1\n",
                      "type = \"place\"\npoles = [-12, -6, \"-2.5+1j\", \"-2.5-1j\", -4, -5]\n",
                      "type = \"lqr\"\nq = [10, 1, 100, 1, 0.1, 0.1]\nr = [20, 20]\n",
                      "type = \"dlqr\"\nq = [10, 1, 100, 1, 0.1, 0.1]\nr = [20, 20]\n",
                      "type = \"pid\"\nbalance_kp = 8\nbalance_kd = 1\nvelocity_kp = 0.15\n"
                      "velocity_ki = 0.02\n"));

TEST(PolePlacement, DesignHasTheRequestedPolesAndSymmetricWheels) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / "balance_place.toml");
  const control::ControllerSpec& cs = sc.run.loop->controller;
  const auto c = control::MakeController(cs, sc.run.plant.robot, std::nullopt);
  std::vector<std::complex<double>> want = cs.linear.poles, got = c->DesignPoles();
  const auto order = [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(want.begin(), want.end(), order);
  std::sort(got.begin(), got.end(), order);
  ASSERT_EQ(want.size(), got.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_LT(std::abs(want[i] - got[i]), 1e-8 * std::abs(want[i]));
  const Eigen::MatrixXd K = c->Gain();
  for (int j : {0, 2, 3, 5}) EXPECT_NEAR(K(0, j), K(1, j), 1e-12) << "longitudinal column " << j;
  for (int j : {1, 4}) EXPECT_NEAR(K(0, j), -K(1, j), 1e-12) << "heading column " << j;
}

TEST(ClosedLoop, SeededRunsAreBitForBitRepeatable) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / "balance_lqr.toml",
                                               std::vector<std::string>{"simulation.duration=2"});
  const sim::SimulationResult a = scenario::Simulate(sc), b = scenario::Simulate(sc);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(
        std::memcmp(a.samples[i].x.data(), b.samples[i].x.data(), sizeof(double) * kStateSize), 0);
    ASSERT_EQ(std::memcmp(a.samples[i].loop->estimate.data(), b.samples[i].loop->estimate.data(),
                          sizeof(double) * kStateSize),
              0);
  }
  const scenario::Scenario other =
      scenario::Load(ExamplesDir() / "balance_lqr.toml",
                     std::vector<std::string>{"simulation.duration=2", "sensors.seed=8"});
  EXPECT_NE(scenario::Simulate(other).samples.back().x.gamma(), a.samples.back().x.gamma());
}

// ---- the sliding-mode controller ----

// Appendix 2 derived from (14) by hand, with the corrections of docs/control.md: A_u the full
// longitudinal mass, Lambda_u's +B_u C_gamma, D_theta = -l/r (tau_w = tau1 - tau2).
control::Appendix2Coefficients CorrectedAppendix2(const Params& p, double gamma) {
  const double s = std::sin(gamma), c = std::cos(gamma), m = p.m_ch, h = p.h, r = p.r_w;
  const double A_u = m + 2 * p.m_w + 2 * p.I1w / (r * r), B_u = h * m * c, C_u = -h * m * s;
  const double A_g = p.I_yy + m * h * h, B_g = h * m * c;
  const double C_g = -0.5 * (p.I_xx + m * h * h - p.I_zz) * std::sin(2 * gamma), D_g = -h * m * s;
  const double A_t = 2 * (p.m_w * p.l * p.l + p.I2w + p.I1w * p.l * p.l / (r * r)) +
                     (p.I_xx + m * h * h) * s * s + p.I_zz * c * c;
  const double det = A_u * A_g - B_u * B_g;
  return {(B_u * C_g - A_g * C_u) / det,
          -C_u * A_g / det,
          (A_g / r + B_u) / det,
          B_u * D_g / det,
          (-C_g * A_u + B_u * C_u) / det,
          B_g * C_u / det,
          (-B_g / r - A_u) / det,
          -A_u * D_g / det,
          -m * h * s / A_t,
          -(m * h * h + p.I_xx - p.I_zz) * std::sin(2 * gamma) / A_t,
          -(p.l / r) / A_t};
}

std::vector<double> Values(const control::Appendix2Coefficients& k) {
  return {k.Lambda_u, k.Psi_u, k.X_u,      k.Phi_u, k.Lambda_g, k.Psi_g,
          k.X_g,      k.Phi_g, k.Lambda_t, k.Psi_t, k.X_t};
}

TEST(SlidingMode, Appendix2FromTheModelMatchesTheCorrectedClosedForms) {
  const Params& p = Table5();
  for (double gamma : {-1.2, -0.3, 0.0, 0.4, std::numbers::pi / 4, 1.3}) {
    const auto model = Values(control::CalcAppendix2Coefficients(p, Variant::kModified, gamma));
    const auto closed = Values(CorrectedAppendix2(p, gamma));
    for (std::size_t i = 0; i < model.size(); ++i)
      EXPECT_NEAR(model[i], closed[i], 1e-12 * (1 + std::abs(closed[i])))
          << "coefficient " << i << " at " << gamma;
  }
  EXPECT_EQ(control::CalcAppendix2Coefficients(p, Variant::kConventional, 0.5).Lambda_t, 0.0);
}

// With I1w = m_w r^2/2 (the printed equations' assumption) the printed Appendix 2 agrees with the
// model except Lambda_u (sign of B_u C_gamma) and X_theta (D_theta = 1/r instead of -l/r).
TEST(SlidingMode, PrintedAppendix2DiffersInLambdaUAndXTheta) {
  const Params& p = FindPreset("ghaffari2015-eq14")->params;
  const double gamma = std::numbers::pi / 4;
  const control::Appendix2Coefficients model =
      control::CalcAppendix2Coefficients(p, Variant::kModified, gamma);
  const control::Appendix2Coefficients printed = control::PrintedAppendix2Coefficients(p, gamma);
  const auto m = Values(model), q = Values(printed);
  for (std::size_t i : {1, 2, 3, 4, 5, 6, 7, 8, 9})
    EXPECT_NEAR(m[i], q[i], 1e-12 * (1 + std::abs(m[i]))) << i;
  EXPECT_GT(std::abs(model.Lambda_u - printed.Lambda_u), 0.01);
  EXPECT_NEAR(model.X_t / printed.X_t, -p.l, 1e-12);
}

TEST(SlidingMode, AffineFormReproducesTheAccelerations) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  Params p = Table5();
  p.b_axle = 0.02;  // friction stays in the drift terms
  for (int k = 0; k < 100; ++k) {
    State x;
    x.gamma() = 1.5 * U(rng), x.u() = U(rng), x.theta_dot() = U(rng), x.gamma_dot() = U(rng);
    const Input tau{3 * U(rng), 3 * U(rng)};
    const control::ControlAffineForm f = control::CalcControlAffineForm(p, Variant::kModified, x);
    const AccelerationsT<double> a = CalcAccelerations(p, Variant::kModified, x, tau);
    const double tv = tau.tau1 + tau.tau2, tw = tau.tau1 - tau.tau2;
    EXPECT_NEAR(f.a_u + f.b_u * tv, a.u_dot, 1e-12);
    EXPECT_NEAR(f.a_gamma + f.b_gamma * tv, a.gamma_ddot, 1e-12);
    EXPECT_NEAR(f.a_theta + f.b_theta * tw, a.theta_ddot, 1e-12);
  }
}

// Section 3.4 on the true state: once on the surfaces, s2 = e5' + c2 e5 = 0 makes the pitch decay
// as exp(-c2 t) and s3 = 0 the yaw-rate error as exp(-c3 t) (the law cancels the model exactly).
// The longitudinal surface is switched off (c1 = k1 = k2 = 0): its term in tau_v is not cancelled
// in gamma'' and would add its own slow modes to the pitch.
TEST(SlidingMode, OnTheSurfacesPitchAndYawRateErrorsDecayAtC2AndC3) {
  const scenario::Scenario sc =
      scenario::Load(ExamplesDir() / "ghaffari2015_smc.toml",
                     std::vector<std::string>{"simulation.duration=4", "controller.c1=0",
                                              "controller.k1=0", "controller.k2=0"});
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_FALSE(r.closed_loop->fell);
  const auto at = [&](double t) -> const sim::Sample& {
    return r.samples[static_cast<std::size_t>(std::lround(t / sc.run.solver.output_step))];
  };
  const double c2 = sc.run.loop->controller.smc.c2, c3 = sc.run.loop->controller.smc.c3;
  const double pitch_rate = std::log(std::abs(at(2.0).x.gamma() / at(1.5).x.gamma())) / 0.5;
  const double yaw_rate =
      std::log(std::abs((at(3.5).x.theta_dot() - 1) / (at(3.0).x.theta_dot() - 1))) / 0.5;
  EXPECT_NEAR(pitch_rate, -c2, 0.02 * c2);  // 2%: the 1 kHz hold and the surface residue
  EXPECT_NEAR(yaw_rate, -c3, 0.02 * c3);
}

// The paper's Section 3.4 claim, measured: the CM-based controller (without
// -(Lambda_theta/X_theta) theta' u) also stabilises the pitch and tracks the yaw rate; it differs
// only in the transient, while gamma is large (the omitted term is proportional to sin(gamma)).
TEST(SlidingMode, Section34BothControllersTrackTheYawRate) {
  double rms[2], final_speed[2];
  for (int k = 0; k < 2; ++k) {
    const scenario::Scenario sc =
        scenario::Load(ExamplesDir() / "ghaffari2015_smc.toml",
                       std::vector<std::string>{std::string("controller.model=") +
                                                (k == 0 ? "modified" : "conventional")});
    const sim::SimulationResult r = scenario::Simulate(sc);
    ASSERT_FALSE(r.closed_loop->fell);
    const sim::TrackingMetric& yaw = Metric(r, "yaw_rate");
    EXPECT_LT(std::abs(yaw.final), 1e-6);
    EXPECT_LT(std::abs(r.samples.back().x.gamma()), 1e-6);
    rms[k] = yaw.rms;
    final_speed[k] = r.samples.back().x.u();
  }
  EXPECT_GT(rms[1], rms[0]);                          // the CM-based transient is worse ...
  EXPECT_LT(rms[1], 1.1 * rms[0]);                    // ... by a few percent only
  EXPECT_NEAR(final_speed[1], final_speed[0], 0.01);  // both end on circles of ~0.88 m
}

// ---- linear feedback on the nonlinear plant ----

// Small initial pitch, true state, 2 kHz without delay: the nonlinear closed loop follows
// z(t) = exp((A - B K) t) z0 of the design model to O(amplitude^2) + O(sample period).
TEST(Lqr, NonlinearClosedLoopFollowsTheLinearPrediction) {
  const double gamma0 = 0.01;
  const std::string text =
      std::string("[robot]\npreset = \"ghaffari2015\"\n[initial]\ngamma = ") +
      std::to_string(gamma0) +
      "\n[simulation]\nduration = 3.0\noutput_step = 0.01\nintegrator = \"rk4\"\nstep = 2.5e-4\n"
      "[controller]\ntype = \"lqr\"\nrate = 2000\nq = [1, 1, 10, 1, 0.1, 0.1]\nr = [1, 1]\n";
  const scenario::Scenario sc = scenario::Parse(text, "<lqr>");
  const sim::SimulationResult r = scenario::Simulate(sc);
  const control::DesignModel d = control::UprightDesignModel(sc.run.plant.robot, std::nullopt);
  const Eigen::MatrixXd Acl = d.A - d.B * r.closed_loop->gain;
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(6);
  z0[2] = gamma0;
  double worst = 0;
  for (const sim::Sample& s : r.samples) {
    const Eigen::VectorXd z = (Acl * s.t).exp() * z0;
    worst = std::max(worst, std::abs(s.x.gamma() - z[2]));
  }
  EXPECT_LT(worst, 0.01 * gamma0);
  for (const auto& pole : r.closed_loop->design_poles) EXPECT_LT(pole.real(), 0);
}

// On a slope alpha with position integral action the robot comes to rest leaning into the slope:
// u' = 0 needs tau1 + tau2 = r_w M g sin(alpha) (M the whole mass), and gamma'' = 0 then gives
// m_ch h sin(gamma - alpha) = r_w M sin(alpha).
TEST(Disturbance, SlopeLeanMatchesTheStaticClosedForm) {
  const std::string text =
      "[robot]\npreset = \"ghaffari2015\"\n[simulation]\nduration = 25.0\noutput_step = 0.01\n"
      "integrator = \"rk4\"\nstep = 1e-3\n[controller]\ntype = \"lqr\"\nrate = 500\n"
      "integral = \"position\"\nq = [1, 1, 10, 1, 0.1, 0.1, 1]\nr = [1, 1]\n"
      "[disturbance]\nslope = 0.08\n[reference]\nposition = 0.0\n";
  const scenario::Scenario sc = scenario::Parse(text, "<slope>");
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_FALSE(r.closed_loop->fell);
  const Params& p = sc.run.plant.robot;
  const double alpha = 0.08, M = p.m_ch + 2 * p.m_w;
  const double lean = alpha + std::asin(p.r_w * M * std::sin(alpha) / (p.m_ch * p.h));
  const sim::Sample& last = r.samples.back();
  EXPECT_NEAR(last.x.gamma(), lean, 1e-4);
  EXPECT_NEAR(last.input.tau1 + last.input.tau2, p.r_w * M * p.g * std::sin(alpha), 1e-3);
  EXPECT_NEAR(last.loop->xi, 0.0, 1e-3);
}

// Without friction or loads the motors' work is the only work: E_drawn(t) = E(t) - E(0).
TEST(ClosedLoop, ActuatorEnergyEqualsTheMechanicalEnergyChange) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / "balance_pid.toml",
                                               std::vector<std::string>{"simulation.duration=3"});
  ASSERT_EQ(sc.run.plant.robot.b_axle, 0);
  const sim::SimulationResult r = scenario::Simulate(sc);
  const double e0 = r.samples.front().energy.total();
  for (const sim::Sample& s : r.samples)
    EXPECT_NEAR(s.loop->energy_drawn, s.energy.total() - e0, 1e-7 * std::max(1.0, std::abs(e0)))
        << s.t;
}

// A push at the centre of mass moves the robot forward; it recovers and returns (integral
// action on position).
TEST(Disturbance, PushIsRejected) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / "disturbances.toml");
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_FALSE(r.closed_loop->fell);
  double before = 0, peak = 0;
  for (const sim::Sample& s : r.samples) {
    if (s.t < 3.0) before = s.loop->xi;
    if (s.t > 3.0 && s.t < 6.0) peak = std::max(peak, s.loop->xi - before);
  }
  EXPECT_GT(peak, 0.05);
  EXPECT_LT(std::abs(r.samples.back().loop->xi), 0.05);
}

// Pure pursuit around a closed square with the estimator's dead reckoning: every corner is
// passed, and the robot stops near the end (which is also the start).
TEST(Reference, WaypointPathIsFollowedAndEnds) {
  const scenario::Scenario sc = scenario::Load(ExamplesDir() / "path_waypoints.toml");
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_FALSE(r.closed_loop->fell);
  for (const auto& [wx, wy] : sc.run.loop->reference.waypoints) {
    double nearest = 1e9;
    for (const sim::Sample& s : r.samples)
      nearest = std::min(nearest, std::hypot(s.x.x() - wx, s.x.y() - wy));
    EXPECT_LT(nearest, 0.3) << "waypoint (" << wx << ", " << wy << ")";
  }
  const sim::Sample& last = r.samples.back();
  EXPECT_LT(std::hypot(last.x.x(), last.x.y()), 0.15);
  EXPECT_LT(std::abs(last.x.u()), 0.01);
  EXPECT_EQ(last.loop->ref.u, 0.0);  // arrived
}

// ---- the closed loop with a controller of the caller's ----

// The cascade PID's balance loop written against the public Controller interface: half of
// kp gamma + kd gamma' on each wheel.
class PitchPd : public control::Controller {
 public:
  PitchPd(double kp, double kd) : kp_(kp), kd_(kd) {}
  InputValues Compute(double, const State& x, const control::ReferenceValues&) override {
    ++ticks;
    const double tau = 0.5 * (kp_ * x.gamma() + kd_ * x.gamma_dot());
    return {tau, tau};
  }
  long ticks = 0;

 private:
  double kp_, kd_;
};

// With only the balance gains set, the built-in PID commands what PitchPd commands (its other
// terms add exact zeros), so the user's controller in the same sampled-data loop (sensors,
// Kalman filter, delay, torque limit) must reproduce the built-in run to the bit.
TEST(ClosedLoop, UserControllerReproducesTheBuiltInLaw) {
  sim::RunSpec run = scenario::Load(ExamplesDir() / "balance_pid.toml").run;
  run.solver.duration = 3;
  run.loop->controller.pid = {.balance_kp = 40, .balance_kd = 4};
  const sim::SimulationResult builtin = sim::Simulate(run);
  PitchPd pd(40, 4);
  const sim::SimulationResult user = sim::SimulateClosedLoop(run, pd);
  ASSERT_TRUE(builtin.ok() && user.ok());
  ASSERT_FALSE(builtin.closed_loop->fell);
  EXPECT_EQ(pd.ticks, builtin.closed_loop->ticks);
  EXPECT_GT(builtin.closed_loop->saturation_time, 0);  // the torque limit acts
  ASSERT_EQ(user.samples.size(), builtin.samples.size());
  const auto signals = sim::Signals(false, true);
  for (std::size_t k = 0; k < user.samples.size(); ++k) {
    for (const sim::Signal& sig : signals) {
      const double a = sig.get(user.samples[k]), b = sig.get(builtin.samples[k]);
      ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << sig.name << " at t = " << user.samples[k].t;
    }
  }
}

// A user's estimator gets the readings of the scenario's sensors; one that reports the state
// it is told at construction (here: upright at rest, whatever happens) makes the controller
// blind, and the robot released at 0.2 rad falls, where the built-in Kalman filter balances it.
TEST(ClosedLoop, UserEstimatorIsWhatTheControllerSees) {
  struct Frozen : estimation::Estimator {
    void OnImu(const estimation::ImuReading&) override { ++imu; }
    void OnEncoders(const estimation::EncoderReading&) override { ++encoders; }
    State Estimate() const override { return State(); }
    long imu = 0, encoders = 0;
  };
  sim::RunSpec run = scenario::Load(ExamplesDir() / "balance_pid.toml").run;
  run.solver.duration = 2;
  const std::unique_ptr<control::Controller> pid = sim::MakeLoopController(run);
  Frozen frozen;
  const sim::SimulationResult r = sim::SimulateClosedLoop(run, *pid, &frozen);
  EXPECT_TRUE(r.closed_loop->fell);
  EXPECT_FALSE(sim::Simulate(run).closed_loop->fell);
  // 500 Hz sensors until the fall: every reading was delivered.
  EXPECT_NEAR(static_cast<double>(frozen.imu), 500 * r.closed_loop->fall_time, 2);
  EXPECT_EQ(frozen.imu, frozen.encoders);
  EXPECT_EQ(r.samples.back().loop->estimate, State());
}

// ---- errors of the closed-loop tables ----

// Lines 1-5; the cases append tables from line 6 on.
const std::string kLoopBase =
    "[robot]\npreset = \"ghaffari2015\"\n[simulation]\nduration = 1.0\noutput_step = 0.01\n";

TEST(ClosedLoopErrors, NamesTheKeyAndLine) {
  struct Case {
    std::string tables, key, message;
    int line;
  };
  const std::vector<Case> cases = {
      {"[controller]\ntype = \"lqr\"\nq = [1, 1, -10, 1, 0.1, 0.1]\n", "controller.q", "q[2]", 8},
      {"[controller]\ntype = \"lqr\"\nr = [1, 0]\n", "controller.r", "positive definite", 8},
      {"[controller]\ntype = \"lqr\"\nrate = 1\n", "controller.rate", "bandwidth", 8},
      {"[controller]\ntype = \"smc\"\nrate = 2\n", "controller.rate", "unstable pole", 8},
      {"[controller]\ntype = \"place\"\npoles = [-1, -2]\n", "controller.poles", "6 entries", 8},
      {"[controller]\ntype = \"place\"\npoles = [-1, -2, \"-3+1j\", -4, -5, -6]\n",
       "controller.poles", "", 8},
      {"[controller]\ntype = \"pid\"\nbalance_kp = -1\n", "controller.balance_kp", ">= 0", 8},
      {"[controller]\ntype = \"smc\"\nq = [1]\n", "controller.q",
       "not used by controller type 'smc'", 8},
      {"[controller]\ntype = \"lqr\"\nrate = -5\n", "controller.rate", "> 0", 8},
      {"[controller]\ntype = \"lqr\"\noutput = \"voltage\"\n", "controller.output", "[motor]", 8},
      {"[controller]\ntype = \"lqr\"\n[estimator]\ntype = \"kalman\"\n", "estimator.type",
       "needs sensors", 9},
      {"[controller]\ntype = \"lqr\"\n[sensors]\nimu_rate = 0\n", "sensors.imu_rate", "> 0", 9},
      {"[controller]\ntype = \"lqr\"\n[input]\ntau1 = 1\n", "input", "cannot be combined", 8},
      {"[sensors]\nseed = 3\n", "sensors", "needs a [controller]", 6},
      {"[controller]\ntype = \"mpc\"\n", "controller.type", "unknown controller type", 7},
  };
  for (const Case& c : cases) {
    const scenario::ScenarioError e = RunErrorOf(kLoopBase + c.tables, "bad.toml");
    EXPECT_EQ(e.key, c.key) << e.what();
    EXPECT_EQ(e.line, c.line) << e.what();
    EXPECT_CONTAINS(e.what(), c.message);
    EXPECT_CONTAINS(e.what(), "bad.toml");
  }
}

}  // namespace
}  // namespace twip
