// Errors of scenario files and overrides: one test per error kind, checking the file, line and
// key that the error names, and its message.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/files.hpp"
#include "support/scenario.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

// ---------------------------------------------------------------------------------------------
// Every table

TEST(ScenarioErrors, TomlSyntax) {
  const std::filesystem::path path = ScenarioDataDir() / "syntax_error.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 5, "simulation.duration");
    EXPECT_CONTAINS(e.what(), "TOML syntax error at column");
  }
  // Redefinition of a key, reported at the second definition.
  ExpectAt(ParseErrorOf(kBase + "duration = 3.0\n"), "t.toml", 6, "simulation.duration");
}

TEST(ScenarioErrors, UnknownTable) {
  const scenario::ScenarioError e = ParseErrorOf(kBase + "[intial]\nu = 1\n");
  ExpectAt(e, "t.toml", 6, "intial");
  EXPECT_CONTAINS(e.what(), "unknown table [intial]; did you mean 'initial'?");
  EXPECT_CONTAINS(e.what(), "valid tables: scenario, robot, motor, model, initial, simulation");
  // A key outside any table.
  const scenario::ScenarioError top = ParseErrorOf("name = \"x\"\n" + kBase);
  ExpectAt(top, "t.toml", 1, "name");
  EXPECT_CONTAINS(top.what(), "unknown top-level key 'name'");
}

TEST(ScenarioErrors, UnknownKey) {
  const scenario::ScenarioError e = ParseErrorOf(kBase + "[initial]\nu = 1\ngama = 0.1\n");
  ExpectAt(e, "t.toml", 8, "initial.gama");
  EXPECT_CONTAINS(e.what(), "unknown key 'gama' in [initial]; did you mean 'gamma'?");
  EXPECT_CONTAINS(e.what(), "valid keys: x, y, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot");
  // Far from every key: no suggestion.
  const scenario::ScenarioError far = ParseErrorOf(kBase + "[simulation.solver]\n");
  EXPECT_EQ(far.key, "simulation.solver");
  EXPECT_EQ(std::string(far.what()).find("did you mean"), std::string::npos) << far.what();
  // The first unknown key in the file is the one reported.
  const scenario::ScenarioError first =
      ParseErrorOf(kBase + "m_chh = 1\n[model]\nvarient = \"modified\"\n");
  ExpectAt(first, "t.toml", 6, "simulation.m_chh");
  // Robot parameter names are suggested too.
  EXPECT_CONTAINS(ParseErrorOf("[robot]\npreset = \"ghaffari2015\"\nIxx = 1\n").what(),
                  "did you mean 'I_xx'?");
}

TEST(ScenarioErrors, WrongType) {
  const scenario::ScenarioError e = ParseErrorOf(kBase + "[initial]\nu = \"fast\"\n");
  ExpectAt(e, "t.toml", 7, "initial.u");
  EXPECT_CONTAINS(e.what(), "wrong type: expected a number, found string \"fast\"");
  const scenario::ScenarioError angle = ParseErrorOf(kBase + "[initial]\ngamma = true\n");
  ExpectAt(angle, "t.toml", 7, "initial.gamma");
  EXPECT_CONTAINS(angle.what(),
                  "expected a number or a string such as \"pi/5\", found boolean true");
  const scenario::ScenarioError str = ParseErrorOf(kBase + "[model]\nvariant = 1\n");
  ExpectAt(str, "t.toml", 7, "model.variant");
  EXPECT_CONTAINS(str.what(), "expected a string, found integer 1");
  const scenario::ScenarioError boolean =
      ParseErrorOf(kBase + "[events]\nfloor_contact = \"yes\"\n");
  ExpectAt(boolean, "t.toml", 7, "events.floor_contact");
  EXPECT_CONTAINS(boolean.what(), "expected a boolean (true or false), found string \"yes\"");
  const scenario::ScenarioError table = ParseErrorOf("model = \"modified\"\n" + kBase);
  ExpectAt(table, "t.toml", 1, "model");
  EXPECT_CONTAINS(table.what(), "expected a table [model], found string");
  const scenario::ScenarioError array = ParseErrorOf(kBase + "[robot.m_ch]\n");
  EXPECT_EQ(array.key, "robot.m_ch");
  EXPECT_CONTAINS(array.what(), "found table");
}

