// --set overrides of a scenario (every kind of value, in the file's tables or creating them), and
// templates: a text parsed once that gives for any overrides what a fresh parse gives.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/files.hpp"
#include "support/robots.hpp"
#include "support/scenario.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

TEST(Scenario, OverrideKinds) {
  const std::string file = kBase + "[model]\nvariant = \"modified\"\n";
  // Bare string.
  EXPECT_EQ(ParseText(file, {"model.variant=conventional"}).run.plant.variant,
            Variant::kConventional);
  // Quoted TOML string, with spaces around '='.
  EXPECT_EQ(ParseText(file, {"scenario.name = \"my run\""}).name, "my run");
  // Number.
  EXPECT_EQ(ParseText(file, {"robot.m_ch=4.2"}).run.plant.robot.m_ch, 4.2);
  EXPECT_EQ(ParseText(file, {"simulation.output_step=0.001"}).run.solver.output_step, 0.001);
  // Bare pi expression.
  EXPECT_EQ(ParseText(file, {"initial.gamma=pi/4"}).run.initial.gamma(), M_PI / 4);
  EXPECT_EQ(ParseText(file, {"initial.gamma=-3*pi/4"}).run.initial.gamma(), -3 * M_PI / 4);
  // Boolean; creates the missing [events] table.
  EXPECT_FALSE(ParseText(file, {"events.floor_contact=false"}).run.events.floor_contact);
  EXPECT_EQ(ParseText(file, {"events.pitch_limit=pi/3"}).run.events.pitch_limit, M_PI / 3);
  // Another preset; the file's own parameter overrides still apply on top.
  const scenario::Scenario p = ParseText(
      "[robot]\npreset = \"ghaffari2015\"\nm_ch = 5\n[simulation]\nduration = 1\n"
      "output_step = 0.01\n",
      {"robot.preset=ghaffari2015-eq14"});
  EXPECT_EQ(p.preset, "ghaffari2015-eq14");
  EXPECT_EQ(p.run.plant.robot.I1w, FindPreset("ghaffari2015-eq14")->params.I1w);
  EXPECT_EQ(p.run.plant.robot.m_ch, 5.0);
  // Several overrides, applied in order: the last one wins.
  EXPECT_EQ(ParseText(file, {"robot.m_ch=4", "robot.m_ch=6"}).run.plant.robot.m_ch, 6.0);
  // An override switches the input type and adds its keys.
  const scenario::Scenario step =
      ParseText(file, {"input.type=step", "input.t_step=0.5", "input.tau2=1"});
  EXPECT_EQ(step.run.input.signal.kind, sim::InputSignal::Kind::kStep);
  EXPECT_EQ(step.run.input.signal.t_step, 0.5);
  EXPECT_EQ(step.run.input.signal.value2, 1.0);
  // A series from the command line: its file is not relative to the scenario's directory.
  const std::string csv = (ScenarioDataDir() / "series_ok.csv").string();
  const scenario::Scenario series = ParseText(file, {"input.type=series", "input.file=" + csv});
  EXPECT_EQ(series.run.input.signal.times.size(), 3u);
  EXPECT_EQ(series.input_file, ScenarioDataDir() / "series_ok.csv");
}

