// Pieces shared by the open-loop run (simulate.cpp) and the closed loop (closed_loop.cpp):
// the output grid, the terminal events, and the checks over the recorded samples. Internal.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "twip/numerics/ode.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sim/spec.hpp"

namespace twip::sim::detail {

/// 0, step, 2 step, ... up to duration, and duration itself [s].
std::vector<double> OutputGrid(double duration, double step);

/// "0.25 s"
std::string FormatTime(double t);

/// The integrator settings of a solver spec.
numerics::OdeOptions ToOdeOptions(const SolverSpec& s);

/// The run's terminal events (pitch limit, chassis on the floor) on the first 9 components
/// of an M-component state; `p` must outlive the events.
template <int M>
std::vector<numerics::OdeEvent<M>> TerminalEvents(const EventSpec& ev, const Params& p) {
  using V = numerics::Vec<M>;
  std::vector<numerics::OdeEvent<M>> events;
  if (ev.pitch_limit) {
    const double lim = *ev.pitch_limit;
    events.push_back({"pitch_limit",
                      [lim](double, const V& x) { return lim - std::abs(WrapAngle(x[kGamma])); },
                      -1, true});
  }
  if (ev.floor_contact && p.chassis_extent > p.r_w) {
    events.push_back({"floor_contact",
                      [&p](double, const V& x) {
                        return CalcChassisClearance(p, State(x.template head<kStateSize>()));
                      },
                      -1, true});
  }
  return events;
}

/// The SimulationEvent for a located terminal event.
SimulationEvent DescribeEvent(const EventSpec& ev, const std::string& name, double t);

/// The controller of spec.loop (a spec that Validate accepts), or SpecError naming the field.
std::unique_ptr<control::Controller> DesignLoopController(const RunSpec& spec);
/// The closed loop of a spec that Validate accepts.
SimulationResult RunValidatedLoop(const RunSpec& spec, control::Controller& controller,
                                  estimation::Estimator* estimator);

/// Energy change, friction and lift-off figures and warnings over res.samples.
void CheckSamples(const CheckSpec& checks, SimulationResult& res);

/// A run that has not failed otherwise fails (kNonFinite) at the first recorded signal that is
/// NaN or infinite (unless the signal may be infinite), with a message naming it and the time.
/// After the run's samples and summaries are complete (the closed loop's signals included).
void CheckFinite(SimulationResult& res);

}  // namespace twip::sim::detail
