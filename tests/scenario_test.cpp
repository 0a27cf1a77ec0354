// Scenario files: parsing, defaults, --set overrides, the canonical round trip, torque inputs,
// and one test per error kind checking the file, line and key that the error names.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "twip/common/text.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

const std::filesystem::path kRoot = TWIP_SOURCE_DIR;
const std::filesystem::path kExamples = kRoot / "examples";
const std::filesystem::path kData = kRoot / "tests" / "data" / "scenarios";

#define EXPECT_CONTAINS(text, part)                                                   \
  EXPECT_NE(std::string(text).find(part), std::string::npos)                          \
      << "expected to find [" << (part) << "] in [" << (text) << "]"

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Lines 1-5; tests append tables from line 6 on.
const std::string kBase =
    "[robot]\n"
    "preset = \"ghaffari2015\"\n"
    "[simulation]\n"
    "duration = 2.0\n"
    "output_step = 0.01\n";

scenario::Scenario Parse(const std::string& text, std::vector<std::string> sets = {}) {
  return scenario::Parse(text, "t.toml", sets);
}

// The error that parsing `text` throws (a failed expectation if it throws none).
scenario::ScenarioError ErrorOf(const std::string& text, std::vector<std::string> sets = {},
                      std::string_view source = "t.toml",
                      const std::filesystem::path& base_dir = {}) {
  try {
    scenario::Parse(text, source, sets, base_dir);
  } catch (const scenario::ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no scenario::ScenarioError for:\n" << text;
  return scenario::ScenarioError("", -1, "", "");
}

// Checks the location fields, and that what() leads with them and names the key.
void ExpectAt(const scenario::ScenarioError& e, std::string_view file, int line, std::string_view key) {
  EXPECT_EQ(e.file, file) << e.what();
  EXPECT_EQ(e.line, line) << e.what();
  EXPECT_EQ(e.key, key) << e.what();
  const std::string where = file == "--set" ? "--set " + e.override_text
                            : line > 0      ? std::string(file) + ":" + std::to_string(line)
                                            : std::string(file);
  EXPECT_EQ(std::string(e.what()).rfind(where + ": ", 0), 0u) << e.what();
  if (!key.empty()) {
    EXPECT_CONTAINS(e.what(), std::string(key) + ": ");
  }
}

void ExpectSame(const scenario::Scenario& a, const scenario::Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.preset, b.preset);
  for (const ParamField& f : ParamFields()) EXPECT_EQ(a.run.plant.robot.*f.member, b.run.plant.robot.*f.member) << f.name;
  EXPECT_EQ(a.run.plant.variant, b.run.plant.variant);
  for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(a.run.initial[i], b.run.initial[i]) << kStateNames[i];
  EXPECT_EQ(a.run.solver.duration, b.run.solver.duration);
  EXPECT_EQ(a.run.solver.output_step, b.run.solver.output_step);
  EXPECT_EQ(a.run.solver.method, b.run.solver.method);
  EXPECT_EQ(a.run.solver.Step(), b.run.solver.Step());
  EXPECT_EQ(a.run.solver.rtol, b.run.solver.rtol);
  EXPECT_EQ(a.run.solver.atol, b.run.solver.atol);
  EXPECT_EQ(a.run.solver.MaxStep(), b.run.solver.MaxStep());
  EXPECT_EQ(a.motor_preset, b.motor_preset);
  ASSERT_EQ(a.run.plant.motor.has_value(), b.run.plant.motor.has_value());
  if (a.run.plant.motor) {
    for (const drive::MotorParamField& f : drive::MotorParamFields()) {
      EXPECT_EQ((*a.run.plant.motor).*f.member, (*b.run.plant.motor).*f.member) << f.name;
    }
    EXPECT_EQ(a.run.plant.motor->back_emf_side, b.run.plant.motor->back_emf_side);
  }
  EXPECT_EQ(a.run.input.quantity, b.run.input.quantity);
  EXPECT_EQ(a.run.input.signal.kind, b.run.input.signal.kind);
  EXPECT_EQ(a.run.input.signal.value1, b.run.input.signal.value1);
  EXPECT_EQ(a.run.input.signal.value2, b.run.input.signal.value2);
  EXPECT_EQ(a.run.input.signal.before1, b.run.input.signal.before1);
  EXPECT_EQ(a.run.input.signal.before2, b.run.input.signal.before2);
  EXPECT_EQ(a.run.input.signal.t_step, b.run.input.signal.t_step);
  EXPECT_EQ(a.run.input.signal.times, b.run.input.signal.times);
  EXPECT_EQ(a.run.input.signal.series1, b.run.input.signal.series1);
  EXPECT_EQ(a.run.input.signal.series2, b.run.input.signal.series2);
  EXPECT_EQ(a.run.input.signal.hold, b.run.input.signal.hold);
  EXPECT_EQ(a.input_file, b.input_file);
  EXPECT_EQ(a.run.events.pitch_limit, b.run.events.pitch_limit);
  EXPECT_EQ(a.run.events.floor_contact, b.run.events.floor_contact);
  EXPECT_EQ(a.run.checks.friction_coefficient, b.run.checks.friction_coefficient);
}

// ---------------------------------------------------------------------------------------------
// The examples

TEST(Scenario, Table6ExampleMatchesThePaper) {
  const std::filesystem::path path = kExamples / "ghaffari2015_table6.toml";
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
  EXPECT_EQ(scenario::DefaultText(), ReadFile(kExamples / "ghaffari2015_table6.toml"));
  const scenario::Scenario def = scenario::Parse(scenario::DefaultText(), "<built-in>");
  EXPECT_EQ(def.source, "<built-in>");
  ExpectSame(def, scenario::Load(kExamples / "ghaffari2015_table6.toml"));
}

TEST(Scenario, StepExample) {
  const scenario::Scenario s = scenario::Load(kExamples / "step_torque.toml");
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
  const scenario::Scenario s = scenario::Load(kExamples / "torque_series.toml");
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
  const scenario::Scenario s = scenario::Load(kData / "series_hold.toml");
  EXPECT_TRUE(s.run.input.signal.hold);
  EXPECT_EQ(s.run.input.signal.times, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(s.run.input.signal.series1, (std::vector<double>{0, 1, 3}));
  EXPECT_EQ(s.run.input.signal.series2, (std::vector<double>{0, -1, -3}));
}

// ---------------------------------------------------------------------------------------------
// Defaults, types, overrides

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
  const scenario::Scenario fine = Parse(kBase + "integrator = \"rk4\"\n", {"simulation.output_step=2e-4"});
  EXPECT_EQ(fine.run.solver.Step(), 2e-4);
}

TEST(Scenario, IntegersAcceptedForFloats) {
  const scenario::Scenario s = Parse(
      "[robot]\npreset = \"ghaffari2015\"\nm_ch = 4\n[simulation]\nduration = 100\n"
      "output_step = 1\nmax_step = 1\n[initial]\nu = 2\n[input]\ntau1 = 1\n");
  EXPECT_EQ(s.run.plant.robot.m_ch, 4.0);
  EXPECT_EQ(s.run.solver.duration, 100.0);
  EXPECT_EQ(s.run.solver.output_step, 1.0);
  EXPECT_EQ(s.run.initial.u(), 2.0);
  EXPECT_EQ(s.run.input.signal.value1, 1.0);
}

