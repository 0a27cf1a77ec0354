#include "support/scenario.hpp"

#include <gtest/gtest.h>

#include "support/expect.hpp"

namespace twip::test {

const std::string kBase =
    "[robot]\n"
    "preset = \"ghaffari2015\"\n"
    "[simulation]\n"
    "duration = 2.0\n"
    "output_step = 0.01\n";

scenario::Scenario ParseText(const std::string& text, std::vector<std::string> sets) {
  return scenario::Parse(text, "t.toml", sets);
}

scenario::ScenarioError ParseErrorOf(const std::string& text, std::vector<std::string> sets,
                                     std::string_view source,
                                     const std::filesystem::path& base_dir) {
  return ErrorOf<scenario::ScenarioError>([&] { scenario::Parse(text, source, sets, base_dir); },
                                          text)
      .value_or(scenario::ScenarioError("", -1, "", ""));
}

scenario::ScenarioError RunErrorOf(const std::string& text, std::string_view source) {
  return ErrorOf<scenario::ScenarioError>(
             [&] { scenario::CheckDesign(scenario::Parse(text, source)); }, text)
      .value_or(scenario::ScenarioError("", 0, "", ""));
}

void ExpectAt(const scenario::ScenarioError& e, std::string_view file, int line,
              std::string_view key) {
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
  const sim::RunSpec& ra = a.run;
  const sim::RunSpec& rb = b.run;
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.preset, b.preset);
  for (const ParamField& f : ParamFields()) {
    EXPECT_EQ(ra.plant.robot.*f.member, rb.plant.robot.*f.member) << f.name;
  }
  EXPECT_EQ(ra.plant.variant, rb.plant.variant);
  for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(ra.initial[i], rb.initial[i]) << kStateNames[i];
  EXPECT_EQ(ra.solver.duration, rb.solver.duration);
  EXPECT_EQ(ra.solver.output_step, rb.solver.output_step);
  EXPECT_EQ(ra.solver.method, rb.solver.method);
  EXPECT_EQ(ra.solver.Step(), rb.solver.Step());
  EXPECT_EQ(ra.solver.rtol, rb.solver.rtol);
  EXPECT_EQ(ra.solver.atol, rb.solver.atol);
  EXPECT_EQ(ra.solver.MaxStep(), rb.solver.MaxStep());
  EXPECT_EQ(a.motor_preset, b.motor_preset);
  ASSERT_EQ(ra.plant.motor.has_value(), rb.plant.motor.has_value());
  if (ra.plant.motor) {
    for (const drive::MotorParamField& f : drive::MotorParamFields()) {
      EXPECT_EQ((*ra.plant.motor).*f.member, (*rb.plant.motor).*f.member) << f.name;
    }
    EXPECT_EQ(ra.plant.motor->back_emf_side, rb.plant.motor->back_emf_side);
  }
  const sim::InputSignal& ia = ra.input.signal;
  const sim::InputSignal& ib = rb.input.signal;
  EXPECT_EQ(ra.input.quantity, rb.input.quantity);
  EXPECT_EQ(ia.kind, ib.kind);
  EXPECT_EQ(ia.value1, ib.value1);
  EXPECT_EQ(ia.value2, ib.value2);
  EXPECT_EQ(ia.before1, ib.before1);
  EXPECT_EQ(ia.before2, ib.before2);
  EXPECT_EQ(ia.t_step, ib.t_step);
  EXPECT_EQ(ia.times, ib.times);
  EXPECT_EQ(ia.series1, ib.series1);
  EXPECT_EQ(ia.series2, ib.series2);
  EXPECT_EQ(ia.hold, ib.hold);
  EXPECT_EQ(a.input_file, b.input_file);
  EXPECT_EQ(ra.events.pitch_limit, rb.events.pitch_limit);
  EXPECT_EQ(ra.events.floor_contact, rb.events.floor_contact);
  EXPECT_EQ(ra.checks.friction_coefficient, rb.checks.friction_coefficient);
}

}  // namespace twip::test
