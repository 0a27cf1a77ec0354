// The simulation API without files: a default RunSpec runs, Validate names each violated field by
// its scenario key, and Simulate refuses what Validate rejects.
#include "twip/sim/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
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

// The errors of `spec` whose field is `field`.
std::vector<FieldError> ErrorsOf(const sim::RunSpec& spec, const std::string& field) {
  std::vector<FieldError> out;
  for (const FieldError& e : sim::Validate(spec))
    if (e.field == field) out.push_back(e);
  return out;
}

TEST(RunSpec, WorkBeyondTheStepLimitIsRefusedBeforeTheRun) {
  // 10 s at a 1e12 Hz controller would never end; an RK4 step of 1e-300 would spend the
  // solver's 1e8 steps and fail; sensors at 1e9 Hz need 1e10 samples. Each names its field and
  // the count; at the limit itself (1e8 ticks) the run is accepted.
  sim::RunSpec spec;
  spec.solver.method = numerics::Method::kRk4;
  spec.solver.step = 1e-300;
  auto e = ErrorsOf(spec, "simulation.step");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].message,
            "gives 1e+301 RK4 steps over the 10 s duration; at most 1e8 are supported");
  spec.solver.step = 1e-7;  // exactly 1e8 steps
  EXPECT_TRUE(ErrorsOf(spec, "simulation.step").empty());

  sim::RunSpec loop;
  loop.loop.emplace().controller.rate = 1e12;
  e = ErrorsOf(loop, "controller.rate");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].message,
            "gives 1e+13 controller ticks over the 10 s duration; at most 1e8 are supported");
  EXPECT_THROW(sim::SimulateClosedLoop(loop), SpecError);
  loop.loop->controller.rate = 1e7;  // 1e8 ticks
  EXPECT_TRUE(ErrorsOf(loop, "controller.rate").empty());
  loop.loop->controller.rate = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorsOf(loop, "controller.rate").back().message,
            "gives inf controller ticks over the 10 s duration; at most 1e8 are supported");

  loop.loop->controller.rate = 200;
  loop.loop->sensors.enabled = true;
  loop.loop->sensors.imu.rate = 1e9;
  EXPECT_EQ(ErrorsOf(loop, "sensors.imu_rate").size(), 1u);
  EXPECT_TRUE(ErrorsOf(loop, "sensors.encoder_rate").empty());

  sim::RunSpec dopri;
  dopri.solver.max_step = 1e-12;
  EXPECT_EQ(ErrorsOf(dopri, "simulation.max_step").size(), 1u);
}

TEST(RunSpec, ARunWhoseSignalsOverflowFailsNamingTheSignal) {
  // A 1e308 m wheel keeps the state finite (at rest), but the contact forces overflow at once:
  // the run fails at t = 0 naming the first such signal, where it completed before.
  sim::RunSpec spec;
  spec.solver.duration = 0.1;
  spec.plant.robot.r_w = 1e308;
  const sim::SimulationResult r = sim::Simulate(spec);
  EXPECT_EQ(r.status, numerics::OdeStatus::kNonFinite);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.message.rfind("the signal N1 is NaN at t = 0 s", 0), 0u) << r.message;
  // mu is infinite where a wheel leaves the floor by definition: such a run still completes
  // (the Table 6 case, whose wheel lifts off, is in the scenario tests).
  const sim::Signal* mu = nullptr;
  for (const sim::Signal& s : sim::Signals(false, false))
    if (s.name == "mu1") mu = &s;
  ASSERT_NE(mu, nullptr);
  EXPECT_TRUE(mu->may_be_infinite);
}

}  // namespace
}  // namespace twip
