// Reading scenario files: the examples field by field, the defaults of what a file leaves out,
// number and angle forms, [motor] tables and series CSV files.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/files.hpp"
#include "support/robots.hpp"
#include "support/scenario.hpp"
#include "twip/common/text.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

// ---------------------------------------------------------------------------------------------
// The examples

TEST(Scenario, Table6ExampleMatchesThePaper) {
  const std::filesystem::path path = ExamplesDir() / "ghaffari2015_table6.toml";
  const scenario::Scenario s = scenario::Load(path);
  EXPECT_EQ(s.source, path.string());
  EXPECT_EQ(s.name, "table6-open-loop");
  EXPECT_EQ(s.description, "Ghaffari et al. (2015), Table 6: free response");
  EXPECT_EQ(s.preset, "ghaffari2015");
  // Table 5.
  EXPECT_EQ(s.run.plant.robot.m_ch, 3.99);
  EXPECT_EQ(s.run.plant.robot.m_w, 1.064);
  EXPECT_EQ(s.run.plant.robot.I_xx, 0.068);
  EXPECT_EQ(s.run.plant.robot.I_yy, 0.043);
  EXPECT_EQ(s.run.plant.robot.I_zz, 0.044);
  EXPECT_EQ(s.run.plant.robot.I1w, 0.009);
  EXPECT_EQ(s.run.plant.robot.I2w, 0.043);
  EXPECT_EQ(s.run.plant.robot.r_w, 0.3);
  EXPECT_EQ(s.run.plant.robot.l, 0.2);
  EXPECT_EQ(s.run.plant.robot.h, 0.2);
  EXPECT_EQ(s.run.plant.robot.g, 9.81);
  EXPECT_EQ(s.run.plant.variant, Variant::kModified);
  // Table 6.
  EXPECT_EQ(s.run.initial.x(), 0.0);
  EXPECT_EQ(s.run.initial.y(), 0.0);
  EXPECT_EQ(s.run.initial.theta(), 0.0);
  EXPECT_EQ(s.run.initial.gamma(), M_PI / 2);
  EXPECT_EQ(s.run.initial.phi1(), 0.0);
  EXPECT_EQ(s.run.initial.phi2(), 0.0);
  EXPECT_EQ(s.run.initial.u(), 4.0);
  EXPECT_EQ(s.run.initial.theta_dot(), M_PI / 5);
  EXPECT_EQ(s.run.initial.gamma_dot(), M_PI / 10);
  EXPECT_TRUE(s.run.initial == Table6InitialState());  // where the benchmarks and peers start
  EXPECT_EQ(s.run.solver.duration, 100.0);
  EXPECT_EQ(s.run.solver.output_step, 0.01);
  EXPECT_EQ(s.run.solver.method, numerics::Method::kDormandPrince54);
  EXPECT_EQ(s.run.solver.rtol, 1e-10);
  EXPECT_EQ(s.run.solver.atol, 1e-12);
  EXPECT_EQ(s.run.solver.Step(), 1e-3);
  EXPECT_EQ(s.run.solver.MaxStep(), 0.01);
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kConstant);
  EXPECT_EQ(s.run.input.signal.value1, 0.0);
  EXPECT_EQ(s.run.input.signal.value2, 0.0);
  EXPECT_FALSE(s.run.events.pitch_limit.has_value());
  EXPECT_TRUE(s.run.events.floor_contact);
  EXPECT_EQ(s.run.checks.friction_coefficient, 1.0);
}

TEST(Scenario, DefaultTextIsTheTable6Example) {
  EXPECT_EQ(scenario::DefaultText(), ReadFile(ExamplesDir() / "ghaffari2015_table6.toml"));
  const scenario::Scenario def = scenario::Parse(scenario::DefaultText(), "<built-in>");
  EXPECT_EQ(def.source, "<built-in>");
  ExpectSame(def, scenario::Load(ExamplesDir() / "ghaffari2015_table6.toml"));
}