TEST(ScenarioErrors, MissingRequired) {
  const scenario::ScenarioError preset = ParseErrorOf(
      "# robot\n\n[robot]\nm_ch = 4\n[simulation]\nduration = 1\n"
      "output_step = 0.1\n");
  ExpectAt(preset, "t.toml", 3, "robot.preset");
  EXPECT_CONTAINS(preset.what(), "missing required key");
  EXPECT_CONTAINS(preset.what(), "ghaffari2015, ghaffari2015-eq14");
  const scenario::ScenarioError no_robot =
      ParseErrorOf("[simulation]\nduration = 1\noutput_step = 0.1\n");
  ExpectAt(no_robot, "t.toml", 0, "robot.preset");
  EXPECT_CONTAINS(no_robot.what(), "missing required table [robot]");
  const scenario::ScenarioError duration =
      ParseErrorOf("[robot]\npreset = \"ghaffari2015\"\n\n[simulation]\noutput_step = 0.1\n");
  ExpectAt(duration, "t.toml", 4, "simulation.duration");
  const scenario::ScenarioError output =
      ParseErrorOf("[robot]\npreset = \"ghaffari2015\"\n[simulation]\nduration = 1\n");
  ExpectAt(output, "t.toml", 3, "simulation.output_step");
  ExpectAt(ParseErrorOf("[robot]\npreset = \"ghaffari2015\"\n"), "t.toml", 0,
           "simulation.duration");
  // A table that only an override created: the missing key is blamed on that override.
  const scenario::ScenarioError created =
      ParseErrorOf("[robot]\npreset = \"ghaffari2015\"\n", {"simulation.duration=1"});
  ExpectAt(created, "--set", 0, "simulation.output_step");
  EXPECT_EQ(created.override_text, "simulation.duration=1");
}

TEST(ScenarioErrors, UnknownPreset) {
  const scenario::ScenarioError e =
      ParseErrorOf("[robot]\npreset = \"ghafari2015\"\n[simulation]\n");
  ExpectAt(e, "t.toml", 2, "robot.preset");
  EXPECT_CONTAINS(e.what(),
                  "unknown preset 'ghafari2015'; did you mean 'ghaffari2015'? "
                  "(available: ghaffari2015, ghaffari2015-eq14, appendix-a, nxtway-gs)");
}

TEST(ScenarioErrors, UnknownChoices) {
  const scenario::ScenarioError v = ParseErrorOf(kBase + "[model]\nvariant = \"modifed\"\n");
  ExpectAt(v, "t.toml", 7, "model.variant");
  EXPECT_CONTAINS(v.what(),
                  "unknown variant 'modifed' (expected modified or conventional); "
                  "did you mean 'modified'?");
  const scenario::ScenarioError i = ParseErrorOf(kBase + "integrator = \"euler\"\n");
  ExpectAt(i, "t.toml", 6, "simulation.integrator");
  EXPECT_CONTAINS(i.what(), "unknown integrator 'euler' (expected rk4 or dopri5)");
  const scenario::ScenarioError t = ParseErrorOf(kBase + "[input]\ntype = \"ramp\"\n");
  ExpectAt(t, "t.toml", 7, "input.type");
  EXPECT_CONTAINS(t.what(), "unknown input type 'ramp' (expected constant, step or series)");
  const scenario::ScenarioError h = ParseErrorOf(kBase +
                                                 "[input]\ntype = \"series\"\nfile = \"x.csv\"\n"
                                                 "interpolation = \"cubic\"\n");
  ExpectAt(h, "t.toml", 9, "input.interpolation");
}

TEST(ScenarioErrors, NonPhysicalParameters) {
  const std::string robot =
      "[simulation]\nduration = 1\noutput_step = 0.1\n[robot]\n"
      "preset = \"ghaffari2015\"\n";  // [robot] at line 4, preset line 5
  const scenario::ScenarioError zero = ParseErrorOf(robot + "m_ch = 0\n");
  ExpectAt(zero, "t.toml", 6, "robot.m_ch");
  EXPECT_CONTAINS(zero.what(), "must be positive (got 0)");
  ExpectAt(ParseErrorOf(robot + "r_w = -0.3\n"), "t.toml", 6, "robot.r_w");
  const scenario::ScenarioError nan = ParseErrorOf(robot + "h = 0.2\nl = nan\n");
  ExpectAt(nan, "t.toml", 7, "robot.l");
  EXPECT_CONTAINS(nan.what(), "must be a finite number");
  ExpectAt(ParseErrorOf(robot + "I_zz = inf\n"), "t.toml", 6, "robot.I_zz");
  ExpectAt(ParseErrorOf(robot + "b_axle = -1\n"), "t.toml", 6, "robot.b_axle");
  // Zero is fine where the table allows it.
  EXPECT_EQ(ParseText(robot + "b_axle = 0\n").run.plant.robot.b_axle, 0.0);
}

