// A closed loop stepped one controller tick at a time by its caller: the loop of
// SimulateClosedLoop (sensors, estimator, references, zero-order hold, delay, limits, loads,
// events) with the commands given from outside at each tick. What an environment for learning
// controllers steps (the Python package's VectorEnv).
#pragma once

#include <memory>
#include <span>

#include "twip/sim/simulate.hpp"
#include "twip/sim/spec.hpp"

namespace twip::sim {

class TickStepper {
 public:
  /// The run of `spec` (which must have a closed loop; Validate must accept it) up to its first
  /// controller tick at t = 0. spec.loop->controller gives the loop's rate, delay, output and
  /// torque_limit; its type and gains are not used. Throws SpecError as SimulateClosedLoop.
  /// The spec is copied.
  explicit TickStepper(const RunSpec& spec);
  ~TickStepper();
  TickStepper(TickStepper&&) noexcept;
  TickStepper& operator=(TickStepper&&) noexcept;

  /// Applies `command` (wheel torques [N m] or voltages [V], before the limits) as the command
  /// of the current tick, then integrates up to the next tick, or to the end of the run (its
  /// duration, a terminal event, a numerical failure). Returns false when the run has ended.
  /// Called after the end it does nothing and returns false.
  ///
  /// The run equals SimulateClosedLoop(spec, c) bit for bit for a controller c that returns the
  /// same commands at the same ticks.
  bool Step(const InputValues& command);

  bool Done() const;
  /// Time of the current tick [s] (when Done, of the run's end).
  double t() const;
  /// The controller's state estimate at the current tick.
  const State& Estimate() const;
  /// The references at the current tick.
  const control::ReferenceValues& References() const;
  /// The true mechanical state at t().
  State TrueState() const;
  /// Whether the run ended on a terminal event (pitch limit, floor contact) or failed.
  bool Terminated() const;

  /// The run's result (samples, events, summary); the stepper is then done.
  SimulationResult Finish();

  struct Impl;

 private:
  friend void StepTogether(std::span<TickStepper* const> steppers,
                           std::span<const InputValues> commands);
  std::unique_ptr<Impl> impl_;
};

/// Step(commands[i]) on every steppers[i], with the same results bit for bit; those that can
/// share SIMD lanes are integrated together, up to kLaneCount at a time (twip/sim/batch.hpp):
/// runs that CanRunInLanes, have the SameTimeLine and are at the same time t() (runs of one
/// scenario that started together: the ticks of episodes started at different times do not
/// coincide to the bit). The others step on their own. Throws std::invalid_argument when the
/// sizes differ.
void StepTogether(std::span<TickStepper* const> steppers, std::span<const InputValues> commands);

}  // namespace twip::sim
