// The canonical TOML of a scenario (scenario::ToToml) reads back as the same scenario and
// writes back as the same text, for every example and for the cases that the examples leave out.
#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "support/scenario.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

using namespace twip::test;

struct RoundTripCase {
  std::string name;  // in the test's name (CTest shows the printed parameter)
  std::filesystem::path file;
  std::vector<std::string> overrides;
  std::string description;  // what the overrides make of it, if they set it
};

void PrintTo(const RoundTripCase& c, std::ostream* os) { *os << c.name; }

std::vector<RoundTripCase> Cases() {
  std::vector<RoundTripCase> cases;
  for (const std::string& file : ExampleScenarios()) {
    cases.push_back({file.substr(0, file.size() - 5), ExamplesDir() / file, {}, {}});
  }
  cases.push_back({"data_series_hold", ScenarioDataDir() / "series_hold.toml", {}, {}});
  cases.push_back({"data_series_voltage", ScenarioDataDir() / "series_voltage.toml", {}, {}});
  // A [motor] table with torque inputs is kept too.
  cases.push_back({"step_torque_with_motor",
                   ExamplesDir() / "step_torque.toml",
                   {"motor.preset=appendix-a", "motor.V_max=12", "motor.back_emf_side=motor_shaft"},
                   {}});
  // Every field's value away from its default, and a description with characters to escape.
  cases.push_back({"ghaffari2015_table6_with_overrides",
                   ExamplesDir() / "ghaffari2015_table6.toml",
                   {"robot.I1w=0.0123456789", "events.pitch_limit=pi/7",
                    "scenario.description=\"quote \\\" and\\ttab\"", "model.variant=conventional",
                    "initial.x=-1e-17", "simulation.integrator=rk4", "simulation.step=3e-4",
                    "events.floor_contact=false", "checks.friction_coefficient=0.35"},
                   "quote \" and\ttab"});
  return cases;
}

class ToTomlRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(ToTomlRoundTrip, ReadsBackTheSameScenarioAndWritesTheSameText) {
  const RoundTripCase& c = GetParam();
  const scenario::Scenario s = scenario::Load(c.file, c.overrides);
  if (!c.description.empty()) {
    EXPECT_EQ(s.description, c.description);
  }
  const std::string text = scenario::ToToml(s);
  // Parsed from another directory: the series path is absolute, so it still resolves.
  const scenario::Scenario back = scenario::Parse(text, s.source, {}, "/nonexistent");
  ExpectSame(s, back);
  EXPECT_EQ(scenario::ToToml(back), text);
  // Under another source name, the text after its first line (which names the source) is the
  // same: every [controller], [sensors], [estimator] and other table included.
  const scenario::Scenario other = scenario::Parse(text, "<round trip>");
  const auto body = [](const std::string& t) { return t.substr(t.find('\n')); };
  EXPECT_EQ(body(scenario::ToToml(other)), body(text));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ToTomlRoundTrip, ::testing::ValuesIn(Cases()));

}  // namespace
}  // namespace twip
