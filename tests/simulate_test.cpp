// Whole-run checks of the simulator on the paper's scenarios: conservation laws, the CM's energy
// balance, events, and agreement between integrators; and the voltage-driven runs of the
// appendix-A motors: the same integration as a direct SolveOde, the energy balance with the
// motors, saturation, and the L -> 0 limit.
#include "twip/sim/simulate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <unsupported/Eigen/AutoDiff>  // after Eigen/Core, which it needs

#include "support/files.hpp"
#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "twip/analysis/compare.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/io/output.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

scenario::Scenario Table6(std::vector<std::string> sets = {}) {
  return scenario::Parse(scenario::DefaultText(), "<built-in>", sets);
}

// The conservation requirement: unforced, frictionless MM, 100 s, adaptive integrator,
// total energy constant to 1e-8 relative (the default tolerances are rtol 1e-10, atol 1e-12).
TEST(Simulate, ModifiedModelConservesEnergyOver100s) {
  const scenario::Scenario sc = Table6({"model.variant=modified", "simulation.integrator=dopri5"});
  ASSERT_DOUBLE_EQ(sc.run.solver.duration, 100.0);
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_EQ(r.status, numerics::OdeStatus::kCompleted) << r.message;
  EXPECT_NEAR(r.samples.back().t, 100.0, 1e-12);
  EXPECT_LT(r.max_energy_drift, 1e-8);
  RecordProperty("max_energy_drift", std::to_string(r.max_energy_drift));
}

// The CM is not a conservative system: along its solutions
//   dE/dt = m_ch h sin(gamma) theta_dot^2 u
// (the power of the term it drops). Integrate that power with the trapezoidal rule on a 1 ms
// grid (error ~ dt^2 |E'''| T / 12 ~ 1e-6 J) and compare with the energy change the simulator
// reports.
TEST(Simulate, ConventionalModelEnergyChangeEqualsPowerOfDroppedTerm) {
  const scenario::Scenario sc = Table6(
      {"model.variant=conventional", "simulation.duration=10", "simulation.output_step=0.001"});
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_TRUE(r.ok());
  const Params& p = sc.run.plant.robot;
  auto power = [&](const sim::Sample& s) {
    return p.m_ch * p.h * std::sin(s.x.gamma()) * s.x.theta_dot() * s.x.theta_dot() * s.x.u();
  };
  double work = 0;
  double max_gap = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const sim::Sample& a = r.samples[i - 1];
    const sim::Sample& b = r.samples[i];
    work += 0.5 * (power(a) + power(b)) * (b.t - a.t);
    const double dE = b.energy.total() - r.samples.front().energy.total();
    max_gap = std::max(max_gap, std::abs(dE - work));
  }
  const double dE_end = r.samples.back().energy.total() - r.samples.front().energy.total();
  EXPECT_GT(std::abs(dE_end), 1e-2);  // the CM's drift is real, not round-off
  EXPECT_LT(max_gap, 1e-5);
}

// Fig. 4 of the paper: with Table 6's initial state the CM moves on a circle, the MM on a
// different path. Measured by the best-fit circle of each path over 100 s.
TEST(Simulate, Table6ConventionalPathIsACircleAndModifiedIsNot) {
  scenario::Scenario mm = Table6();
  scenario::Scenario cm = mm;
  mm.run.plant.variant = Variant::kModified;
  cm.run.plant.variant = Variant::kConventional;
  const analysis::RunComparison c =
      analysis::CompareRuns(scenario::Simulate(mm), scenario::Simulate(cm));
  ASSERT_GT(c.samples, 1000u);
  const analysis::CircleFit& fm = c.path_a;
  const analysis::CircleFit& fc = c.path_b;
  // Measured: CM radius 5.31 m, max off-circle 0.025 m (0.5 %); MM best circle 2.54 m with RMS
  // off-circle 0.22 m (8.6 %): a precessing rosette filling an annulus about 1 m wide.
  EXPECT_LT(fc.max_residual / fc.radius, 0.01) << "CM radius " << fc.radius;
  EXPECT_GT(fm.rms_residual / fm.radius, 0.05) << "MM radius " << fm.radius;
  EXPECT_GT(fc.radius / fm.radius, 1.5);
  EXPECT_GT(c.max_distance, 5.0);
}