TEST(ScenarioErrors, InertiaTriangleInequality) {
  // The violating inertia itself is set here.
  const scenario::ScenarioError self = ParseErrorOf(
      "[robot]\npreset = \"ghaffari2015\"\nI_xx = 1.0\n[simulation]\nduration = 1\n"
      "output_step = 0.1\n");
  ExpectAt(self, "t.toml", 3, "robot.I_xx");
  EXPECT_CONTAINS(self.what(), "triangle inequality");
  // Another inertia set here makes the preset's I_xx violate it: that line is blamed, and the
  // message says where I_xx came from.
  const std::filesystem::path path = ScenarioDataDir() / "bad_inertia.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 4, "robot.I_yy");
    EXPECT_CONTAINS(e.what(), "I_xx violates the triangle inequality");
    EXPECT_CONTAINS(e.what(), "I_xx = 0.068 is the value of preset 'ghaffari2015'");
  }
  // The wheel: I1w <= 2*I2w.
  const scenario::ScenarioError wheel = ParseErrorOf(kBase, {"robot.I2w=0.001"});
  ExpectAt(wheel, "--set", 0, "robot.I2w");
  EXPECT_CONTAINS(wheel.what(), "I1w violates the triangle inequality of the wheel");
}

TEST(ScenarioErrors, SimulationValues) {
  const std::string head = "[robot]\npreset = \"ghaffari2015\"\n[simulation]\n";  // lines 1-3
  const auto err = [&](const std::string& body) { return ParseErrorOf(head + body); };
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
  ExpectAt(err("duration = 1\noutput_step = 0.1\natol = -1e-12\n"), "t.toml", 6, "simulation.atol");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nmax_step = 0\n"), "t.toml", 6,
           "simulation.max_step");
  const scenario::ScenarioError rk4 =
      err("duration = 1\noutput_step = 0.1\nintegrator = \"rk4\"\nstep = 0.2\n");
  ExpectAt(rk4, "t.toml", 7, "simulation.step");
  EXPECT_CONTAINS(rk4.what(), "must be <= output_step (0.1 s) for the fixed-step rk4 integrator");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nintegrator = \"rk4\"\nstep = 0\n"), "t.toml", 7,
           "simulation.step");
  ExpectAt(err("duration = 1\noutput_step = 0.1\nstep = -1\n"), "t.toml", 6, "simulation.step");
  // dopri5: step is only the initial step, 0 = automatic, and may exceed output_step.
  EXPECT_EQ(ParseText(head + "duration = 1\noutput_step = 0.1\nstep = 0\n").run.solver.Step(), 0.0);
  EXPECT_EQ(ParseText(head + "duration = 1\noutput_step = 0.1\nstep = 0.5\n").run.solver.Step(),
            0.5);
}

TEST(ScenarioErrors, InitialEventsChecksValues) {
  ExpectAt(ParseErrorOf(kBase + "[initial]\nu = nan\n"), "t.toml", 7, "initial.u");
  const scenario::ScenarioError pi = ParseErrorOf(kBase + "[initial]\n\ngamma = \"pie/2\"\n");
  ExpectAt(pi, "t.toml", 8, "initial.gamma");
  EXPECT_CONTAINS(pi.what(), "cannot read \"pie/2\" as an angle");
  const scenario::ScenarioError lim = ParseErrorOf(kBase + "[events]\npitch_limit = 4\n");
  ExpectAt(lim, "t.toml", 7, "events.pitch_limit");
  EXPECT_CONTAINS(lim.what(), "must be in (0, pi] rad, got 4");
  ExpectAt(ParseErrorOf(kBase + "[events]\npitch_limit = 0\n"), "t.toml", 7, "events.pitch_limit");
  EXPECT_EQ(ParseText(kBase + "[events]\npitch_limit = \"pi\"\n").run.events.pitch_limit, M_PI);
  ExpectAt(ParseErrorOf(kBase + "[checks]\nfriction_coefficient = 0\n"), "t.toml", 7,
           "checks.friction_coefficient");
  ExpectAt(ParseErrorOf(kBase + "[scenario]\nname = \"\"\n"), "t.toml", 7, "scenario.name");
}

