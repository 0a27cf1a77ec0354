// The simulation API without files: a default RunSpec runs, Validate names each violated field by
// its scenario key, and Simulate refuses what Validate rejects.
#include "twip/sim/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "twip/sim/closed_loop.hpp"
#include "twip/sim/simulate.hpp"

namespace twip {
namespace {

std::vector<std::string> Fields(const std::vector<FieldError>& errors) {
  std::vector<std::string> f;
  for (const FieldError& e : errors) f.push_back(e.field);
  return f;
}

bool Has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(RunSpec, DefaultsRunAndUprightAtRestIsAnEquilibrium) {
  const sim::RunSpec spec;
  EXPECT_TRUE(sim::Validate(spec).empty());
  const sim::SimulationResult r = sim::Simulate(spec);
  ASSERT_TRUE(r.ok()) << r.message;
  // Upright, at rest, no torque: every derivative is exactly zero, so the state stays zero
  // (no round-off can enter), on the default grid 0, 0.01, ..., 10 s.
  ASSERT_EQ(r.samples.size(), 1001u);
  EXPECT_EQ(r.samples.back().t, 10.0);
  for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(r.samples.back().x[i], 0.0) << i;
}

TEST(RunSpec, ValidateNamesEachFieldByItsScenarioKey) {
  sim::RunSpec spec;
  spec.solver.duration = -1;
  spec.solver.output_step = 0;
  spec.plant.robot.m_ch = -2;
  spec.loop.emplace().controller.rate = -5;
  const std::vector<std::string> f = Fields(sim::Validate(spec));
  EXPECT_TRUE(Has(f, "simulation.duration"));
  EXPECT_TRUE(Has(f, "simulation.output_step"));
  EXPECT_TRUE(Has(f, "robot.m_ch"));
  EXPECT_TRUE(Has(f, "controller.rate"));
  EXPECT_THROW(sim::SimulateClosedLoop(spec), SpecError);
  spec.loop.reset();
  EXPECT_THROW(sim::Simulate(spec), SpecError);
}

TEST(RunSpec, RulesBetweenSectionsNameTheirField) {
  sim::RunSpec spec;
  spec.input.quantity = InputQuantity::kVoltage;  // voltages without [motor]
  const std::vector<std::string> f = Fields(sim::Validate(spec));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0], "input.quantity");
}

}  // namespace
}  // namespace twip