TEST(Scenario, OverrideKinds) {
  const std::string file = kBase + "[model]\nvariant = \"modified\"\n";
  // Bare string.
  EXPECT_EQ(Parse(file, {"model.variant=conventional"}).run.plant.variant, Variant::kConventional);
  // Quoted TOML string, with spaces around '='.
  EXPECT_EQ(Parse(file, {"scenario.name = \"my run\""}).name, "my run");
  // Number.
  EXPECT_EQ(Parse(file, {"robot.m_ch=4.2"}).run.plant.robot.m_ch, 4.2);
  EXPECT_EQ(Parse(file, {"simulation.output_step=0.001"}).run.solver.output_step, 0.001);
  // Bare pi expression.
  EXPECT_EQ(Parse(file, {"initial.gamma=pi/4"}).run.initial.gamma(), M_PI / 4);
  EXPECT_EQ(Parse(file, {"initial.gamma=-3*pi/4"}).run.initial.gamma(), -3 * M_PI / 4);
  // Boolean; creates the missing [events] table.
  EXPECT_FALSE(Parse(file, {"events.floor_contact=false"}).run.events.floor_contact);
  EXPECT_EQ(Parse(file, {"events.pitch_limit=pi/3"}).run.events.pitch_limit, M_PI / 3);
  // Another preset; the file's own parameter overrides still apply on top.
  const scenario::Scenario p =
      Parse("[robot]\npreset = \"ghaffari2015\"\nm_ch = 5\n[simulation]\nduration = 1\n"
            "output_step = 0.01\n",
            {"robot.preset=ghaffari2015-eq14"});
  EXPECT_EQ(p.preset, "ghaffari2015-eq14");
  EXPECT_EQ(p.run.plant.robot.I1w, FindPreset("ghaffari2015-eq14")->params.I1w);
  EXPECT_EQ(p.run.plant.robot.m_ch, 5.0);
  // Several overrides, applied in order: the last one wins.
  EXPECT_EQ(Parse(file, {"robot.m_ch=4", "robot.m_ch=6"}).run.plant.robot.m_ch, 6.0);
  // An override switches the input type and adds its keys.
  const scenario::Scenario step = Parse(file, {"input.type=step", "input.t_step=0.5", "input.tau2=1"});
  EXPECT_EQ(step.run.input.signal.kind, sim::InputSignal::Kind::kStep);
  EXPECT_EQ(step.run.input.signal.t_step, 0.5);
  EXPECT_EQ(step.run.input.signal.value2, 1.0);
  // A series from the command line: its file is not relative to the scenario's directory.
  const std::string csv = (kData / "series_ok.csv").string();
  const scenario::Scenario series = Parse(file, {"input.type=series", "input.file=" + csv});
  EXPECT_EQ(series.run.input.signal.times.size(), 3u);
  EXPECT_EQ(series.input_file, kData / "series_ok.csv");
}