// RK4 and DOPRI5 at tight tolerance agree on the Table 6 case over 10 s, and the RK4 error
// falls at least as h^4.
TEST(Simulate, FixedStepRk4ConvergesToAdaptiveSolution) {
  const std::vector<std::string> common{"simulation.duration=10", "simulation.output_step=0.5"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.end(), common.begin(), common.end());
    return scenario::Simulate(Table6(extra));
  };
  const sim::SimulationResult ref = with({"simulation.rtol=1e-13", "simulation.atol=1e-14"});
  const sim::SimulationResult a = with({"simulation.integrator=rk4", "simulation.step=0.004"});
  const sim::SimulationResult b = with({"simulation.integrator=rk4", "simulation.step=0.002"});
  ASSERT_EQ(ref.samples.size(), a.samples.size());
  const double ea = (a.samples.back().x - ref.samples.back().x).norm();
  const double eb = (b.samples.back().x - ref.samples.back().x).norm();
  EXPECT_LT(eb, 1e-5);
  // At least fourth order. Measured ratios on this case are 33-38 for h from 8 ms to 0.5 ms (the
  // h^4 error constant is small here, so the h^5 term shows); ode_test checks exactly 16.
  EXPECT_GT(ea / eb, 14.0);
  EXPECT_LT(ea / eb, 45.0);
}

// Upright robot with a small pitch and no torque falls; the terminal event fires exactly when
// |gamma| reaches the limit, and the run ends there normally.
TEST(Simulate, PitchLimitEventEndsTheRun) {
  const scenario::Scenario sc =
      Table6({"initial.gamma=0.05", "initial.u=0", "initial.theta_dot=0", "initial.gamma_dot=0",
              "events.pitch_limit=0.5", "simulation.duration=10"});
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_EQ(r.status, numerics::OdeStatus::kTerminalEvent);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].name, "pitch_limit");
  EXPECT_NEAR(r.samples.back().x.gamma(), 0.5, 1e-9);
  EXPECT_NEAR(r.samples.back().t, r.events[0].t, 0);
  EXPECT_LT(r.events[0].t, 10.0);
  // Linearised about upright, gamma(t) = gamma0 cosh(lambda t), so 0.05 -> 0.5 takes
  // acosh(10)/lambda; sin(gamma) < gamma makes the real fall slightly slower (allow 30%).
  const Params& p = sc.run.plant.robot;
  const double m_u = p.m_ch + 2 * p.m_w + 2 * p.I1w / (p.r_w * p.r_w);
  const double J = p.I_yy + p.m_ch * p.h * p.h;
  const double mh = p.m_ch * p.h;
  const double lambda = std::sqrt(mh * p.g * m_u / (m_u * J - mh * mh));
  EXPECT_NEAR(r.events[0].t, std::acosh(10.0) / lambda, 0.3 * std::acosh(10.0) / lambda);
}

TEST(Simulate, FloorContactEventWhenTheChassisIsLongerThanTheWheelRadius) {
  const scenario::Scenario sc =
      Table6({"robot.chassis_extent=0.5", "initial.gamma=0.05", "initial.u=0",
              "initial.theta_dot=0", "initial.gamma_dot=0", "simulation.duration=10"});
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_EQ(r.status, numerics::OdeStatus::kTerminalEvent);
  EXPECT_EQ(r.events.at(0).name, "floor_contact");
  // r_w + L cos(gamma) = 0  ->  gamma = acos(-0.3 / 0.5).
  EXPECT_NEAR(r.samples.back().x.gamma(), std::acos(-0.6), 1e-9);
}

// Table 6 at 4 m/s with a 0.2 m half-track spins the robot hard: the summary must say where the
// no-slip assumption needs more friction than the configured mu.
TEST(Simulate, WarnsWhenNoSlipNeedsMoreFriction) {
  const sim::SimulationResult r =
      scenario::Simulate(Table6({"checks.friction_coefficient=0.01", "simulation.duration=5"}));
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("friction"), std::string::npos);
  EXPECT_GT(r.max_mu_required, 0.01);
}