TEST(Scenario, StepExample) {
  const scenario::Scenario s = scenario::Load(ExamplesDir() / "step_torque.toml");
  EXPECT_EQ(s.run.solver.method, numerics::Method::kRk4);
  EXPECT_EQ(s.run.initial.gamma(), M_PI);
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kStep);
  EXPECT_EQ(s.run.input.quantity, InputQuantity::kTorque);
  EXPECT_EQ(s.run.input.signal.t_step, 1.0);
  EXPECT_EQ(s.run.input.signal.value1, 0.2);
  EXPECT_EQ(s.run.input.signal.before2, 0.0);
  EXPECT_EQ(s.run.checks.friction_coefficient, 0.8);
}

TEST(Scenario, SeriesExampleReadsItsCsvNextToIt) {
  const scenario::Scenario s = scenario::Load(ExamplesDir() / "torque_series.toml");
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kSeries);
  EXPECT_FALSE(s.run.input.signal.hold);
  EXPECT_TRUE(s.input_file.is_absolute());
  EXPECT_EQ(s.input_file.filename(), "torque_series.csv");
  ASSERT_EQ(s.run.input.signal.times.size(), 9u);
  EXPECT_EQ(s.run.input.signal.times.back(), 10.5);
  EXPECT_EQ(s.run.input.signal.series1[3], 0.1);
  EXPECT_EQ(s.run.input.signal.series2[3], 0.3);
  EXPECT_EQ(s.run.plant.variant, Variant::kModified);  // no [model]: the default
}

TEST(Scenario, SeriesCsvWithUnitsCommentsAndHold) {
  const scenario::Scenario s = scenario::Load(ScenarioDataDir() / "series_hold.toml");
  EXPECT_TRUE(s.run.input.signal.hold);
  EXPECT_EQ(s.run.input.signal.times, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(s.run.input.signal.series1, (std::vector<double>{0, 1, 3}));
  EXPECT_EQ(s.run.input.signal.series2, (std::vector<double>{0, -1, -3}));
}

// ---------------------------------------------------------------------------------------------
// Defaults and the forms of values

TEST(Scenario, Defaults) {
  const scenario::Scenario s = scenario::Parse(kBase, "<string>");
  EXPECT_EQ(s.source, "<string>");
  EXPECT_EQ(s.name, "scenario");
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.run.plant.variant, Variant::kModified);
  EXPECT_EQ(s.run.initial, State());
  EXPECT_EQ(s.run.solver.method, numerics::Method::kDormandPrince54);
  EXPECT_EQ(s.run.solver.Step(), 1e-3);
  EXPECT_EQ(s.run.solver.rtol, 1e-10);
  EXPECT_EQ(s.run.solver.atol, 1e-12);
  EXPECT_EQ(s.run.solver.MaxStep(), 0.01);  // output_step
  EXPECT_FALSE(s.run.plant.motor.has_value());
  EXPECT_EQ(s.motor_preset, "");
  EXPECT_EQ(s.run.input.quantity, InputQuantity::kTorque);
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kConstant);
  EXPECT_EQ(s.run.input.signal.value1, 0.0);
  EXPECT_EQ(s.run.input.signal.value2, 0.0);
  EXPECT_FALSE(s.run.events.pitch_limit.has_value());
  EXPECT_TRUE(s.run.events.floor_contact);
  EXPECT_EQ(s.run.checks.friction_coefficient, 1.0);
  EXPECT_EQ(scenario::Parse(kBase, "runs/my_case.toml").name, "my_case");
  // The default step never exceeds a finer output step, so rk4 stays valid without a step.
  const scenario::Scenario fine =
      ParseText(kBase + "integrator = \"rk4\"\n", {"simulation.output_step=2e-4"});
  EXPECT_EQ(fine.run.solver.Step(), 2e-4);
}

TEST(Scenario, IntegersAcceptedForFloats) {
  const scenario::Scenario s = ParseText(
      "[robot]\npreset = \"ghaffari2015\"\nm_ch = 4\n[simulation]\nduration = 100\n"
      "output_step = 1\nmax_step = 1\n[initial]\nu = 2\n[input]\ntau1 = 1\n");
  EXPECT_EQ(s.run.plant.robot.m_ch, 4.0);
  EXPECT_EQ(s.run.solver.duration, 100.0);
  EXPECT_EQ(s.run.solver.output_step, 1.0);
  EXPECT_EQ(s.run.initial.u(), 2.0);
  EXPECT_EQ(s.run.input.signal.value1, 1.0);
}