TEST(Scenario, InlineTablesAndDottedKeysAreTables) {
  const scenario::Scenario s = Parse(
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
  for (const char* bad : {"", "p", "pie", "pi/", "pi/0", "2pi", "pi*2", "--pi", "+pi", "3*-pi",
                          "-3*-pi", "pi/-2", "x*pi", "pi/2/3", "inf*pi", "nan*pi", "1.5"}) {
    EXPECT_FALSE(common::ParsePiExpression(bad).has_value()) << bad;
  }
  // In a file: angles, rates and pitch_limit.
  const scenario::Scenario s = Parse(kBase +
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

TEST(Scenario, ToTomlRoundTrip) {
  std::vector<scenario::Scenario> cases = {
      scenario::Load(kExamples / "ghaffari2015_table6.toml"),
      scenario::Load(kExamples / "step_torque.toml"),
      scenario::Load(kExamples / "torque_series.toml"),
      scenario::Load(kData / "series_hold.toml"),
      scenario::Load(kExamples / "appendix_a_voltage_step.toml"),
      scenario::Load(kExamples / "nxtway_gs.toml"),
      scenario::Load(kData / "series_voltage.toml"),
      // A [motor] table with torque inputs is kept too.
      scenario::Load(kExamples / "step_torque.toml",
                   std::vector<std::string>{"motor.preset=appendix-a", "motor.V_max=12",
                                            "motor.back_emf_side=motor_shaft"}),
      scenario::Load(kExamples / "ghaffari2015_table6.toml",
                   std::vector<std::string>{"robot.I1w=0.0123456789", "events.pitch_limit=pi/7",
                                            "scenario.description=\"quote \\\" and\\ttab\"",
                                            "model.variant=conventional", "initial.x=-1e-17",
                                            "simulation.integrator=rk4", "simulation.step=3e-4",
                                            "events.floor_contact=false",
                                            "checks.friction_coefficient=0.35"}),
  };
  for (const scenario::Scenario& s : cases) {
    SCOPED_TRACE(s.source);
    const std::string text = scenario::ToToml(s);
    // Parsed from another directory: the series path is absolute, so it still resolves.
    const scenario::Scenario back = scenario::Parse(text, s.source, {}, "/nonexistent");
    ExpectSame(s, back);
    EXPECT_EQ(scenario::ToToml(back), text);
  }
  EXPECT_EQ(cases.back().description, "quote \" and\ttab");
}

// A template parsed once (sweeps, regions of attraction) gives for any overrides what a fresh
// parse of the text gives: the same scenario (its canonical TOML, which spells out every field,
// [controller] and the rest included) or the same error, also for an error in the text or in a
// fixed override.
TEST(Scenario, TemplateEqualsAFreshParse) {
  const std::string text = ReadFile(kExamples / "balance_lqr.toml");
  const std::string name = "balance_lqr.toml";
  const std::vector<std::string> fixed = {"simulation.duration=3", "estimator.type=true_state",
                                          "sensors.enabled=false"};
  const auto with_fixed = [&](const std::vector<std::string>& o) {
    std::vector<std::string> all = fixed;
    all.insert(all.end(), o.begin(), o.end());
    return all;
  };
  const scenario::Template t(text, name, fixed, kExamples);
  const std::vector<std::vector<std::string>> per_run = {
      {}, {"robot.m_ch=4.5", "initial.gamma=0.3"}, {"controller.q=[1, 1, 20, 1, 0.1, 0.1]"},
      {"model.variant=conventional", "events.pitch_limit=pi/3"}};
  for (const auto& o : per_run) {
    SCOPED_TRACE(o.empty() ? "no per-run override" : o.front());
    EXPECT_EQ(scenario::ToToml(t.With(o)), scenario::ToToml(scenario::Parse(text, name, with_fixed(o), kExamples)));
  }
  // With leaves the template as it was: the first case again after the others.
  EXPECT_EQ(scenario::ToToml(t.With(per_run[0])), scenario::ToToml(scenario::Parse(text, name, fixed, kExamples)));
  EXPECT_NE(scenario::ToToml(t.With(per_run[1])), scenario::ToToml(t.With(per_run[0])));

  const auto error_of = [](const scenario::Template& tt, const std::vector<std::string>& o) {
    try {
      tt.With(o);
    } catch (const scenario::ScenarioError& e) {
      return e;
    }
    ADD_FAILURE() << "no scenario::ScenarioError from the template";
    return scenario::ScenarioError("", -1, "", "");
  };
  const auto expect_same = [](const scenario::ScenarioError& a, const scenario::ScenarioError& b) {
    EXPECT_EQ(a.file, b.file);
    EXPECT_EQ(a.line, b.line);
    EXPECT_EQ(a.key, b.key);
    EXPECT_EQ(a.message, b.message);
    EXPECT_EQ(a.override_text, b.override_text);
    EXPECT_STREQ(a.what(), b.what());
  };
  // A bad per-run value; a bad value in the text itself, reached through an override; a bad
  // fixed override (every With fails with it); a syntax error in the text.
  const scenario::ScenarioError value = error_of(t, {"robot.m_ch=-1"});
  EXPECT_EQ(value.file, "--set");
  expect_same(value, ErrorOf(text, with_fixed({"robot.m_ch=-1"}), name, kExamples));
  const std::string bad_text = text + "\n[checks]\nfriction_coefficient = -2\n";
  const scenario::Template bad_in_text(bad_text, name, fixed, kExamples);
  const scenario::ScenarioError in_text = error_of(bad_in_text, {"initial.gamma=0.1"});
  EXPECT_EQ(in_text.file, name);
  expect_same(in_text, ErrorOf(bad_text, with_fixed({"initial.gamma=0.1"}), name, kExamples));
  const scenario::Template bad_fixed(text, name, std::vector<std::string>{"robot.nope=1"}, kExamples);
  expect_same(error_of(bad_fixed, {}), ErrorOf(text, {"robot.nope=1"}, name, kExamples));
  expect_same(error_of(bad_fixed, {"initial.gamma=0.1"}), ErrorOf(text, {"robot.nope=1"}, name, kExamples));
  const std::string broken = kBase + "[initial\n";
  const scenario::ScenarioError syntax = error_of(scenario::Template(broken, "t.toml"), {});
  EXPECT_EQ(syntax.line, 6);
  expect_same(syntax, ErrorOf(broken));
}

// ---------------------------------------------------------------------------------------------
// [motor] and voltage inputs

// Appendix A, Table 1: the independent source of the appendix-a motor values.
constexpr double kTab1L = 0.001690708828, kTab1R = 0.8013959581, kTab1K = 0.0569872414;

TEST(ScenarioMotor, VoltageStepExample) {
  const scenario::Scenario s = scenario::Load(kExamples / "appendix_a_voltage_step.toml");
  EXPECT_EQ(s.preset, "appendix-a");
  EXPECT_EQ(s.motor_preset, "appendix-a");
  ASSERT_TRUE(s.run.plant.motor.has_value());
  EXPECT_EQ(s.run.plant.motor->L, kTab1L);
  EXPECT_EQ(s.run.plant.motor->R, kTab1R);
  EXPECT_EQ(s.run.plant.motor->K_t, kTab1K);
  EXPECT_EQ(s.run.plant.motor->K_e, kTab1K);
  EXPECT_EQ(s.run.plant.motor->n1, 30.0);
  EXPECT_EQ(s.run.plant.motor->V_max, std::numeric_limits<double>::infinity());  // Table 1 gives none
  EXPECT_EQ(s.run.plant.motor->back_emf_side, drive::BackEmfSide::kWheelSide);   // as (A1) prints it
  // The motors do not change the mechanics: J_rotor = n1^2 J_m stays the robot preset's.
  EXPECT_EQ(s.run.plant.robot.J_rotor, FindPreset("appendix-a")->params.J_rotor);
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

  const scenario::Scenario n = scenario::Load(kExamples / "nxtway_gs.toml");
  ASSERT_TRUE(n.run.plant.motor.has_value());
  EXPECT_EQ(n.run.plant.motor->L, 0.0);  // Yamamoto neglects it: the 9-state plant
  EXPECT_EQ(n.run.plant.motor->R, 6.69);
  EXPECT_EQ(n.run.plant.motor->K_e, 0.468);
  EXPECT_EQ(n.run.input.signal.value1, 3.0);
  EXPECT_EQ(n.run.input.signal.value2, 2.0);
}

TEST(ScenarioMotor, OverridesInTheFileAndOnTheCommandLine) {
  const std::string file = kBase +
                           "[motor]\npreset = \"appendix-a\"\nL = 0\nV_max = 12\n"
                           "back_emf_side = \"motor_shaft\"\n"
                           "[input]\nquantity = \"voltage\"\nV1 = 1.5\nV2 = -2\n";
  const scenario::Scenario s = Parse(file);
  EXPECT_EQ(s.run.plant.motor->L, 0.0);
  EXPECT_EQ(s.run.plant.motor->V_max, 12.0);
  EXPECT_EQ(s.run.plant.motor->back_emf_side, drive::BackEmfSide::kMotorShaft);
  EXPECT_EQ(s.run.plant.motor->R, kTab1R);  // not overridden: the preset's
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kConstant);
  EXPECT_EQ(s.run.input.signal.value1, 1.5);
  EXPECT_EQ(s.run.input.signal.value2, -2.0);
  // --set on top of the file, and a motor preset switch keeping the file's overrides.
  const scenario::Scenario o = Parse(file, {"motor.R=2.5", "motor.back_emf_side=wheel_side",
                                  "motor.preset=nxtway-gs", "motor.V_max=inf", "input.V2=3"});
  EXPECT_EQ(o.motor_preset, "nxtway-gs");
  EXPECT_EQ(o.run.plant.motor->R, 2.5);
  EXPECT_EQ(o.run.plant.motor->K_t, 0.317);
  EXPECT_EQ(o.run.plant.motor->L, 0.0);
  EXPECT_EQ(o.run.plant.motor->V_max, std::numeric_limits<double>::infinity());
  EXPECT_EQ(o.run.plant.motor->back_emf_side, drive::BackEmfSide::kWheelSide);
  EXPECT_EQ(o.run.input.signal.value2, 3.0);
  // --set creates [motor] and switches the quantity; the torque keys become voltage keys.
  const scenario::Scenario c = Parse(kBase, {"motor.preset=appendix-a", "input.quantity=voltage",
                                   "input.type=step", "input.t_step=0.2", "input.V1_before=0.5",
                                   "input.V2=1"});
  EXPECT_EQ(c.run.plant.motor->n1, 30.0);
  EXPECT_EQ(c.run.input.quantity, InputQuantity::kVoltage);
  EXPECT_EQ(c.run.input.signal.t_step, 0.2);
  EXPECT_EQ(c.run.input.signal.before1, 0.5);
  EXPECT_EQ(c.run.input.signal.before2, 0.0);
  EXPECT_EQ(c.run.input.signal.value1, 0.0);
  EXPECT_EQ(c.run.input.signal.value2, 1.0);
  // A [motor] table with torque inputs is accepted and kept (not simulated).
  const scenario::Scenario t = Parse(kBase + "[motor]\npreset = \"nxtway-gs\"\n[input]\ntau1 = 0.1\n");
  EXPECT_TRUE(t.run.plant.motor.has_value());
  EXPECT_EQ(t.run.input.quantity, InputQuantity::kTorque);
  EXPECT_EQ(t.run.input.signal.value1, 0.1);
  EXPECT_EQ(Parse(kBase + "[input]\nquantity = \"torque\"\ntau2 = 2\n").run.input.signal.value2, 2.0);
}

TEST(ScenarioMotor, VoltageSeriesCsv) {
  const scenario::Scenario s = scenario::Load(kData / "series_voltage.toml");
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
      ErrorOf(kBase + "[motor]\npreset = \"nxtway-gs\"\n[input]\nquantity = \"voltage\"\n"
                      "type = \"series\"\nfile = \"series_ok.csv\"\n",
              {}, "t.toml", kData);
  ExpectAt(e, (kData / "series_ok.csv").lexically_normal().string(), 3, "input.file");  // after comments
  EXPECT_CONTAINS(e.what(), "header must be 't,V1,V2' (units in brackets allowed, e.g. "
                            "'t[s],V1[V],V2[V]')");
  const scenario::ScenarioError missing =
      ErrorOf(kBase + "[motor]\npreset = \"nxtway-gs\"\n[input]\nquantity = \"voltage\"\n"
                      "type = \"series\"\nfile = \"nope.csv\"\n",
              {}, "t.toml", kData);
  ExpectAt(missing, "t.toml", 11, "input.file");
  EXPECT_CONTAINS(missing.what(), "cannot open voltage series 'nope.csv'");
}

TEST(ScenarioMotorErrors, PresetKey) {
  // kBase is lines 1-5: [motor] at line 6.
  const scenario::ScenarioError none = ErrorOf(kBase + "[motor]\nL = 0\n");
  ExpectAt(none, "t.toml", 6, "motor.preset");
  EXPECT_CONTAINS(none.what(), "missing required key (available presets: appendix-a, nxtway-gs)");
  const scenario::ScenarioError unknown = ErrorOf(kBase + "[motor]\npreset = \"apendix-a\"\n");
  ExpectAt(unknown, "t.toml", 7, "motor.preset");
  EXPECT_CONTAINS(unknown.what(), "unknown preset 'apendix-a'; did you mean 'appendix-a'? "
                                  "(available: appendix-a, nxtway-gs)");
  // The robot presets without motors are not motor presets.
  ExpectAt(ErrorOf(kBase + "[motor]\npreset = \"ghaffari2015\"\n"), "t.toml", 7, "motor.preset");
  ExpectAt(ErrorOf(kBase + "[motor]\npreset = 3\n"), "t.toml", 7, "motor.preset");
  // A table created by --set without a preset: blamed on that override.
  const scenario::ScenarioError created = ErrorOf(kBase, {"motor.L=0"});
  ExpectAt(created, "--set", 0, "motor.preset");
  EXPECT_EQ(created.override_text, "motor.L=0");
  ExpectAt(ErrorOf(kBase, {"motor.preset=nope"}), "--set", 0, "motor.preset");
}

TEST(ScenarioMotorErrors, UnknownKeyAndTable) {
  const scenario::ScenarioError key = ErrorOf(kBase + "[motor]\npreset = \"appendix-a\"\nKt = 1\n");
  ExpectAt(key, "t.toml", 8, "motor.Kt");
  EXPECT_CONTAINS(key.what(), "unknown key 'Kt' in [motor]; did you mean 'K_t'? (valid keys: "
                              "preset, L, R, K_t, K_e, n1, V_max, back_emf_side)");
  ExpectAt(ErrorOf(kBase, {"motor.Vmax=2"}), "--set", 0, "motor.Vmax");
  const scenario::ScenarioError table = ErrorOf(kBase + "[motors]\npreset = \"appendix-a\"\n");
  ExpectAt(table, "t.toml", 6, "motors");
  EXPECT_CONTAINS(table.what(), "did you mean 'motor'?");
}

TEST(ScenarioMotorErrors, NonPhysicalValues) {
  const std::string motor = kBase + "[motor]\npreset = \"appendix-a\"\n";  // preset: line 7
  const scenario::ScenarioError r = ErrorOf(motor + "R = 0\n");
  ExpectAt(r, "t.toml", 8, "motor.R");
  EXPECT_CONTAINS(r.what(), "must be positive (got 0)");
  const scenario::ScenarioError l = ErrorOf(motor + "R = 1\nL = -1e-3\n");
  ExpectAt(l, "t.toml", 9, "motor.L");
  EXPECT_CONTAINS(l.what(), "must not be negative (got -0.001)");
  ExpectAt(ErrorOf(motor + "K_t = -0.1\n"), "t.toml", 8, "motor.K_t");
  ExpectAt(ErrorOf(motor + "K_e = nan\n"), "t.toml", 8, "motor.K_e");
  const scenario::ScenarioError n1 = ErrorOf(motor + "n1 = inf\n");
  ExpectAt(n1, "t.toml", 8, "motor.n1");
  EXPECT_CONTAINS(n1.what(), "must be a finite number (got inf)");
  ExpectAt(ErrorOf(motor + "V_max = 0\n"), "t.toml", 8, "motor.V_max");
  const scenario::ScenarioError vneg = ErrorOf(motor + "V_max = -inf\n");
  ExpectAt(vneg, "t.toml", 8, "motor.V_max");
  EXPECT_CONTAINS(vneg.what(), "must be a positive number or inf (got -inf)");
  const scenario::ScenarioError type = ErrorOf(motor + "L = \"1 mH\"\n");
  ExpectAt(type, "t.toml", 8, "motor.L");
  EXPECT_CONTAINS(type.what(), "wrong type: expected a number, found string \"1 mH\"");
  const scenario::ScenarioError side = ErrorOf(motor + "back_emf_side = \"motorshaft\"\n");
  ExpectAt(side, "t.toml", 8, "motor.back_emf_side");
  EXPECT_CONTAINS(side.what(), "unknown back-EMF side 'motorshaft' (expected motor_shaft or "
                               "wheel_side); did you mean 'motor_shaft'?");
  ExpectAt(ErrorOf(motor + "back_emf_side = true\n"), "t.toml", 8, "motor.back_emf_side");
  const scenario::ScenarioError set = ErrorOf(motor, {"motor.R=-1"});
  ExpectAt(set, "--set", 0, "motor.R");
  EXPECT_STREQ(set.what(), "--set motor.R=-1: motor.R: must be positive (got -1)");
  ExpectAt(ErrorOf(motor, {"motor.back_emf_side=rotor"}), "--set", 0, "motor.back_emf_side");
}

TEST(ScenarioMotorErrors, InputQuantityAndChannels) {
  const std::string motor = kBase + "[motor]\npreset = \"appendix-a\"\n";  // lines 1-7
  const scenario::ScenarioError q = ErrorOf(motor + "[input]\nquantity = \"current\"\n");
  ExpectAt(q, "t.toml", 9, "input.quantity");
  EXPECT_CONTAINS(q.what(), "unknown input quantity 'current' (expected torque or voltage)");
  // Voltage inputs need motors: the quantity's line is blamed, in the file or on --set.
  const scenario::ScenarioError no_motor = ErrorOf(kBase + "[input]\nquantity = \"voltage\"\nV1 = 1\n");
  ExpectAt(no_motor, "t.toml", 7, "input.quantity");
  EXPECT_CONTAINS(no_motor.what(), "input quantity 'voltage' needs a [motor] table (preset = one "
                                   "of: appendix-a, nxtway-gs)");
  ExpectAt(ErrorOf(kBase, {"input.quantity=voltage"}), "--set", 0, "input.quantity");
  // A channel of the other quantity, at its line.
  const scenario::ScenarioError v_in_torque = ErrorOf(motor + "[input]\ntype = \"constant\"\nV1 = 1\n");
  ExpectAt(v_in_torque, "t.toml", 10, "input.V1");
  EXPECT_CONTAINS(v_in_torque.what(), "is a channel of input quantity 'voltage', but the quantity "
                                      "is 'torque' (the default): its channels are tau1, tau2");
  const scenario::ScenarioError tau_in_voltage =
      ErrorOf(motor + "[input]\nquantity = \"voltage\"\ntype = \"step\"\nt_step = 1\n"
                      "tau2_before = 1\n");
  ExpectAt(tau_in_voltage, "t.toml", 12, "input.tau2_before");
  EXPECT_CONTAINS(tau_in_voltage.what(), "but the quantity is 'voltage': its channels are V1, V2");
  ExpectAt(ErrorOf(motor, {"input.V2=1"}), "--set", 0, "input.V2");
  // A voltage key the type does not use.
  const scenario::ScenarioError unused =
      ErrorOf(motor + "[input]\nquantity = \"voltage\"\nV1_before = 1\n");
  ExpectAt(unused, "t.toml", 10, "input.V1_before");
  EXPECT_CONTAINS(unused.what(), "not used by input type 'constant' (its keys: type, quantity, "
                                 "V1, V2)");
  // Values of the voltage channels are checked like the torques.
  ExpectAt(ErrorOf(motor + "[input]\nquantity = \"voltage\"\nV2 = inf\n"), "t.toml", 10,
           "input.V2");
  ExpectAt(ErrorOf(motor + "[input]\nquantity = \"voltage\"\nV1 = \"1 V\"\n"), "t.toml", 10,
           "input.V1");
  const scenario::ScenarioError step = ErrorOf(motor + "[input]\nquantity = \"voltage\"\ntype = \"step\"\n"
                                             "V1 = 1\n");
  ExpectAt(step, "t.toml", 10, "input.t_step");
  ExpectAt(ErrorOf(motor + "[input]\nquantity = 1\n"), "t.toml", 9, "input.quantity");
}

// ---------------------------------------------------------------------------------------------
// Input signals

TEST(InputSignal, Constant) {
  sim::InputSignal in;
  in.value1 = 0.5;
  in.value2 = -0.25;
  EXPECT_EQ(in.At(-1).ch1, 0.5);
  EXPECT_EQ(in.At(7).ch2, -0.25);
  EXPECT_TRUE(in.Breakpoints(0, 10).empty());
}

TEST(InputSignal, Step) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kStep;
  in.t_step = 1.0;
  in.before1 = 0.1;
  in.before2 = 0.2;
  in.value1 = 1.1;
  in.value2 = 1.2;
  EXPECT_EQ(in.At(0.999).ch1, 0.1);
  EXPECT_EQ(in.At(0.999).ch2, 0.2);
  EXPECT_EQ(in.At(1.0).ch1, 1.1);  // the new value from t_step on
  EXPECT_EQ(in.At(5.0).ch2, 1.2);
  EXPECT_EQ(in.Breakpoints(0, 2), std::vector<double>{1.0});
  EXPECT_TRUE(in.Breakpoints(1, 2).empty());  // open interval
  EXPECT_TRUE(in.Breakpoints(0, 1).empty());
}

sim::InputSignal Series(bool hold) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kSeries;
  in.times = {0, 1, 3};
  in.series1 = {0, 2, -2};
  in.series2 = {1, 1, 5};
  in.hold = hold;
  return in;
}