// Output grid values are sampled from the dense output: a finer grid does not move the values
// at the shared times.
TEST(Simulate, OutputGridDoesNotChangeTheSolution) {
  const sim::SimulationResult a =
      scenario::Simulate(Table6({"simulation.duration=5", "simulation.output_step=0.5"}));
  const sim::SimulationResult b = scenario::Simulate(
      Table6({"simulation.duration=5", "simulation.output_step=0.1", "simulation.max_step=0.5"}));
  ASSERT_EQ(a.samples.size(), 11u);
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].x, b.samples[5 * i].x) << "t = " << a.samples[i].t;
  }
}

// ---------------------------------------------------------------------------------------------
// Voltage-driven runs

scenario::Scenario VoltageStep(std::vector<std::string> sets = {}) {
  return scenario::Load(ExamplesDir() / "appendix_a_voltage_step.toml", sets);
}

// The simulator's voltage-driven run is exactly a SolveOde of drive::CalcDrivenTimeDerivatives
// under the scenario's voltages, with the same options, output grid and breakpoints: every
// state and current agrees bit for bit. Events are switched off on both sides (they only end a
// run). N = 11 (appendix-a, L > 0) and N = 9 (nxtway-gs, L = 0).
template <int N>
void ExpectSameAsDirectIntegration(scenario::Scenario sc) {
  sc.run.events.pitch_limit.reset();
  sc.run.events.floor_contact = false;
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_EQ(r.status, numerics::OdeStatus::kCompleted) << r.message;
  ASSERT_TRUE(r.motor.has_value());

  using V = numerics::Vec<N>;
  const Params& p = sc.run.plant.robot;
  const drive::MotorParams& m = *sc.run.plant.motor;
  ASSERT_EQ(drive::DrivenStateSize(m), N);
  auto rhs = [&](double t, const V& x, V& dx) {
    const InputValues v = sc.run.input.signal.At(t);
    dx = drive::CalcDrivenTimeDerivatives<double, N>(p, m, sc.run.plant.variant, x, {v.ch1, v.ch2});
  };
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kDormandPrince54;
  opt.step = sc.run.solver.Step();
  opt.rtol = sc.run.solver.rtol;
  opt.atol = sc.run.solver.atol;
  opt.max_step = sc.run.solver.MaxStep();
  std::vector<double> grid;
  for (int k = 0; k * sc.run.solver.output_step <= sc.run.solver.duration * (1 + 1e-12); ++k) {
    grid.push_back(std::min(sc.run.solver.duration, k * sc.run.solver.output_step));
  }
  V x0 = V::Zero();  // currents start at 0 A
  x0.template head<kStateSize>() = sc.run.initial;
  std::vector<V> xs;
  const numerics::OdeResult<N> ode = numerics::SolveOde<N>(
      rhs, 0.0, sc.run.solver.duration, x0, opt, grid, [&](double, const V& x) { xs.push_back(x); },
      std::span<const numerics::OdeEvent<N>>{},
      sc.run.input.signal.Breakpoints(0.0, sc.run.solver.duration));
  ASSERT_EQ(ode.status, numerics::OdeStatus::kCompleted);
  ASSERT_EQ(r.samples.size(), xs.size());
  EXPECT_EQ(r.stats.steps_accepted, ode.stats.steps_accepted);
  EXPECT_EQ(r.stats.rhs_evaluations, ode.stats.rhs_evaluations);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const sim::Sample& s = r.samples[k];
    EXPECT_EQ(s.t, grid[k]);
    EXPECT_EQ(s.x, State(xs[k].template head<kStateSize>())) << "t = " << s.t;
    const drive::MotorOutputs o = drive::CalcMotorOutputs<N>(
        p, m, xs[k], {sc.run.input.signal.At(s.t).ch1, sc.run.input.signal.At(s.t).ch2});
    EXPECT_EQ(s.motor->i1, o.i1) << "t = " << s.t;
    EXPECT_EQ(s.motor->i2, o.i2) << "t = " << s.t;
    if constexpr (N == drive::kDrivenStateSize) {
      EXPECT_EQ(s.motor->i1, xs[k][drive::kI1]);
    }
    EXPECT_EQ(s.input.tau1, o.tau1);  // the torque column is what the motors applied
  }
}

