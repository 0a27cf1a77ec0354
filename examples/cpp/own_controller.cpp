// Closing the loop with a hand-written controller: a PD law on the pitch, at 200 Hz with a
// zero-order hold, a 1 ms delay and a 3 N m torque limit.
#include <cstdio>

#include "twip/sim/closed_loop.hpp"

struct PitchPd : twip::control::Controller {
  twip::InputValues Compute(double, const twip::State& x,
                            const twip::control::ReferenceValues&) override {
    const double tau = 0.5 * (40 * x.gamma() + 4 * x.gamma_dot());  // per wheel [N m]
    return {tau, tau};
  }
};

int main() {
  twip::sim::RunSpec run;
  run.initial.gamma() = 0.2;  // released 0.2 rad from upright
  run.solver = {.duration = 5, .output_step = 0.005, .method = twip::numerics::Method::kRk4};
  run.loop.emplace().controller = {.rate = 200, .delay = 0.001, .torque_limit = 3};
  PitchPd pd;
  const twip::sim::SimulationResult r = twip::sim::SimulateClosedLoop(run, pd);
  std::printf("%s: peak pitch %.4f rad, pitch at %g s %.2e rad, %.3f s saturated\n",
              r.closed_loop->fell ? "fell" : "balanced", r.closed_loop->peak_pitch,
              r.samples.back().t, r.samples.back().x.gamma(), r.closed_loop->saturation_time);
}