TEST(InputSignal, SeriesLinear) {
  const sim::InputSignal in = Series(false);
  EXPECT_EQ(in.At(0.5).ch1, 1.0);   // midpoints
  EXPECT_EQ(in.At(2.0).ch1, 0.0);
  EXPECT_EQ(in.At(2.0).ch2, 3.0);
  EXPECT_EQ(in.At(1.5).ch2, 2.0);
  EXPECT_EQ(in.At(1.0).ch1, 2.0);   // samples exactly
  EXPECT_EQ(in.At(3.0).ch2, 5.0);
  EXPECT_EQ(in.At(-4.0).ch1, 0.0);  // clamped to the end values
  EXPECT_EQ(in.At(-4.0).ch2, 1.0);
  EXPECT_EQ(in.At(99.0).ch1, -2.0);
  EXPECT_EQ(in.At(99.0).ch2, 5.0);
}

TEST(InputSignal, SeriesHold) {
  const sim::InputSignal in = Series(true);
  EXPECT_EQ(in.At(0.0).ch1, 0.0);
  EXPECT_EQ(in.At(0.999).ch1, 0.0);
  EXPECT_EQ(in.At(1.0).ch1, 2.0);
  EXPECT_EQ(in.At(2.9).ch2, 1.0);
  EXPECT_EQ(in.At(3.0).ch2, 5.0);
  EXPECT_EQ(in.At(-1.0).ch2, 1.0);
  EXPECT_EQ(in.At(10.0).ch1, -2.0);
}