TEST(SimulateVoltage, MatchesADirectIntegrationBitForBit) {
  {
    SCOPED_TRACE("appendix-a, 11 states");
    ExpectSameAsDirectIntegration<drive::kDrivenStateSize>(
        VoltageStep({"simulation.duration=0.4"}));
  }
  {
    SCOPED_TRACE("nxtway-gs, 9 states");
    ExpectSameAsDirectIntegration<kStateSize>(scenario::Load(
        ExamplesDir() / "nxtway_gs.toml", std::vector<std::string>{"simulation.duration=0.4"}));
  }
}

TEST(SimulateVoltage, ExampleRunsAndFallsToThePitchLimit) {
  const scenario::Scenario sc = VoltageStep();
  const sim::SimulationResult r = scenario::Simulate(sc);
  ASSERT_EQ(r.status, numerics::OdeStatus::kTerminalEvent) << r.message;
  EXPECT_EQ(r.events.at(0).name, "pitch_limit");
  EXPECT_NEAR(std::abs(r.samples.back().x.gamma()), 1.0, 1e-9);
  ASSERT_TRUE(r.motor.has_value());
  EXPECT_EQ(r.motor->peak_voltage, 1.0);
  EXPECT_EQ(r.motor->saturation_time, 0.0);  // no supply limit
  // Before the step the motors see 0 V; the first sample after it sees 1 V.
  for (const sim::Sample& s : r.samples) {
    EXPECT_EQ(s.motor->V1, s.t < 0.1 ? 0.0 : 1.0) << "t = " << s.t;
    EXPECT_EQ(s.motor->V2, s.motor->V1);
  }
  // CSV: the mechanical columns, then the 7 motor columns.
  const std::string csv = io::FormatCsv(r);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("t[s],x[m],", 0), 0u);
  EXPECT_NE(header.find(",gamma_wrapped[rad],V1[V],V2[V],i1[A],i2[A],omega_m1[rad/s],"
                        "omega_m2[rad/s],P_el[W]"),
            std::string::npos)
      << header;
  EXPECT_EQ(sim::Signals(true).size(), sim::Signals().size() + 7);
  const nlohmann::json j = io::SummaryJson(sc, r);
  EXPECT_EQ(j["scenario"]["input_quantity"], "voltage");
  EXPECT_EQ(j["motor"]["preset"], "appendix-a");
  EXPECT_EQ(j["motor"]["back_emf_side"], "wheel_side");
  EXPECT_EQ(j["motor"]["parameters"]["n1"]["value"], 30.0);
  EXPECT_TRUE(j["motor"]["parameters"]["V_max"]["value"].is_null());  // infinite: no limit
  EXPECT_EQ(j["motor_summary"]["peak_current"], r.motor->peak_current);
  EXPECT_EQ(j["motor_summary"]["time_in_voltage_saturation"], 0.0);
  EXPECT_NE(
      j["energy"]["max_relative_drift_meaning"].get<std::string>().find("mechanical energy change"),
      std::string::npos);
}

// The motors never change the mechanics: a [motor] table with torque inputs gives the very same
// run as without it, and no motor columns.
TEST(SimulateVoltage, MotorTableIsIgnoredForTorqueInputs) {
  const std::vector<std::string> common{"simulation.duration=2", "simulation.output_step=0.1"};
  std::vector<std::string> with = common;
  with.push_back("motor.preset=appendix-a");
  const scenario::Scenario a = scenario::Load(ExamplesDir() / "step_torque.toml", common);
  const scenario::Scenario b = scenario::Load(ExamplesDir() / "step_torque.toml", with);
  ASSERT_TRUE(b.run.plant.motor.has_value());
  const sim::SimulationResult ra = scenario::Simulate(a);
  const sim::SimulationResult rb = scenario::Simulate(b);
  EXPECT_FALSE(rb.motor.has_value());
  EXPECT_EQ(io::FormatCsv(ra), io::FormatCsv(rb));
  EXPECT_EQ(io::FormatCsv(rb).find("V1[V]"), std::string::npos);
  EXPECT_FALSE(rb.samples.front().motor.has_value());
}

using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