TEST(ScenarioErrors, InputKeysAndValues) {
  const scenario::ScenarioError unused =
      ParseErrorOf(kBase + "[input]\ntype = \"constant\"\nt_step = 1\n");
  ExpectAt(unused, "t.toml", 8, "input.t_step");
  EXPECT_CONTAINS(unused.what(),
                  "not used by input type 'constant' (its keys: type, quantity, tau1, tau2)");
  const scenario::ScenarioError t_step =
      ParseErrorOf(kBase + "[input]\ntype = \"step\"\ntau1 = 1\n");
  ExpectAt(t_step, "t.toml", 7, "input.t_step");
  EXPECT_CONTAINS(t_step.what(), "input type 'step' needs t_step");
  ExpectAt(ParseErrorOf(kBase + "[input]\ntype = \"step\"\nt_step = -1\n"), "t.toml", 8,
           "input.t_step");
  ExpectAt(ParseErrorOf(kBase + "[input]\ntau2 = inf\n"), "t.toml", 7, "input.tau2");
  ExpectAt(ParseErrorOf(kBase + "[input]\ntype = \"series\"\n"), "t.toml", 7, "input.file");
  const scenario::ScenarioError missing = ParseErrorOf(
      kBase + "[input]\ntype = \"series\"\nfile = \"nope.csv\"\n", {}, "t.toml", ScenarioDataDir());
  ExpectAt(missing, "t.toml", 8, "input.file");
  EXPECT_CONTAINS(missing.what(), "cannot open torque series 'nope.csv'");
}

TEST(ScenarioErrors, SeriesCsv) {
  const auto csv_error = [](const std::string& csv) {
    return ParseErrorOf(kBase + "[input]\ntype = \"series\"\nfile = \"" + csv + "\"\n", {},
                        "t.toml", ScenarioDataDir());
  };
  const auto path = [](const std::string& csv) {
    return (ScenarioDataDir() / csv).lexically_normal().string();
  };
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
  const scenario::ScenarioError variant = ParseErrorOf(kBase, {"model.variant=foo"});
  ExpectAt(variant, "--set", 0, "model.variant");
  EXPECT_STREQ(variant.what(),
               "--set model.variant=foo: model.variant: unknown variant 'foo' "
               "(expected modified or conventional)");
  const scenario::ScenarioError key = ParseErrorOf(kBase, {"initial.gama=1"});
  ExpectAt(key, "--set", 0, "initial.gama");
  EXPECT_CONTAINS(key.what(), "did you mean 'gamma'?");
  const scenario::ScenarioError table = ParseErrorOf(kBase, {"simulaton.duration=1"});
  ExpectAt(table, "--set", 0, "simulaton.duration");
  EXPECT_CONTAINS(table.what(), "did you mean 'simulation'?");
  const scenario::ScenarioError form = ParseErrorOf(kBase, {"duration=1"});
  ExpectAt(form, "--set", 0, "duration");
  EXPECT_CONTAINS(form.what(), "KEY must be of the form table.key");
  ExpectAt(ParseErrorOf(kBase, {"simulation.duration"}), "--set", 0, "simulation.duration");
  const scenario::ScenarioError type = ParseErrorOf(kBase, {"simulation.duration=abc"});
  ExpectAt(type, "--set", 0, "simulation.duration");
  EXPECT_CONTAINS(type.what(), "expected a number, found string \"abc\"");
  ExpectAt(ParseErrorOf(kBase, {"robot.m_ch=-2"}), "--set", 0, "robot.m_ch");
  ExpectAt(ParseErrorOf(kBase, {"robot.preset=nope"}), "--set", 0, "robot.preset");
  ExpectAt(ParseErrorOf(kBase, {"initial.gamma=pi/x"}), "--set", 0, "initial.gamma");
  // A file error is still reported at its line when an unrelated key is overridden.
  ExpectAt(ParseErrorOf(kBase + "[model]\nvariant = \"x\"\n", {"robot.m_ch=4"}), "t.toml", 7,
           "model.variant");
  // The override fixes the file's error: it replaces the value before validation.
  EXPECT_EQ(ParseText(kBase + "[model]\nvariant = \"x\"\n", {"model.variant=conventional"})
                .run.plant.variant,
            Variant::kConventional);
}

TEST(ScenarioErrors, UnreadableFile) {
  const std::filesystem::path path = ScenarioDataDir() / "does_not_exist.toml";
  try {
    scenario::Load(path);
    FAIL();
  } catch (const scenario::ScenarioError& e) {
    ExpectAt(e, path.string(), 0, "");
    EXPECT_CONTAINS(e.what(), "cannot read the scenario file");
  }
}