TEST(InputSignal, SeriesBreakpoints) {
  const sim::InputSignal in = Series(false);
  EXPECT_EQ(in.Breakpoints(-1, 10), (std::vector<double>{0, 1, 3}));
  EXPECT_EQ(in.Breakpoints(0, 3), std::vector<double>{1});  // open interval
  EXPECT_EQ(in.Breakpoints(0.5, 2), std::vector<double>{1});
  EXPECT_TRUE(in.Breakpoints(1.5, 2.5).empty());
  EXPECT_TRUE(in.Breakpoints(5, 1).empty());
  EXPECT_EQ(Series(true).Breakpoints(-1, 10), (std::vector<double>{0, 1, 3}));
}

TEST(InputSignal, SingleSampleSeriesIsConstant) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kSeries;
  in.times = {2};
  in.series1 = {0.5};
  in.series2 = {0.7};
  EXPECT_EQ(in.At(0).ch1, 0.5);
  EXPECT_EQ(in.At(9).ch2, 0.7);
}

// The measure of {t : |ch1| > limit or |ch2| > limit}, worked out by hand from the piecewise
// linear (or constant) channels.
TEST(InputSignal, TimeBeyondALimit) {
  constexpr double kTol = 1e-14;
  sim::InputSignal c;
  c.value1 = 5;
  EXPECT_NEAR(c.TimeBeyond(2, 0, 0.5), 0.5, kTol);
  EXPECT_EQ(c.TimeBeyond(5, 0, 0.5), 0.0);  // strictly beyond, as the clamp
  EXPECT_EQ(c.TimeBeyond(std::numeric_limits<double>::infinity(), 0, 1), 0.0);
  EXPECT_EQ(c.TimeBeyond(2, 1, 1), 0.0);
  sim::InputSignal s;
  s.kind = sim::InputSignal::Kind::kStep;
  s.t_step = 1;
  s.value2 = -3;
  EXPECT_NEAR(s.TimeBeyond(2, 0, 5), 4.0, kTol);
  EXPECT_NEAR(s.TimeBeyond(2, 2, 5), 3.0, kTol);
  EXPECT_EQ(s.TimeBeyond(2, 0, 1), 0.0);
  // Linear: ch1 = 2t on [0, 1], 2 - 2(t - 1) on [1, 3], -2 after; ch2 = 1 on [0, 1],
  // 1 + 2(t - 1) on [1, 3], 5 after.
  //   limit 1:   ch1 on (0.5, 1.5) and (2.5, 4], ch2 on (1, 4]: union (0.5, 4], 3.5 s.
  //   limit 1.5: ch1 on (0.75, 1.25) and (2.75, 4], ch2 on (1.25, 4]: (0.75, 4] less the point
  //              1.25, 3.25 s.
  //   limit 4:   ch1 never, ch2 on (2.5, 4]: 1.5 s.
  const sim::InputSignal lin = Series(false);
  EXPECT_NEAR(lin.TimeBeyond(1, 0, 4), 3.5, kTol);
  EXPECT_NEAR(lin.TimeBeyond(1.5, 0, 4), 3.25, kTol);
  EXPECT_NEAR(lin.TimeBeyond(4, 0, 4), 1.5, kTol);
  EXPECT_NEAR(lin.TimeBeyond(1, 0, 1.2), 0.7, kTol);
  // Hold: ch1 = 0, 2, -2 from t = 0, 1, 3; ch2 = 1, 1, 5: beyond 1 from t = 1 on.
  EXPECT_NEAR(Series(true).TimeBeyond(1, 0, 4), 3.0, kTol);
  EXPECT_NEAR(Series(true).TimeBeyond(2, 0, 4), 1.0, kTol);
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the file, the line and the key

TEST(ScenarioErrors, TomlSyntax) {
  const std::filesystem::path path = kData / "syntax_error.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 5, "simulation.duration");
    EXPECT_CONTAINS(e.what(), "TOML syntax error at column");
  }
  // Redefinition of a key, reported at the second definition.
  ExpectAt(ErrorOf(kBase + "duration = 3.0\n"), "t.toml", 6, "simulation.duration");
}