TEST(Scenario, InlineTablesAndDottedKeysAreTables) {
  const scenario::Scenario s = ParseText(
      "robot = { preset = \"ghaffari2015\", m_w = 1.5 }\n"
      "simulation.duration = 3\nsimulation.output_step = 0.5\n");
  EXPECT_EQ(s.run.plant.robot.m_w, 1.5);
  EXPECT_EQ(s.run.solver.duration, 3.0);
}

TEST(Scenario, PiExpressions) {
  EXPECT_EQ(common::ParsePiExpression("pi"), M_PI);
  EXPECT_EQ(common::ParsePiExpression("pi/5"), M_PI / 5);
  EXPECT_EQ(common::ParsePiExpression("pi/2"), M_PI / 2);
  EXPECT_EQ(common::ParsePiExpression("pi/10"), M_PI / 10);
  EXPECT_EQ(common::ParsePiExpression("-pi/2"), -M_PI / 2);
  EXPECT_EQ(common::ParsePiExpression("-3*pi/4"), -3 * M_PI / 4);
  EXPECT_EQ(common::ParsePiExpression("3*pi/4"), 3 * M_PI / 4);
  EXPECT_EQ(common::ParsePiExpression("2*pi"), 2 * M_PI);
  EXPECT_EQ(common::ParsePiExpression("0.5*pi"), 0.5 * M_PI);
  EXPECT_EQ(common::ParsePiExpression(" 3 * pi / 4 "), 3 * M_PI / 4);
  EXPECT_EQ(common::ParsePiExpression("pi/2.5"), M_PI / 2.5);
  EXPECT_EQ(common::ParsePiExpression("1e-1*pi"), 1e-1 * M_PI);
  for (const char* bad : {"",       "p",      "pie",   "pi/",    "pi/0",   "2pi",     "pi*2",
                          "--pi",   "+pi",    "3*-pi", "-3*-pi", "pi/-2",  "x*pi",    "pi/2/3",
                          "inf*pi", "nan*pi", "1.5",   "pi/inf", "pi/nan", "pi/1e999"}) {
    EXPECT_FALSE(common::ParsePiExpression(bad).has_value()) << bad;
  }
  // In a file: angles, rates and pitch_limit.
  const scenario::Scenario s =
      ParseText(kBase +
                "[initial]\ntheta = \"-pi\"\ngamma = \"pi/2\"\nphi1 = \"2*pi\"\n"
                "phi2 = \"pi/3\"\ntheta_dot = \"pi/5\"\ngamma_dot = \"pi/10\"\n"
                "[events]\npitch_limit = \"pi/3\"\n");
  EXPECT_EQ(s.run.initial.theta(), -M_PI);
  EXPECT_EQ(s.run.initial.gamma(), M_PI / 2);
  EXPECT_EQ(s.run.initial.phi1(), 2 * M_PI);
  EXPECT_EQ(s.run.initial.phi2(), M_PI / 3);
  EXPECT_EQ(s.run.initial.theta_dot(), M_PI / 5);
  EXPECT_EQ(s.run.initial.gamma_dot(), M_PI / 10);
  EXPECT_EQ(s.run.events.pitch_limit, M_PI / 3);
}

// ---------------------------------------------------------------------------------------------
// [motor] and voltage inputs

