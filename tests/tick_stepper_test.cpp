// The closed loop stepped tick by tick from outside (sim::TickStepper): a stepper fed a
// controller's commands is SimulateClosedLoop with that controller, bit for bit; and steppers
// stepped together in SIMD lanes (StepTogether) are the same as stepped one by one, for torque and
// voltage plants, through falls and the end of the run.
#include "twip/sim/tick_stepper.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "support/files.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip {
namespace {

using namespace twip::test;

scenario::Scenario Example(const char* name, std::vector<std::string> sets = {}) {
  return scenario::Load(ExamplesDir() / name, sets);
}

// Steps a stepper with the commands `controller` computes from the stepper's view until the end.
State RunWithController(const sim::RunSpec& spec, control::Controller& controller, long& ticks) {
  sim::TickStepper s(spec);
  ticks = 0;
  while (!s.Done()) {
    const InputValues c = controller.Compute(s.t(), s.Estimate(), s.References());
    ++ticks;
    s.Step(c);
  }
  return s.TrueState();
}

TEST(TickStepper, FedAControllerIsThatControllersClosedLoop) {
  // LQR without integral action (its Applied does nothing), with sensors, a Kalman filter, delay
  // and limits; and the voltage-driven LQR.
  for (const char* name : {"balance_lqr.toml", "balance_lqr_voltage.toml", "balance_place.toml"}) {
    const scenario::Scenario sc = Example(name, {"simulation.duration=1.5"});
    const std::unique_ptr<control::Controller> a = sim::MakeLoopController(sc.run);
    const sim::SimulationResult ref = sim::SimulateClosedLoop(sc.run, *a);
    const std::unique_ptr<control::Controller> b = sim::MakeLoopController(sc.run);
    long ticks = 0;
    const State x = RunWithController(sc.run, *b, ticks);
    // The loop also ticks at the run's last instant, whose command never acts.
    EXPECT_EQ(ticks + 1, ref.closed_loop->ticks) << name;
    for (int i = 0; i < kStateSize; ++i)
      EXPECT_EQ(x[i], ref.samples.back().x[i]) << name << " state " << i;
  }
}

TEST(TickStepper, StepTogetherEqualsSteppingOneByOne) {
  for (const char* name :
       {"balance_lqr.toml", "balance_lqr_voltage.toml", "balance_pid_voltage.toml"}) {
    // 11 runs: one lane batch of 8 and a remainder of 3; those released far from upright fall.
    std::vector<scenario::Scenario> scs;
    for (int k = 0; k < 11; ++k)
      scs.push_back(
          Example(name, {"simulation.duration=1", "initial.gamma=" + std::to_string(0.15 * k),
                         "initial.gamma_dot=" + std::to_string(0.5 * k),
                         "sensors.seed=" + std::to_string(k + 1)}));
    // The commands: each run's own controller on the estimates of the runs stepped alone.
    std::vector<sim::TickStepper> alone, together;
    std::vector<std::unique_ptr<control::Controller>> controllers;
    for (const auto& sc : scs) {
      alone.emplace_back(sc.run), together.emplace_back(sc.run);
      controllers.push_back(sim::MakeLoopController(sc.run));
    }
    std::vector<sim::TickStepper*> ptrs;
    for (auto& s : together) ptrs.push_back(&s);
    for (int tick = 0; tick < 200; ++tick) {
      std::vector<InputValues> commands;
      for (std::size_t k = 0; k < alone.size(); ++k) {
        const InputValues c =
            controllers[k]->Compute(alone[k].t(), alone[k].Estimate(), alone[k].References());
        commands.push_back(c);
        alone[k].Step(c);
      }
      sim::StepTogether(ptrs, commands);
      for (std::size_t k = 0; k < alone.size(); ++k) {
        ASSERT_EQ(alone[k].Done(), together[k].Done()) << name << " run " << k << " tick " << tick;
        ASSERT_EQ(alone[k].t(), together[k].t());
        for (int i = 0; i < kStateSize; ++i) {
          ASSERT_EQ(alone[k].TrueState()[i], together[k].TrueState()[i])
              << name << " run " << k << " tick " << tick << " state " << i;
          ASSERT_EQ(alone[k].Estimate()[i], together[k].Estimate()[i]);
        }
      }
    }
    int fell = 0;
    for (auto& s : alone) fell += s.Terminated();
    EXPECT_GT(fell, 0) << name;  // the comparison went through falls
    EXPECT_LT(fell, 11) << name;
  }
}

TEST(TickStepper, RefusesAnOpenLoop) {
  const scenario::Scenario sc = scenario::Parse(scenario::DefaultText(), "<built-in>");
  EXPECT_THROW(sim::TickStepper{sc.run}, SpecError);
}

}  // namespace
}  // namespace twip