TEST(ScenarioErrors, UnknownTable) {
  const scenario::ScenarioError e = ErrorOf(kBase + "[intial]\nu = 1\n");
  ExpectAt(e, "t.toml", 6, "intial");
  EXPECT_CONTAINS(e.what(), "unknown table [intial]; did you mean 'initial'?");
  EXPECT_CONTAINS(e.what(), "valid tables: scenario, robot, motor, model, initial, simulation");
  // A key outside any table.
  const scenario::ScenarioError top = ErrorOf("name = \"x\"\n" + kBase);
  ExpectAt(top, "t.toml", 1, "name");
  EXPECT_CONTAINS(top.what(), "unknown top-level key 'name'");
}

TEST(ScenarioErrors, UnknownKey) {
  const scenario::ScenarioError e = ErrorOf(kBase + "[initial]\nu = 1\ngama = 0.1\n");
  ExpectAt(e, "t.toml", 8, "initial.gama");
  EXPECT_CONTAINS(e.what(), "unknown key 'gama' in [initial]; did you mean 'gamma'?");
  EXPECT_CONTAINS(e.what(), "valid keys: x, y, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot");
  // Far from every key: no suggestion.
  const scenario::ScenarioError far = ErrorOf(kBase + "[simulation.solver]\n");
  EXPECT_EQ(far.key, "simulation.solver");
  EXPECT_EQ(std::string(far.what()).find("did you mean"), std::string::npos) << far.what();
  // The first unknown key in the file is the one reported.
  const scenario::ScenarioError first = ErrorOf(kBase + "m_chh = 1\n[model]\nvarient = \"modified\"\n");
  ExpectAt(first, "t.toml", 6, "simulation.m_chh");
  // Robot parameter names are suggested too.
  EXPECT_CONTAINS(ErrorOf("[robot]\npreset = \"ghaffari2015\"\nIxx = 1\n").what(),
                  "did you mean 'I_xx'?");
}

TEST(ScenarioErrors, WrongType) {
  const scenario::ScenarioError e = ErrorOf(kBase + "[initial]\nu = \"fast\"\n");
  ExpectAt(e, "t.toml", 7, "initial.u");
  EXPECT_CONTAINS(e.what(), "wrong type: expected a number, found string \"fast\"");
  const scenario::ScenarioError angle = ErrorOf(kBase + "[initial]\ngamma = true\n");
  ExpectAt(angle, "t.toml", 7, "initial.gamma");
  EXPECT_CONTAINS(angle.what(), "expected a number or a string such as \"pi/5\", found boolean true");
  const scenario::ScenarioError str = ErrorOf(kBase + "[model]\nvariant = 1\n");
  ExpectAt(str, "t.toml", 7, "model.variant");
  EXPECT_CONTAINS(str.what(), "expected a string, found integer 1");
  const scenario::ScenarioError boolean = ErrorOf(kBase + "[events]\nfloor_contact = \"yes\"\n");
  ExpectAt(boolean, "t.toml", 7, "events.floor_contact");
  EXPECT_CONTAINS(boolean.what(), "expected a boolean (true or false), found string \"yes\"");
  const scenario::ScenarioError table = ErrorOf("model = \"modified\"\n" + kBase);
  ExpectAt(table, "t.toml", 1, "model");
  EXPECT_CONTAINS(table.what(), "expected a table [model], found string");
  const scenario::ScenarioError array = ErrorOf(kBase + "[robot.m_ch]\n");
  EXPECT_EQ(array.key, "robot.m_ch");
  EXPECT_CONTAINS(array.what(), "found table");
}

TEST(ScenarioErrors, MissingRequired) {
  const scenario::ScenarioError preset = ErrorOf("# robot\n\n[robot]\nm_ch = 4\n[simulation]\nduration = 1\n"
                                       "output_step = 0.1\n");
  ExpectAt(preset, "t.toml", 3, "robot.preset");
  EXPECT_CONTAINS(preset.what(), "missing required key");
  EXPECT_CONTAINS(preset.what(), "ghaffari2015, ghaffari2015-eq14");
  const scenario::ScenarioError no_robot = ErrorOf("[simulation]\nduration = 1\noutput_step = 0.1\n");
  ExpectAt(no_robot, "t.toml", 0, "robot.preset");
  EXPECT_CONTAINS(no_robot.what(), "missing required table [robot]");
  const scenario::ScenarioError duration =
      ErrorOf("[robot]\npreset = \"ghaffari2015\"\n\n[simulation]\noutput_step = 0.1\n");
  ExpectAt(duration, "t.toml", 4, "simulation.duration");
  const scenario::ScenarioError output =
      ErrorOf("[robot]\npreset = \"ghaffari2015\"\n[simulation]\nduration = 1\n");
  ExpectAt(output, "t.toml", 3, "simulation.output_step");
  ExpectAt(ErrorOf("[robot]\npreset = \"ghaffari2015\"\n"), "t.toml", 0, "simulation.duration");
  // A table that only an override created: the missing key is blamed on that override.
  const scenario::ScenarioError created =
      ErrorOf("[robot]\npreset = \"ghaffari2015\"\n", {"simulation.duration=1"});
  ExpectAt(created, "--set", 0, "simulation.output_step");
  EXPECT_EQ(created.override_text, "simulation.duration=1");
}

