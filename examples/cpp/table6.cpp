// The paper's Table 6 case from the specs alone (no scenario file): 10 s of the free robot.
#include <cstdio>

#include "twip/sim/simulate.hpp"

int main() {
  twip::sim::RunSpec run;                    // the Table 5 robot, modified model, DOPRI5
  run.initial = twip::Table6InitialState();  // chassis horizontal, 4 m/s, turning
  run.solver.duration = 10;                  // [s]
  const twip::sim::SimulationResult r = twip::sim::Simulate(run);
  const twip::sim::Sample& end = r.samples.back();
  std::printf("%s at t = %g s: x = %.9f m, y = %.9f m, energy drift %.3g\n",
              r.ok() ? "completed" : r.message.c_str(), end.t, end.x.x(), end.x.y(),
              r.max_energy_drift);
}