// The terms of the energy balance of the driven plant at driven state x under voltages v:
//   lhs      = d/dt (E_mech + 1/2 L (i1^2 + i2^2)), exact: the directional derivative of
//              CalcEnergy along x' by forward-mode autodiff, plus L i . di/dt;
//   supplied = sum V_i i_i - R sum i_i^2 - b_axle sum (phi_i' - gamma')^2;
//   emf_gap  = (n1 K_t - K_e) sum i_i (phi_i' - gamma'): the power the wheel-side back-EMF does
//              not account for (mechanical n1 K_t i w against electrical K_e i w).
struct EnergyBalance {
  double lhs, supplied, emf_gap, scale;
};

template <int N>
EnergyBalance BalanceAt(const Params& p, const drive::MotorParams& m,
                        const Eigen::Matrix<double, N, 1>& x, const drive::VoltageInput& v) {
  const Eigen::Matrix<double, N, 1> xd =
      drive::CalcDrivenTimeDerivatives<double, N>(p, m, Variant::kModified, x, v);
  StateT<Dual> q;
  for (int i = 0; i < kStateSize; ++i) q[i] = Dual(x[i], Eigen::Matrix<double, 1, 1>(xd[i]));
  double lhs = CalcEnergy(p, q).total().derivatives()[0];
  if constexpr (N == drive::kDrivenStateSize) {
    lhs += m.L * (x[drive::kI1] * xd[drive::kI1] + x[drive::kI2] * xd[drive::kI2]);
  }
  const drive::MotorOutputs o = drive::CalcMotorOutputs<N>(p, m, x, v);
  const State qs = x.template head<kStateSize>();
  const WheelRatesT<double> w = CalcWheelRates(p, qs);
  const double w1 = w.phi1_dot - qs.gamma_dot(), w2 = w.phi2_dot - qs.gamma_dot();
  const double el = o.V1 * o.i1 + o.V2 * o.i2;
  const double cu = m.R * (o.i1 * o.i1 + o.i2 * o.i2);
  const double fr = p.b_axle * (w1 * w1 + w2 * w2);
  const double gap = (m.n1 * m.K_t - m.K_e) * (o.i1 * w1 + o.i2 * w2);
  return {lhs, el - cu - fr, gap, std::abs(lhs) + std::abs(el) + cu + fr + std::abs(gap)};
}

// Random driven states (pitch, speeds, currents) and voltages, some beyond V_max.
template <int N>
std::vector<std::pair<Eigen::Matrix<double, N, 1>, drive::VoltageInput>> RandomPoints(int n) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<std::pair<Eigen::Matrix<double, N, 1>, drive::VoltageInput>> out;
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
    x[kX] = U(rng);
    x[kTheta] = 3 * U(rng);
    x[kGamma] = 1.2 * U(rng);
    x[kU] = 2 * U(rng);
    x[kThetaDot] = 3 * U(rng);
    x[kGammaDot] = 3 * U(rng);
    if constexpr (N == drive::kDrivenStateSize) {
      x[drive::kI1] = 3 * U(rng);
      x[drive::kI2] = 3 * U(rng);
    }
    out.push_back({x, {12 * U(rng), 12 * U(rng)}});
  }
  return out;
}

// With the physical back-EMF (motor_shaft) the motors are lossless converters: the power balance
// closes to round-off at every state, with and without inductance, with axle friction and
// clamped voltages.
TEST(SimulateVoltage, EnergyBalanceIsExactForTheMotorShaftBackEmf) {
  Params p = RobotA();
  p.b_axle = 0.02;
  drive::MotorParams m = MotorA();
  m.back_emf_side = drive::BackEmfSide::kMotorShaft;
  m.V_max = 6;
  double worst = 0;
  for (const auto& [x, v] : RandomPoints<drive::kDrivenStateSize>(200)) {
    const EnergyBalance b = BalanceAt<drive::kDrivenStateSize>(p, m, x, v);
    worst = std::max(worst, std::abs(b.lhs - b.supplied) / b.scale);
  }
  drive::MotorParams m0 = m;
  m0.L = 0;
  for (const auto& [x, v] : RandomPoints<kStateSize>(200)) {
    const EnergyBalance b = BalanceAt<kStateSize>(p, m0, x, v);
    worst = std::max(worst, std::abs(b.lhs - b.supplied) / b.scale);
  }
  // Measured: 7.0e-16 relative to the sum of the magnitudes of the terms.
  EXPECT_LT(worst, 1e-13);
  RecordProperty("max_relative_residual", Sci(worst));
}

