// The closed loop of up to 8 runs with their plants in SIMD lanes (SimulateClosedLoopLanes): the
// runs' loops are LoopRun (loop_run.hpp, the code of a single run), the plants' steps the lane
// kernels of sim/batch.hpp, for torque-driven and voltage-driven plants alike.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lane_segment.hpp"
#include "twip/numerics/fpu.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::sim {
namespace {

using detail::kInf;
using detail::LanePlant;
using detail::LanePlantOf;
using detail::LoopRun;

// The runs of SimulateClosedLoopLanes, all with plant P8.
template <class P8>
std::vector<SimulationResult> RunInLanes(std::span<const RunSpec* const> specs) {
  using Run = LoopRun<P8::kN>;
  constexpr bool kVoltage = !std::is_same_v<P8, TorquePlantLanes>;
  const numerics::ScopedFlushDenormals flush_denormals;
  std::vector<std::unique_ptr<control::Controller>> controllers;
  std::vector<std::unique_ptr<Run>> runs;
  std::vector<double> safe;
  for (const RunSpec* spec : specs) {
    controllers.push_back(detail::DesignLoopController(*spec));
    runs.push_back(std::make_unique<Run>(*spec, kVoltage ? &*spec->plant.motor : nullptr,
                                         *controllers.back(), nullptr));
    safe.push_back(detail::SafePitch(spec->events, spec->plant.robot, runs.back()->Events()));
  }
  std::vector<Run*> lanes;
  for (auto& r : runs) lanes.push_back(r.get());
  detail::LaneWorkspace<P8> workspace;
  detail::LaneSegments<P8>(lanes, safe, workspace, [](int) { return true; });
  std::vector<SimulationResult> out;
  for (auto& r : runs) out.push_back(r->Finish());
  return out;
}

}  // namespace

bool CanRunInLanes(const RunSpec& spec) {
  return LanePlantOf(spec) && spec.solver.method == numerics::Method::kRk4;
}

bool SameTimeLine(const RunSpec& a, const RunSpec& b) {
  if (!a.loop || !b.loop || LanePlantOf(a) != LanePlantOf(b)) return false;
  const ClosedLoopSpec& ca = *a.loop;
  const ClosedLoopSpec& cb = *b.loop;
  const auto imu_period = [](const ClosedLoopSpec& c) {
    return c.sensors.enabled ? 1 / c.sensors.imu.rate : kInf;
  };
  const auto enc_period = [](const ClosedLoopSpec& c) {
    return c.sensors.enabled ? 1 / c.sensors.encoders.rate : kInf;
  };
  // A push's start and end and a payload's time are instants too (their forces and masses may
  // differ from lane to lane).
  const auto push_times = [](const ClosedLoopSpec& c) {
    return c.disturbance.push ? std::array{c.disturbance.push->t, c.disturbance.push->duration}
                              : std::array{kInf, kInf};
  };
  const auto payload_time = [](const ClosedLoopSpec& c) {
    return c.disturbance.payload ? c.disturbance.payload->t : kInf;
  };
  const SolverSpec &sa = a.solver, &sb = b.solver;
  return a.plant.variant == b.plant.variant && sa.method == sb.method && sa.Step() == sb.Step() &&
         sa.duration == sb.duration && sa.output_step == sb.output_step &&
         a.events.pitch_limit == b.events.pitch_limit &&
         a.events.floor_contact == b.events.floor_contact &&
         ca.controller.rate == cb.controller.rate && ca.controller.delay == cb.controller.delay &&
         imu_period(ca) == imu_period(cb) && enc_period(ca) == enc_period(cb) &&
         push_times(ca) == push_times(cb) && payload_time(ca) == payload_time(cb);
}

std::vector<SimulationResult> SimulateClosedLoopLanes(std::span<const RunSpec* const> specs) {
  if (specs.empty()) return {};
  if (specs.size() > static_cast<std::size_t>(kLaneCount))
    throw std::invalid_argument("SimulateClosedLoopLanes: more runs than lanes");
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const RunSpec& spec = *specs[k];
    if (!CanRunInLanes(spec))
      throw std::invalid_argument("SimulateClosedLoopLanes: run " + std::to_string(k) +
                                  " cannot run in lanes");
    if (!SameTimeLine(spec, *specs[0]))
      throw std::invalid_argument("SimulateClosedLoopLanes: run " + std::to_string(k) +
                                  " has another time line");
    ThrowIfErrors(Validate(spec));
  }
  switch (*LanePlantOf(*specs[0])) {
    case LanePlant::kTorque:
      return RunInLanes<TorquePlantLanes>(specs);
    case LanePlant::kVoltage:
      return RunInLanes<DrivenPlantLanes<kStateSize>>(specs);
    case LanePlant::kVoltageWithCurrents:
      return RunInLanes<DrivenPlantLanes<drive::kDrivenStateSize>>(specs);
  }
  return {};
}

std::vector<std::optional<SimulationResult>> SimulateGroupInLanes(
    std::span<const RunSpec* const> specs) {
  std::vector<std::optional<SimulationResult>> out(specs.size());
  std::vector<std::size_t> lanes;
  for (std::size_t k = 0; k < specs.size() && lanes.size() < static_cast<std::size_t>(kLaneCount);
       ++k) {
    const RunSpec* spec = specs[k];
    if (spec && CanRunInLanes(*spec) && (lanes.empty() || SameTimeLine(*spec, *specs[lanes[0]])))
      lanes.push_back(k);
  }
  if (lanes.size() < 2) return out;
  std::vector<const RunSpec*> batch;
  for (std::size_t k : lanes) batch.push_back(specs[k]);
  try {
    std::vector<SimulationResult> res = SimulateClosedLoopLanes(batch);
    for (std::size_t j = 0; j < lanes.size(); ++j) out[lanes[j]] = std::move(res[j]);
  } catch (const std::exception&) {
    for (auto& r : out) r.reset();
  }
  return out;
}

}  // namespace twip::sim