TEST(ScenarioErrors, UnknownPreset) {
  const scenario::ScenarioError e = ErrorOf("[robot]\npreset = \"ghafari2015\"\n[simulation]\n");
  ExpectAt(e, "t.toml", 2, "robot.preset");
  EXPECT_CONTAINS(e.what(), "unknown preset 'ghafari2015'; did you mean 'ghaffari2015'? "
                            "(available: ghaffari2015, ghaffari2015-eq14, appendix-a, nxtway-gs)");
}

TEST(ScenarioErrors, UnknownChoices) {
  const scenario::ScenarioError v = ErrorOf(kBase + "[model]\nvariant = \"modifed\"\n");
  ExpectAt(v, "t.toml", 7, "model.variant");
  EXPECT_CONTAINS(v.what(), "unknown variant 'modifed' (expected modified or conventional); "
                            "did you mean 'modified'?");
  const scenario::ScenarioError i = ErrorOf(kBase + "integrator = \"euler\"\n");
  ExpectAt(i, "t.toml", 6, "simulation.integrator");
  EXPECT_CONTAINS(i.what(), "unknown integrator 'euler' (expected rk4 or dopri5)");
  const scenario::ScenarioError t = ErrorOf(kBase + "[input]\ntype = \"ramp\"\n");
  ExpectAt(t, "t.toml", 7, "input.type");
  EXPECT_CONTAINS(t.what(), "unknown input type 'ramp' (expected constant, step or series)");
  const scenario::ScenarioError h = ErrorOf(kBase + "[input]\ntype = \"series\"\nfile = \"x.csv\"\n"
                                          "interpolation = \"cubic\"\n");
  ExpectAt(h, "t.toml", 9, "input.interpolation");
}

TEST(ScenarioErrors, NonPhysicalParameters) {
  const std::string robot = "[simulation]\nduration = 1\noutput_step = 0.1\n[robot]\n"
                            "preset = \"ghaffari2015\"\n";  // [robot] at line 4, preset line 5
  const scenario::ScenarioError zero = ErrorOf(robot + "m_ch = 0\n");
  ExpectAt(zero, "t.toml", 6, "robot.m_ch");
  EXPECT_CONTAINS(zero.what(), "must be positive (got 0)");
  ExpectAt(ErrorOf(robot + "r_w = -0.3\n"), "t.toml", 6, "robot.r_w");
  const scenario::ScenarioError nan = ErrorOf(robot + "h = 0.2\nl = nan\n");
  ExpectAt(nan, "t.toml", 7, "robot.l");
  EXPECT_CONTAINS(nan.what(), "must be a finite number");
  ExpectAt(ErrorOf(robot + "I_zz = inf\n"), "t.toml", 6, "robot.I_zz");
  ExpectAt(ErrorOf(robot + "b_axle = -1\n"), "t.toml", 6, "robot.b_axle");
  // Zero is fine where the table allows it.
  EXPECT_EQ(Parse(robot + "b_axle = 0\n").run.plant.robot.b_axle, 0.0);
}

TEST(ScenarioErrors, InertiaTriangleInequality) {
  // The violating inertia itself is set here.
  const scenario::ScenarioError self =
      ErrorOf("[robot]\npreset = \"ghaffari2015\"\nI_xx = 1.0\n[simulation]\nduration = 1\n"
              "output_step = 0.1\n");
  ExpectAt(self, "t.toml", 3, "robot.I_xx");
  EXPECT_CONTAINS(self.what(), "triangle inequality");
  // Another inertia set here makes the preset's I_xx violate it: that line is blamed, and the
  // message says where I_xx came from.
  const std::filesystem::path path = kData / "bad_inertia.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 4, "robot.I_yy");
    EXPECT_CONTAINS(e.what(), "I_xx violates the triangle inequality");
    EXPECT_CONTAINS(e.what(), "I_xx = 0.068 is the value of preset 'ghaffari2015'");
  }
  // The wheel: I1w <= 2*I2w.
  const scenario::ScenarioError wheel = ErrorOf(kBase, {"robot.I2w=0.001"});
  ExpectAt(wheel, "--set", 0, "robot.I2w");
  EXPECT_CONTAINS(wheel.what(), "I1w violates the triangle inequality of the wheel");
}

TEST(ScenarioErrors, SimulationValues) {
  const std::string head = "[robot]\npreset = \"ghaffari2015\"\n[simulation]\n";  // lines 1-3
  const auto err = [&](const std::string& body) { return ErrorOf(head + body); };
  const scenario::ScenarioError d = err("duration = 0\noutput_step = 0.1\n");
  ExpectAt(d, "t.toml", 4, "simulation.duration");
  EXPECT_CONTAINS(d.what(), "must be > 0 (got 0)");
  ExpectAt(err("duration = -1\noutput_step = 0.1\n"), "t.toml", 4, "simulation.duration");
  ExpectAt(err("duration = inf\noutput_step = 0.1\n"), "t.toml", 4, "simulation.duration");
  ExpectAt(err("duration = 1\noutput_step = 0\n"), "t.toml", 5, "simulation.output_step");
  const scenario::ScenarioError o = err("duration = 1\noutput_step = 2\n");
  ExpectAt(o, "t.toml", 5, "simulation.output_step");
  EXPECT_CONTAINS(o.what(), "must be <= duration (1 s), got 2");
  ExpectAt(err("duration = 1e6\noutput_step = 1e-6\n"), "t.toml", 5, "simulation.output_step");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nrtol = 0\n"), "t.toml", 6, "simulation.rtol");
  ExpectAt(err("duration = 1\noutput_step = 0.1\natol = -1e-12\n"), "t.toml", 6,
           "simulation.atol");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nmax_step = 0\n"), "t.toml", 6,
           "simulation.max_step");
  const scenario::ScenarioError rk4 = err("duration = 1\noutput_step = 0.1\nintegrator = \"rk4\"\nstep = 0.2\n");
  ExpectAt(rk4, "t.toml", 7, "simulation.step");
  EXPECT_CONTAINS(rk4.what(), "must be <= output_step (0.1 s) for the fixed-step rk4 integrator");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nintegrator = \"rk4\"\nstep = 0\n"), "t.toml", 7,
           "simulation.step");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nstep = -1\n"), "t.toml", 6, "simulation.step");
  // dopri5: step is only the initial step, 0 = automatic, and may exceed output_step.
  EXPECT_EQ(Parse(head + "duration = 1\noutput_step = 0.1\nstep = 0\n").run.solver.Step(), 0.0);
  EXPECT_EQ(Parse(head + "duration = 1\noutput_step = 0.1\nstep = 0.5\n").run.solver.Step(), 0.5);
}