// Documented discrepancy (docs/appendix-a-audit.md, item 5): with the back-EMF as (A1) prints it
// (wheel_side, the appendix-a preset), the mechanical power n1 K_t i w of each motor is n1 = 30
// times the electrical power K_e i w its back-EMF absorbs, so the balance misses exactly
// (n1 K_t - K_e) sum i w: the motors create energy.
TEST(SimulateVoltage, EnergyBalanceFailsByTheFactorN1ForTheWheelSideBackEmf) {
  Params p = RobotA();
  p.b_axle = 0.02;
  const drive::MotorParams& m = MotorA();
  ASSERT_EQ(m.back_emf_side, drive::BackEmfSide::kWheelSide);
  EXPECT_EQ(m.n1 * m.K_t / m.K_e, 30.0);  // the factor by which power is not conserved
  double worst = 0, smallest_gap = std::numeric_limits<double>::infinity();
  for (const auto& [x, v] : RandomPoints<drive::kDrivenStateSize>(200)) {
    const EnergyBalance b = BalanceAt<drive::kDrivenStateSize>(p, m, x, v);
    worst = std::max(worst, std::abs(b.lhs - b.supplied - b.emf_gap) / b.scale);
    smallest_gap = std::min(smallest_gap, std::abs(b.emf_gap) / b.scale);
  }
  EXPECT_LT(worst, 1e-13);        // the residual is exactly the gap ...
  EXPECT_GT(smallest_gap, 1e-6);  // ... and the gap is not round-off anywhere
  RecordProperty("max_relative_residual", Sci(worst));
  RecordProperty("smallest_relative_gap", Sci(smallest_gap));
}

// The same balance over a whole simulated run, from the recorded samples alone: the change of
// E_mech + 1/2 L i^2 equals the integral (trapezoidal rule on the output grid) of the electrical
// input minus copper and axle-friction losses. The trapezoidal error, dt^2/12 |P''| T, is largest
// in the current rise after the step (P'' ~ (V^2/R) / (L/R)^2 = 2.8e5 W/s^2 for a few L/R =
// 2.1 ms): ~1.4e-6 J at dt = 0.1 ms, and it falls as dt^2.
TEST(SimulateVoltage, RunEnergyChangeEqualsElectricalWorkMinusLosses) {
  const auto gap_and_work = [](const std::string& dt) {
    const scenario::Scenario sc =
        VoltageStep({"motor.back_emf_side=motor_shaft", "robot.b_axle=0.01",
                     "simulation.duration=0.5", "simulation.output_step=" + dt});
    const sim::SimulationResult r = scenario::Simulate(sc);
    EXPECT_TRUE(r.ok()) << r.message;
    const Params& p = sc.run.plant.robot;
    const drive::MotorParams& m = *sc.run.plant.motor;
    const auto stored = [&](const sim::Sample& s) {
      return s.energy.total() + 0.5 * m.L * (s.motor->i1 * s.motor->i1 + s.motor->i2 * s.motor->i2);
    };
    const auto net_power = [&](const sim::Sample& s) {
      const double w1 = s.wheel_rates.phi1_dot - s.x.gamma_dot();
      const double w2 = s.wheel_rates.phi2_dot - s.x.gamma_dot();
      return s.motor->P1 + s.motor->P2 -
             m.R * (s.motor->i1 * s.motor->i1 + s.motor->i2 * s.motor->i2) -
             p.b_axle * (w1 * w1 + w2 * w2);
    };
    double work = 0, electrical = 0, max_gap = 0;
    for (std::size_t k = 1; k < r.samples.size(); ++k) {
      const sim::Sample& a = r.samples[k - 1];
      const sim::Sample& b = r.samples[k];
      work += 0.5 * (net_power(a) + net_power(b)) * (b.t - a.t);
      electrical += 0.5 * (a.motor->P1 + a.motor->P2 + b.motor->P1 + b.motor->P2) * (b.t - a.t);
      max_gap = std::max(max_gap, std::abs(stored(b) - stored(r.samples.front()) - work));
    }
    return std::pair{max_gap, electrical};
  };
  const auto [gap, electrical] = gap_and_work("1e-4");
  const auto [gap_half, electrical_half] = gap_and_work("5e-5");
  // Measured: 0.00973 J of electrical work; gaps 9.3e-7 J and 1.9e-7 J (ratio 4.9).
  EXPECT_GT(electrical, 0.005);  // the motors did real work [J]
  EXPECT_LT(gap, 2e-6);
  EXPECT_GT(gap / gap_half, 3.5);  // second order: discretisation of the check, not the model
  EXPECT_NEAR(electrical_half, electrical, 1e-6);
}

