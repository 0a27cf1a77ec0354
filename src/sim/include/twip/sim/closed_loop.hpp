// The sampled-data closed loop: a controller at its own rate with zero-order hold, computation
// delay and actuator limits; sensors at their own rates with seeded noise; an estimator; pushes,
// payload changes and a slope; the plant integrated between the instants where anything changes.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "twip/control/controller.hpp"
#include "twip/estimation/estimators.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sim/spec.hpp"

namespace twip::sim {

/// Runs spec.loop with the caller's `controller` in place of the one spec.loop->controller
/// describes, and, when `estimator` is given, the caller's estimator in place of
/// spec.loop->estimator (it is fed the readings of spec.loop->sensors, which must be enabled).
/// spec.loop->controller still gives the loop's timing and actuator: rate, delay, output and
/// torque_limit (its type and gains are not used). Simulate(spec) is this with
/// MakeLoopController(spec).
///
/// Time line: every instant at which something happens — a controller tick k/rate, a sensor
/// sample, a delayed command taking effect, a push starting or ending, the payload change — ends
/// an integration segment; within a segment the command and the loads are constant, so the
/// integrator never steps over a discontinuity. At an instant, in this order: loads change,
/// delayed commands take effect, sensors sample the true state, the estimator updates, the
/// controller ticks (its command takes effect at once without delay). Samples on the output grid
/// show the plant after the instant's updates. The true state and the controller's view are both
/// recorded (Sample::loop). Bit-for-bit repeatable for a given spec, seed and controller.
/// The controller and estimator are called from this thread only, in time order.
/// Throws SpecError for a spec that Validate rejects or that has no loop.
SimulationResult SimulateClosedLoop(const RunSpec& spec, control::Controller& controller,
                                    estimation::Estimator* estimator = nullptr);

/// SimulateClosedLoop with MakeLoopController(spec) (what Simulate runs for a closed loop).
SimulationResult SimulateClosedLoop(const RunSpec& spec);

/// The controller that spec.loop->controller describes, designed for the nominal robot (no
/// payload, flat floor) and, for voltage output, its motors. Throws SpecError naming the field
/// ("controller.q", "controller.rate") when the design fails.
std::unique_ptr<control::Controller> MakeLoopController(const RunSpec& spec);

/// Whether SimulateClosedLoopLanes can run the spec: a closed loop with torque or voltage
/// output integrated by RK4 (the plant of every lane is then CalcTorquePlantTimeDerivatives or
/// CalcDrivenPlantTimeDerivatives under the loads of CalcLoadForces: a push, a slope; a payload
/// reloads the lane's robot at its instant).
bool CanRunInLanes(const RunSpec& spec);

/// Whether two specs have the same plant (torques, voltages without current states, or
/// voltages with them), the same time line (the same instants: controller rate, delay, sensor
/// rates, duration, output grid, RK4 step, push start and duration, payload time) and the same
/// variant and events, so that they can share the lanes of one batch. Robots, motors, initial
/// states, gains, references, seeds, push forces, slopes and payloads may differ.
bool SameTimeLine(const RunSpec& a, const RunSpec& b);

/// Runs up to kLaneCount specs together, the plant of each in a SIMD lane (twip/sim/batch.hpp);
/// everything else (sensors, estimator, controller, recording) is the code of SimulateClosedLoop,
/// lane by lane. Result i equals Simulate(*specs[i]) bit for bit except wall_time. Throws
/// std::invalid_argument if a spec fails CanRunInLanes or SameTimeLine with the first, or there
/// are more than kLaneCount; SpecError as Simulate.
std::vector<SimulationResult> SimulateClosedLoopLanes(std::span<const RunSpec* const> specs);

/// For a group of runs (entries may be null: runs without a spec): those that can share lanes
/// with the group's first such run (CanRunInLanes, SameTimeLine) are simulated together by
/// SimulateClosedLoopLanes when there are at least two (one lane alone is slower than the run on
/// its own); result k is set for them and empty for the others. If the batch throws (a
/// controller that cannot be designed for one robot), all are empty: run them on their own to
/// see which fails.
std::vector<std::optional<SimulationResult>> SimulateGroupInLanes(
    std::span<const RunSpec* const> specs);

/// Plant parameters on a slope: the floor-normal gravity g cos(slope) (the along-floor part acts
/// as the loads of CalcSlopeLoads).
Params ParamsOnSlope(const Params& p, double slope);

}  // namespace twip::sim