TEST(ScenarioErrors, InitialEventsChecksValues) {
  ExpectAt(ErrorOf(kBase + "[initial]\nu = nan\n"), "t.toml", 7, "initial.u");
  const scenario::ScenarioError pi = ErrorOf(kBase + "[initial]\n\ngamma = \"pie/2\"\n");
  ExpectAt(pi, "t.toml", 8, "initial.gamma");
  EXPECT_CONTAINS(pi.what(), "cannot read \"pie/2\" as an angle");
  const scenario::ScenarioError lim = ErrorOf(kBase + "[events]\npitch_limit = 4\n");
  ExpectAt(lim, "t.toml", 7, "events.pitch_limit");
  EXPECT_CONTAINS(lim.what(), "must be in (0, pi] rad, got 4");
  ExpectAt(ErrorOf(kBase + "[events]\npitch_limit = 0\n"), "t.toml", 7, "events.pitch_limit");
  EXPECT_EQ(Parse(kBase + "[events]\npitch_limit = \"pi\"\n").run.events.pitch_limit, M_PI);
  ExpectAt(ErrorOf(kBase + "[checks]\nfriction_coefficient = 0\n"), "t.toml", 7,
           "checks.friction_coefficient");
  ExpectAt(ErrorOf(kBase + "[scenario]\nname = \"\"\n"), "t.toml", 7, "scenario.name");
}

TEST(ScenarioErrors, InputKeysAndValues) {
  const scenario::ScenarioError unused = ErrorOf(kBase + "[input]\ntype = \"constant\"\nt_step = 1\n");
  ExpectAt(unused, "t.toml", 8, "input.t_step");
  EXPECT_CONTAINS(unused.what(),
                  "not used by input type 'constant' (its keys: type, quantity, tau1, tau2)");
  const scenario::ScenarioError t_step = ErrorOf(kBase + "[input]\ntype = \"step\"\ntau1 = 1\n");
  ExpectAt(t_step, "t.toml", 7, "input.t_step");
  EXPECT_CONTAINS(t_step.what(), "input type 'step' needs t_step");
  ExpectAt(ErrorOf(kBase + "[input]\ntype = \"step\"\nt_step = -1\n"), "t.toml", 8, "input.t_step");
  ExpectAt(ErrorOf(kBase + "[input]\ntau2 = inf\n"), "t.toml", 7, "input.tau2");
  ExpectAt(ErrorOf(kBase + "[input]\ntype = \"series\"\n"), "t.toml", 7, "input.file");
  const scenario::ScenarioError missing =
      ErrorOf(kBase + "[input]\ntype = \"series\"\nfile = \"nope.csv\"\n", {}, "t.toml", kData);
  ExpectAt(missing, "t.toml", 8, "input.file");
  EXPECT_CONTAINS(missing.what(), "cannot open torque series 'nope.csv'");
}

TEST(ScenarioErrors, SeriesCsv) {
  const auto csv_error = [](const std::string& csv) {
    return ErrorOf(kBase + "[input]\ntype = \"series\"\nfile = \"" + csv + "\"\n", {}, "t.toml",
                   kData);
  };
  const auto path = [](const std::string& csv) { return (kData / csv).lexically_normal().string(); };
  const scenario::ScenarioError inc = csv_error("series_not_increasing.csv");
  ExpectAt(inc, path("series_not_increasing.csv"), 4, "input.file");
  EXPECT_CONTAINS(inc.what(), "t must be strictly increasing: 0.5 after 0.5");
  const scenario::ScenarioError header = csv_error("series_bad_header.csv");
  ExpectAt(header, path("series_bad_header.csv"), 1, "input.file");
  EXPECT_CONTAINS(header.what(), "header must be 't,tau1,tau2'");
  const scenario::ScenarioError number = csv_error("series_bad_number.csv");
  ExpectAt(number, path("series_bad_number.csv"), 3, "input.file");
  EXPECT_CONTAINS(number.what(), "tau1: not a number: 'abc'");
  ExpectAt(csv_error("series_nan.csv"), path("series_nan.csv"), 3, "input.file");
  ExpectAt(csv_error("series_columns.csv"), path("series_columns.csv"), 2, "input.file");
  const scenario::ScenarioError empty = csv_error("series_empty.csv");
  ExpectAt(empty, path("series_empty.csv"), 1, "input.file");
  EXPECT_CONTAINS(empty.what(), "no data rows");
}

TEST(ScenarioErrors, Overrides) {
  const scenario::ScenarioError variant = ErrorOf(kBase, {"model.variant=foo"});
  ExpectAt(variant, "--set", 0, "model.variant");
  EXPECT_STREQ(variant.what(), "--set model.variant=foo: model.variant: unknown variant 'foo' "
                               "(expected modified or conventional)");
  const scenario::ScenarioError key = ErrorOf(kBase, {"initial.gama=1"});
  ExpectAt(key, "--set", 0, "initial.gama");
  EXPECT_CONTAINS(key.what(), "did you mean 'gamma'?");
  const scenario::ScenarioError table = ErrorOf(kBase, {"simulaton.duration=1"});
  ExpectAt(table, "--set", 0, "simulaton.duration");
  EXPECT_CONTAINS(table.what(), "did you mean 'simulation'?");
  const scenario::ScenarioError form = ErrorOf(kBase, {"duration=1"});
  ExpectAt(form, "--set", 0, "duration");
  EXPECT_CONTAINS(form.what(), "KEY must be of the form table.key");
  ExpectAt(ErrorOf(kBase, {"simulation.duration"}), "--set", 0, "simulation.duration");
  const scenario::ScenarioError type = ErrorOf(kBase, {"simulation.duration=abc"});
  ExpectAt(type, "--set", 0, "simulation.duration");
  EXPECT_CONTAINS(type.what(), "expected a number, found string \"abc\"");
  ExpectAt(ErrorOf(kBase, {"robot.m_ch=-2"}), "--set", 0, "robot.m_ch");
  ExpectAt(ErrorOf(kBase, {"robot.preset=nope"}), "--set", 0, "robot.preset");
  ExpectAt(ErrorOf(kBase, {"initial.gamma=pi/x"}), "--set", 0, "initial.gamma");
  // A file error is still reported at its line when an unrelated key is overridden.
  ExpectAt(ErrorOf(kBase + "[model]\nvariant = \"x\"\n", {"robot.m_ch=4"}), "t.toml", 7,
           "model.variant");
  // The override fixes the file's error: it replaces the value before validation.
  EXPECT_EQ(Parse(kBase + "[model]\nvariant = \"x\"\n", {"model.variant=conventional"}).run.plant.variant,
            Variant::kConventional);
}

TEST(ScenarioErrors, UnreadableFile) {
  const std::filesystem::path path = kData / "does_not_exist.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 0, "");
    EXPECT_CONTAINS(e.what(), "cannot read the scenario file");
  }
}

}  // namespace
}  // namespace twip