// A 5 V command on a 2 V supply: the motors get exactly 2 V, the run is bit for bit the one
// commanded with 2 V, and the summary reports the time beyond the limit (t_step to the end).
TEST(SimulateVoltage, SaturationClampsTheAppliedVoltage) {
  const std::vector<std::string> sat{"motor.V_max=2", "input.V1=5", "input.V2=5"};
  const std::vector<std::string> at_limit{"motor.V_max=2", "input.V1=2", "input.V2=2"};
  const sim::SimulationResult r = scenario::Simulate(VoltageStep(sat));
  const sim::SimulationResult r2 = scenario::Simulate(VoltageStep(at_limit));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.samples.size(), r2.samples.size());
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const sim::Sample& s = r.samples[k];
    EXPECT_EQ(s.motor->V1, s.t < 0.1 ? 0.0 : 2.0) << "t = " << s.t;
    EXPECT_EQ(s.motor->V2, s.motor->V1);
    EXPECT_EQ(s.x, r2.samples[k].x) << "t = " << s.t;
  }
  const double t_end = r.samples.back().t;
  EXPECT_GT(t_end, 0.2);
  EXPECT_EQ(r.motor->peak_voltage, 2.0);
  EXPECT_NEAR(r.motor->saturation_time, t_end - 0.1, 1e-15);
  EXPECT_EQ(r2.motor->saturation_time, 0.0);  // exactly at the limit is not beyond it
}

// L -> 0: a 1 uH armature (electrical time constant L/R = 1.2 us) follows the algebraic current
// of the L = 0 plant. The states agree to far better than 1e-3 over 0.5 s, and so do the
// currents except at the step instant itself, where the L = 0 current jumps to (V - emf)/R
// while the inductive one is still the pre-step value (it catches up within microseconds).
TEST(SimulateVoltage, SmallInductanceConvergesToTheAlgebraicCurrent) {
  const auto run = [](const std::string& L) {
    scenario::Scenario sc =
        VoltageStep({"motor.L=" + L, "simulation.duration=0.5", "simulation.output_step=0.01"});
    sc.run.events.pitch_limit.reset();
    sc.run.events.floor_contact = false;
    return scenario::Simulate(sc);
  };
  const sim::SimulationResult r0 = run("0");
  const sim::SimulationResult r1 = run("1e-6");
  ASSERT_EQ(r0.status, numerics::OdeStatus::kCompleted) << r0.message;
  ASSERT_EQ(r1.status, numerics::OdeStatus::kCompleted) << r1.message;
  ASSERT_EQ(r0.samples.size(), 51u);
  ASSERT_EQ(r1.samples.size(), 51u);
  double max_state = 0, max_current = 0;
  for (std::size_t k = 0; k < r0.samples.size(); ++k) {
    const sim::Sample& a = r0.samples[k];
    const sim::Sample& b = r1.samples[k];
    max_state = std::max(max_state, (b.x - a.x).cwiseAbs().maxCoeff());
    if (a.t == 0.1) {  // the step instant
      EXPECT_NEAR(a.motor->i1, (1 - a.motor->omega1 / 30 * 0.0569872414) / 0.8013959581, 1e-12);
      EXPECT_LT(std::abs(b.motor->i1), 0.01);
      continue;
    }
    max_current = std::max(
        {max_current, std::abs(b.motor->i1 - a.motor->i1), std::abs(b.motor->i2 - a.motor->i2)});
  }
  // Measured: states within 4.0e-5 (the largest: a wheel angle [rad]), currents within
  // 2.5e-5 A.
  EXPECT_LT(max_state, 1e-3);
  EXPECT_LT(max_current, 1e-3);
  RecordProperty("max_state_difference", Sci(max_state));
  RecordProperty("max_current_difference", Sci(max_current));
}

}  // namespace
}  // namespace twip