// ---------------------------------------------------------------------------------------------
// [motor] and voltage inputs

TEST(ScenarioMotorErrors, PresetKey) {
  // kBase is lines 1-5: [motor] at line 6.
  const scenario::ScenarioError none = ParseErrorOf(kBase + "[motor]\nL = 0\n");
  ExpectAt(none, "t.toml", 6, "motor.preset");
  EXPECT_CONTAINS(none.what(), "missing required key (available presets: appendix-a, nxtway-gs)");
  const scenario::ScenarioError unknown = ParseErrorOf(kBase + "[motor]\npreset = \"apendix-a\"\n");
  ExpectAt(unknown, "t.toml", 7, "motor.preset");
  EXPECT_CONTAINS(unknown.what(),
                  "unknown preset 'apendix-a'; did you mean 'appendix-a'? "
                  "(available: appendix-a, nxtway-gs)");
  // The robot presets without motors are not motor presets.
  ExpectAt(ParseErrorOf(kBase + "[motor]\npreset = \"ghaffari2015\"\n"), "t.toml", 7,
           "motor.preset");
  ExpectAt(ParseErrorOf(kBase + "[motor]\npreset = 3\n"), "t.toml", 7, "motor.preset");
  // A table created by --set without a preset: blamed on that override.
  const scenario::ScenarioError created = ParseErrorOf(kBase, {"motor.L=0"});
  ExpectAt(created, "--set", 0, "motor.preset");
  EXPECT_EQ(created.override_text, "motor.L=0");
  ExpectAt(ParseErrorOf(kBase, {"motor.preset=nope"}), "--set", 0, "motor.preset");
}

TEST(ScenarioMotorErrors, UnknownKeyAndTable) {
  const scenario::ScenarioError key =
      ParseErrorOf(kBase + "[motor]\npreset = \"appendix-a\"\nKt = 1\n");
  ExpectAt(key, "t.toml", 8, "motor.Kt");
  EXPECT_CONTAINS(key.what(),
                  "unknown key 'Kt' in [motor]; did you mean 'K_t'? (valid keys: "
                  "preset, L, R, K_t, K_e, n1, V_max, back_emf_side)");
  ExpectAt(ParseErrorOf(kBase, {"motor.Vmax=2"}), "--set", 0, "motor.Vmax");
  const scenario::ScenarioError table = ParseErrorOf(kBase + "[motors]\npreset = \"appendix-a\"\n");
  ExpectAt(table, "t.toml", 6, "motors");
  EXPECT_CONTAINS(table.what(), "did you mean 'motor'?");
}

TEST(ScenarioMotorErrors, NonPhysicalValues) {
  const std::string motor = kBase + "[motor]\npreset = \"appendix-a\"\n";  // preset: line 7
  const scenario::ScenarioError r = ParseErrorOf(motor + "R = 0\n");
  ExpectAt(r, "t.toml", 8, "motor.R");
  EXPECT_CONTAINS(r.what(), "must be positive (got 0)");
  const scenario::ScenarioError l = ParseErrorOf(motor + "R = 1\nL = -1e-3\n");
  ExpectAt(l, "t.toml", 9, "motor.L");
  EXPECT_CONTAINS(l.what(), "must not be negative (got -0.001)");
  ExpectAt(ParseErrorOf(motor + "K_t = -0.1\n"), "t.toml", 8, "motor.K_t");
  ExpectAt(ParseErrorOf(motor + "K_e = nan\n"), "t.toml", 8, "motor.K_e");
  const scenario::ScenarioError n1 = ParseErrorOf(motor + "n1 = inf\n");
  ExpectAt(n1, "t.toml", 8, "motor.n1");
  EXPECT_CONTAINS(n1.what(), "must be a finite number (got inf)");
  ExpectAt(ParseErrorOf(motor + "V_max = 0\n"), "t.toml", 8, "motor.V_max");
  const scenario::ScenarioError vneg = ParseErrorOf(motor + "V_max = -inf\n");
  ExpectAt(vneg, "t.toml", 8, "motor.V_max");
  EXPECT_CONTAINS(vneg.what(), "must be a positive number or inf (got -inf)");
  const scenario::ScenarioError type = ParseErrorOf(motor + "L = \"1 mH\"\n");
  ExpectAt(type, "t.toml", 8, "motor.L");
  EXPECT_CONTAINS(type.what(), "wrong type: expected a number, found string \"1 mH\"");
  const scenario::ScenarioError side = ParseErrorOf(motor + "back_emf_side = \"motorshaft\"\n");
  ExpectAt(side, "t.toml", 8, "motor.back_emf_side");
  EXPECT_CONTAINS(side.what(),
                  "unknown back-EMF side 'motorshaft' (expected motor_shaft or "
                  "wheel_side); did you mean 'motor_shaft'?");
  ExpectAt(ParseErrorOf(motor + "back_emf_side = true\n"), "t.toml", 8, "motor.back_emf_side");
  const scenario::ScenarioError set = ParseErrorOf(motor, {"motor.R=-1"});
  ExpectAt(set, "--set", 0, "motor.R");
  EXPECT_STREQ(set.what(), "--set motor.R=-1: motor.R: must be positive (got -1)");
  ExpectAt(ParseErrorOf(motor, {"motor.back_emf_side=rotor"}), "--set", 0, "motor.back_emf_side");
}

