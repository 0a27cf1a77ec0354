// The sampled-data closed loop: a controller at its own rate with zero-order hold, computation
// delay and actuator limits; sensors at their own rates with seeded noise; an estimator; pushes,
// payload changes and a slope; the plant integrated between the instants where anything changes.
#pragma once

#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

#include <optional>
#include <span>
#include <vector>

namespace twip {

/// Runs a scenario with `closed_loop` set (Simulate() calls this for such scenarios).
///
/// Time line: every instant at which something happens — a controller tick k/rate, a sensor
/// sample, a delayed command taking effect, a push starting or ending, the payload change — ends
/// an integration segment; within a segment the command and the loads are constant, so the
/// integrator never steps over a discontinuity. At an instant, in this order: loads change,
/// delayed commands take effect, sensors sample the true state, the estimator updates, the
/// controller ticks (its command takes effect at once without delay). Samples on the output grid
/// show the plant after the instant's updates. The true state and the controller's view are both
/// recorded (Sample::loop). Bit-for-bit repeatable for a given scenario and seed.
/// Throws std::invalid_argument for an inconsistent set-up (the parser prevents those).
SimulationResult SimulateClosedLoop(const Scenario& scenario);

/// Whether SimulateClosedLoopLanes can run the scenario: a closed loop with torque or voltage
/// output integrated by RK4 (the plant of every lane is then sim::CalcTorquePlantTimeDerivatives
/// or sim::CalcDrivenPlantTimeDerivatives under the loads of sim::CalcLoadForces: a push, a
/// slope; a payload reloads the lane's robot at its instant).
bool CanRunInLanes(const Scenario& scenario);

/// Whether two scenarios have the same plant (torques, voltages without current states, or
/// voltages with them), the same time line (the same instants: controller rate, delay, sensor
/// rates, duration, output grid, RK4 step, push start and duration, payload time) and the same
/// variant and events, so that they can share the lanes of one batch. Robots, motors, initial
/// states, gains, references, seeds, push forces, slopes and payloads may differ.
bool SameTimeLine(const Scenario& a, const Scenario& b);

/// Runs up to sim::kLaneCount scenarios together, the plant of each in a SIMD lane
/// (sim/batch.hpp); everything else (sensors, estimator, controller, recording) is the code of
/// SimulateClosedLoop, lane by lane. Result i equals SimulateClosedLoop(*scenarios[i]) bit for
/// bit except wall_time. Throws std::invalid_argument if a scenario fails CanRunInLanes or
/// SameTimeLine with the first, or there are more than sim::kLaneCount.
std::vector<SimulationResult> SimulateClosedLoopLanes(std::span<const Scenario* const> scenarios);

/// For a group of runs (entries may be null: runs without a scenario): those that can share lanes
/// with the group's first such run (CanRunInLanes, SameTimeLine) are simulated together by
/// SimulateClosedLoopLanes when there are at least two (one lane alone is slower than the run on
/// its own); result k is set for them and empty for the others. If the batch throws (a
/// controller that cannot be designed for one robot), all are empty: run them on their own to
/// see which fails.
std::vector<std::optional<SimulationResult>> SimulateGroupInLanes(std::span<const Scenario* const> scenarios);

/// Plant parameters on a slope: the floor-normal gravity g cos(slope) (the along-floor part acts
/// as the loads of sim::CalcSlopeLoads).
Params ParamsOnSlope(const Params& p, double slope);

}  // namespace twip