TEST(ScenarioMotor, OverridesInTheFileAndOnTheCommandLine) {
  const std::string file = kBase +
                           "[motor]\npreset = \"appendix-a\"\nL = 0\nV_max = 12\n"
                           "back_emf_side = \"motor_shaft\"\n"
                           "[input]\nquantity = \"voltage\"\nV1 = 1.5\nV2 = -2\n";
  const scenario::Scenario s = ParseText(file);
  EXPECT_EQ(s.run.plant.motor->L, 0.0);
  EXPECT_EQ(s.run.plant.motor->V_max, 12.0);
  EXPECT_EQ(s.run.plant.motor->back_emf_side, drive::BackEmfSide::kMotorShaft);
  EXPECT_EQ(s.run.plant.motor->R, tab1::R);  // not overridden: the preset's
  EXPECT_EQ(s.run.input.signal.kind, sim::InputSignal::Kind::kConstant);
  EXPECT_EQ(s.run.input.signal.value1, 1.5);
  EXPECT_EQ(s.run.input.signal.value2, -2.0);
  // --set on top of the file, and a motor preset switch keeping the file's overrides.
  const scenario::Scenario o =
      ParseText(file, {"motor.R=2.5", "motor.back_emf_side=wheel_side", "motor.preset=nxtway-gs",
                       "motor.V_max=inf", "input.V2=3"});
  EXPECT_EQ(o.motor_preset, "nxtway-gs");
  EXPECT_EQ(o.run.plant.motor->R, 2.5);
  EXPECT_EQ(o.run.plant.motor->K_t, 0.317);
  EXPECT_EQ(o.run.plant.motor->L, 0.0);
  EXPECT_EQ(o.run.plant.motor->V_max, std::numeric_limits<double>::infinity());
  EXPECT_EQ(o.run.plant.motor->back_emf_side, drive::BackEmfSide::kWheelSide);
  EXPECT_EQ(o.run.input.signal.value2, 3.0);
  // --set creates [motor] and switches the quantity; the torque keys become voltage keys.
  const scenario::Scenario c =
      ParseText(kBase, {"motor.preset=appendix-a", "input.quantity=voltage", "input.type=step",
                        "input.t_step=0.2", "input.V1_before=0.5", "input.V2=1"});
  EXPECT_EQ(c.run.plant.motor->n1, 30.0);
  EXPECT_EQ(c.run.input.quantity, InputQuantity::kVoltage);
  EXPECT_EQ(c.run.input.signal.t_step, 0.2);
  EXPECT_EQ(c.run.input.signal.before1, 0.5);
  EXPECT_EQ(c.run.input.signal.before2, 0.0);
  EXPECT_EQ(c.run.input.signal.value1, 0.0);
  EXPECT_EQ(c.run.input.signal.value2, 1.0);
  // A [motor] table with torque inputs is accepted and kept (not simulated).
  const scenario::Scenario t =
      ParseText(kBase + "[motor]\npreset = \"nxtway-gs\"\n[input]\ntau1 = 0.1\n");
  EXPECT_TRUE(t.run.plant.motor.has_value());
  EXPECT_EQ(t.run.input.quantity, InputQuantity::kTorque);
  EXPECT_EQ(t.run.input.signal.value1, 0.1);
  EXPECT_EQ(ParseText(kBase + "[input]\nquantity = \"torque\"\ntau2 = 2\n").run.input.signal.value2,
            2.0);
}

// A template parsed once (sweeps, regions of attraction) gives for any overrides what a fresh
// parse of the text gives: the same scenario (its canonical TOML, which spells out every field,
// [controller] and the rest included) or the same error, also for an error in the text or in a
// fixed override.
TEST(Scenario, TemplateEqualsAFreshParse) {
  const std::string text = ReadFile(ExamplesDir() / "balance_lqr.toml");
  const std::string name = "balance_lqr.toml";
  const std::vector<std::string> fixed = {"simulation.duration=3", "estimator.type=true_state",
                                          "sensors.enabled=false"};
  const auto with_fixed = [&](const std::vector<std::string>& o) {
    std::vector<std::string> all = fixed;
    all.insert(all.end(), o.begin(), o.end());
    return all;
  };
  const scenario::Template t(text, name, fixed, ExamplesDir());
  const std::vector<std::vector<std::string>> per_run = {
      {},
      {"robot.m_ch=4.5", "initial.gamma=0.3"},
      {"controller.q=[1, 1, 20, 1, 0.1, 0.1]"},
      {"model.variant=conventional", "events.pitch_limit=pi/3"}};
  for (const auto& o : per_run) {
    SCOPED_TRACE(o.empty() ? "no per-run override" : o.front());
    EXPECT_EQ(scenario::ToToml(t.With(o)),
              scenario::ToToml(scenario::Parse(text, name, with_fixed(o), ExamplesDir())));
  }
  // With leaves the template as it was: the first case again after the others.
  EXPECT_EQ(scenario::ToToml(t.With(per_run[0])),
            scenario::ToToml(scenario::Parse(text, name, fixed, ExamplesDir())));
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
  expect_same(value, ParseErrorOf(text, with_fixed({"robot.m_ch=-1"}), name, ExamplesDir()));
  const std::string bad_text = text + "\n[checks]\nfriction_coefficient = -2\n";
  const scenario::Template bad_in_text(bad_text, name, fixed, ExamplesDir());
  const scenario::ScenarioError in_text = error_of(bad_in_text, {"initial.gamma=0.1"});
  EXPECT_EQ(in_text.file, name);
  expect_same(in_text,
              ParseErrorOf(bad_text, with_fixed({"initial.gamma=0.1"}), name, ExamplesDir()));
  const scenario::Template bad_fixed(text, name, std::vector<std::string>{"robot.nope=1"},
                                     ExamplesDir());
  expect_same(error_of(bad_fixed, {}), ParseErrorOf(text, {"robot.nope=1"}, name, ExamplesDir()));
  expect_same(error_of(bad_fixed, {"initial.gamma=0.1"}),
              ParseErrorOf(text, {"robot.nope=1"}, name, ExamplesDir()));
  const std::string broken = kBase + "[initial\n";
  const scenario::ScenarioError syntax = error_of(scenario::Template(broken, "t.toml"), {});
  EXPECT_EQ(syntax.line, 6);
  expect_same(syntax, ParseErrorOf(broken));
}

}  // namespace
}  // namespace twip