TEST(ScenarioMotorErrors, InputQuantityAndChannels) {
  const std::string motor = kBase + "[motor]\npreset = \"appendix-a\"\n";  // lines 1-7
  const scenario::ScenarioError q = ParseErrorOf(motor + "[input]\nquantity = \"current\"\n");
  ExpectAt(q, "t.toml", 9, "input.quantity");
  EXPECT_CONTAINS(q.what(), "unknown input quantity 'current' (expected torque or voltage)");
  // Voltage inputs need motors: the quantity's line is blamed, in the file or on --set.
  const scenario::ScenarioError no_motor =
      ParseErrorOf(kBase + "[input]\nquantity = \"voltage\"\nV1 = 1\n");
  ExpectAt(no_motor, "t.toml", 7, "input.quantity");
  EXPECT_CONTAINS(no_motor.what(),
                  "input quantity 'voltage' needs a [motor] table (preset = one "
                  "of: appendix-a, nxtway-gs)");
  ExpectAt(ParseErrorOf(kBase, {"input.quantity=voltage"}), "--set", 0, "input.quantity");
  // A channel of the other quantity, at its line.
  const scenario::ScenarioError v_in_torque =
      ParseErrorOf(motor + "[input]\ntype = \"constant\"\nV1 = 1\n");
  ExpectAt(v_in_torque, "t.toml", 10, "input.V1");
  EXPECT_CONTAINS(v_in_torque.what(),
                  "is a channel of input quantity 'voltage', but the quantity "
                  "is 'torque' (the default): its channels are tau1, tau2");
  const scenario::ScenarioError tau_in_voltage =
      ParseErrorOf(motor +
                   "[input]\nquantity = \"voltage\"\ntype = \"step\"\nt_step = 1\n"
                   "tau2_before = 1\n");
  ExpectAt(tau_in_voltage, "t.toml", 12, "input.tau2_before");
  EXPECT_CONTAINS(tau_in_voltage.what(), "but the quantity is 'voltage': its channels are V1, V2");
  ExpectAt(ParseErrorOf(motor, {"input.V2=1"}), "--set", 0, "input.V2");
  // A voltage key the type does not use.
  const scenario::ScenarioError unused =
      ParseErrorOf(motor + "[input]\nquantity = \"voltage\"\nV1_before = 1\n");
  ExpectAt(unused, "t.toml", 10, "input.V1_before");
  EXPECT_CONTAINS(unused.what(),
                  "not used by input type 'constant' (its keys: type, quantity, "
                  "V1, V2)");
  // Values of the voltage channels are checked like the torques.
  ExpectAt(ParseErrorOf(motor + "[input]\nquantity = \"voltage\"\nV2 = inf\n"), "t.toml", 10,
           "input.V2");
  ExpectAt(ParseErrorOf(motor + "[input]\nquantity = \"voltage\"\nV1 = \"1 V\"\n"), "t.toml", 10,
           "input.V1");
  const scenario::ScenarioError step =
      ParseErrorOf(motor +
                   "[input]\nquantity = \"voltage\"\ntype = \"step\"\n"
                   "V1 = 1\n");
  ExpectAt(step, "t.toml", 10, "input.t_step");
  ExpectAt(ParseErrorOf(motor + "[input]\nquantity = 1\n"), "t.toml", 9, "input.quantity");
}

}  // namespace
}  // namespace twip
