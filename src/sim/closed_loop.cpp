#include "twip/sim/closed_loop.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "loop_run.hpp"

namespace twip::sim {
namespace detail {
namespace {

// Error statistics of one quantity over the samples from t_start on.
template <class Err>
TrackingMetric Track(std::string name, std::string unit, double floor,
                     const std::vector<Sample>& samples, double t_start, Err err) {
  TrackingMetric m;
  m.name = std::move(name);
  m.unit = std::move(unit);
  double sum2 = 0, first = 0;
  long n = 0;
  for (const Sample& s : samples) {
    if (s.t < t_start) continue;
    const double e = err(s);
    if (n == 0) first = e;
    sum2 += e * e;
    m.peak = std::max(m.peak, std::abs(e));
    if (first != 0 && e * first < 0)
      m.overshoot = std::max(m.overshoot, std::abs(e) / std::abs(first) * 100);
    m.final = e;
    ++n;
  }
  if (n == 0) return m;
  m.rms = std::sqrt(sum2 / static_cast<double>(n));
  const double band = std::max(0.02 * m.peak, floor);
  m.settling_time = 0;
  for (auto it = samples.rbegin(); it != samples.rend() && it->t >= t_start; ++it) {
    if (std::abs(err(*it)) > band) {
      m.settling_time = it == samples.rbegin() ? std::numeric_limits<double>::quiet_NaN() : it->t;
      break;
    }
  }
  return m;
}

}  // namespace

std::vector<TrackingMetric> TrackingMetrics(const ClosedLoopSpec& cl,
                                            const std::vector<Sample>& s) {
  const control::ReferenceSpec& r = cl.reference;
  const auto ref = [](const Sample& x) -> const control::ReferenceValues& { return x.loop->ref; };
  std::vector<TrackingMetric> out;
  out.push_back(Track("pitch", "rad", 1e-2, s, 0,
                      [&](const Sample& x) { return x.x.gamma() - ref(x).gamma; }));
  const double t0 = r.t_step;
  if (!r.waypoints.empty()) {
    out.push_back(Track("cross_track", "m", 1e-2, s, t0,
                        [&](const Sample& x) { return ref(x).cross_track; }));
    out.push_back(
        Track("speed", "m/s", 2e-2, s, t0, [&](const Sample& x) { return x.x.u() - ref(x).u; }));
    return out;
  }
  if (r.position) {
    out.push_back(Track("position", "m", 1e-2, s, t0,
                        [&](const Sample& x) { return x.loop->xi - ref(x).xi; }));
  } else {
    out.push_back(
        Track("speed", "m/s", 2e-2, s, t0, [&](const Sample& x) { return x.x.u() - ref(x).u; }));
  }
  if (r.theta) {
    out.push_back(Track("heading", "rad", 1e-2, s, t0,
                        [&](const Sample& x) { return x.x.theta() - ref(x).theta; }));
  } else {
    out.push_back(Track("yaw_rate", "rad/s", 2e-2, s, t0,
                        [&](const Sample& x) { return x.x.theta_dot() - ref(x).theta_dot; }));
  }
  return out;
}

}  // namespace detail

namespace {

using detail::LoopRun;

// A run integrated on its own: SolveOde from instant to instant.
template <int N>
SimulationResult RunLoop(const RunSpec& spec, const drive::MotorParams* motor,
                         control::Controller& controller, estimation::Estimator* estimator) {
  LoopRun<N> run(spec, motor, controller, estimator);
  while (!run.Done()) detail::IntegrateSegment(run);
  return run.Finish();
}

// Field errors of a controller design, named in the [controller] section.
[[noreturn]] void RethrowInController(const SpecError& e) {
  std::vector<FieldError> errors;
  AppendPrefixed(errors, e.errors(), "controller.");
  throw SpecError(std::move(errors));
}

}  // namespace

Params ParamsOnSlope(const Params& p, double slope) {
  Params q = p;
  q.g = p.g * std::cos(slope);
  return q;
}

namespace detail {

std::unique_ptr<control::Controller> DesignLoopController(const RunSpec& spec) {
  const control::ControllerSpec& cs = spec.loop->controller;
  try {
    return control::MakeController(
        cs, spec.plant.robot,
        cs.output == InputQuantity::kVoltage ? spec.plant.motor : std::nullopt);
  } catch (const SpecError& e) {
    RethrowInController(e);
  }
}

SimulationResult RunValidatedLoop(const RunSpec& spec, control::Controller& controller,
                                  estimation::Estimator* estimator) {
  const control::ControllerSpec& cs = spec.loop->controller;
  if (cs.output == InputQuantity::kTorque)
    return RunLoop<kStateSize>(spec, nullptr, controller, estimator);
  const drive::MotorParams& m = *spec.plant.motor;
  return m.L > 0 ? RunLoop<drive::kDrivenStateSize>(spec, &m, controller, estimator)
                 : RunLoop<kStateSize>(spec, &m, controller, estimator);
}

}  // namespace detail

namespace {

void CheckLoopSpec(const RunSpec& spec) {
  if (!spec.loop) throw SpecError("controller", "the run has no closed loop");
  ThrowIfErrors(Validate(spec));
}

}  // namespace

std::unique_ptr<control::Controller> MakeLoopController(const RunSpec& spec) {
  CheckLoopSpec(spec);
  return detail::DesignLoopController(spec);
}

SimulationResult SimulateClosedLoop(const RunSpec& spec, control::Controller& controller,
                                    estimation::Estimator* estimator) {
  CheckLoopSpec(spec);
  if (estimator && !spec.loop->sensors.enabled)
    throw SpecError("sensors.enabled", "a custom estimator needs the sensors enabled");
  return detail::RunValidatedLoop(spec, controller, estimator);
}

SimulationResult SimulateClosedLoop(const RunSpec& spec) {
  CheckLoopSpec(spec);
  const std::unique_ptr<control::Controller> controller = detail::DesignLoopController(spec);
  return detail::RunValidatedLoop(spec, *controller, nullptr);
}

}  // namespace twip::sim