TEST(ScenarioMotor, VoltageStepExample) {
  const scenario::Scenario s = scenario::Load(ExamplesDir() / "appendix_a_voltage_step.toml");
  EXPECT_EQ(s.preset, "appendix-a");
  EXPECT_EQ(s.motor_preset, "appendix-a");
  ASSERT_TRUE(s.run.plant.motor.has_value());
  EXPECT_EQ(s.run.plant.motor->L, tab1::L);
  EXPECT_EQ(s.run.plant.motor->R, tab1::R);
  EXPECT_EQ(s.run.plant.motor->K_t, tab1::K_t);
  EXPECT_EQ(s.run.plant.motor->K_e, tab1::K_e);
  EXPECT_EQ(s.run.plant.motor->n1, 30.0);
  // Table 1 gives no supply limit; the back-EMF acts as (A1) prints it.
  EXPECT_EQ(s.run.plant.motor->V_max, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.run.plant.motor->back_emf_side, drive::BackEmfSide::kWheelSide);
  // The motors do not change the mechanics: J_rotor = n1^2 J_m stays the robot preset's.
  EXPECT_EQ(s.run.plant.robot.J_rotor, RobotA().J_rotor);
  EXPECT_EQ(s.run.initial.gamma(), 0.01);
  EXPECT_EQ(s.run.solver.duration, 1.0);
  EXPECT_EQ(s.run.events.pitch_limit, 1.0);
  EXPECT_EQ(s.run.input.quantity, InputQuantity::kVoltage);
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kStep);
  EXPECT_EQ(s.run.input.signal.t_step, 0.1);
  EXPECT_EQ(s.run.input.signal.before1, 0.0);
  EXPECT_EQ(s.run.input.signal.before2, 0.0);
  EXPECT_EQ(s.run.input.signal.value1, 1.0);
  EXPECT_EQ(s.run.input.signal.value2, 1.0);

  const scenario::Scenario n = scenario::Load(ExamplesDir() / "nxtway_gs.toml");
  ASSERT_TRUE(n.run.plant.motor.has_value());
  EXPECT_EQ(n.run.plant.motor->L, 0.0);  // Yamamoto neglects it: the 9-state plant
  EXPECT_EQ(n.run.plant.motor->R, 6.69);
  EXPECT_EQ(n.run.plant.motor->K_e, 0.468);
  EXPECT_EQ(n.run.input.signal.value1, 3.0);
  EXPECT_EQ(n.run.input.signal.value2, 2.0);
}

TEST(ScenarioMotor, VoltageSeriesCsv) {
  const scenario::Scenario s = scenario::Load(ScenarioDataDir() / "series_voltage.toml");
  EXPECT_EQ(s.run.input.quantity, InputQuantity::kVoltage);
  EXPECT_TRUE(s.run.input.signal.hold);
  EXPECT_EQ(s.run.input.signal.times, (std::vector<double>{0, 0.2, 0.4}));
  EXPECT_EQ(s.run.input.signal.series1, (std::vector<double>{0, 1.5, 3}));
  EXPECT_EQ(s.run.input.signal.series2, (std::vector<double>{0, -1.5, 0.5}));
  EXPECT_EQ(s.run.plant.motor->V_max, 2.5);
  EXPECT_EQ(s.run.plant.motor->L, 2e-3);
  EXPECT_EQ(s.run.plant.motor->back_emf_side, drive::BackEmfSide::kWheelSide);
  // A torque CSV under a voltage input: the header names the voltage channels.
  const scenario::ScenarioError e =
      ParseErrorOf(kBase +
                       "[motor]\npreset = \"nxtway-gs\"\n[input]\nquantity = \"voltage\"\n"
                       "type = \"series\"\nfile = \"series_ok.csv\"\n",
                   {}, "t.toml", ScenarioDataDir());
  // Line 3 holds the header (after a comment and a blank line).
  ExpectAt(e, (ScenarioDataDir() / "series_ok.csv").lexically_normal().string(), 3, "input.file");
  EXPECT_CONTAINS(e.what(),
                  "header must be 't,V1,V2' (units in brackets allowed, e.g. "
                  "'t[s],V1[V],V2[V]')");
  const scenario::ScenarioError missing =
      ParseErrorOf(kBase +
                       "[motor]\npreset = \"nxtway-gs\"\n[input]\nquantity = \"voltage\"\n"
                       "type = \"series\"\nfile = \"nope.csv\"\n",
                   {}, "t.toml", ScenarioDataDir());
  ExpectAt(missing, "t.toml", 11, "input.file");
  EXPECT_CONTAINS(missing.what(), "cannot open voltage series 'nope.csv'");
}

}  // namespace
}  // namespace twip
