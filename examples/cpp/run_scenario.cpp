// A scenario file run from C++ (the `files` component: scenario, io, sweep), with a --set style
// override, written to a run folder as `twip simulate` writes it.
#include <cstdio>
#include <string>
#include <vector>

#include "twip/io/output.hpp"
#include "twip/scenario/scenario.hpp"

int main(int argc, char** argv) {
  if (argc < 3) return std::fprintf(stderr, "usage: run_scenario SCENARIO.toml OUT_DIR\n"), 2;
  try {
    const std::vector<std::string> sets = {"simulation.duration=2"};
    const twip::scenario::Scenario sc = twip::scenario::Load(argv[1], sets);
    const twip::sim::SimulationResult r = twip::scenario::Simulate(sc);
    twip::io::WriteRun(argv[2], sc, r);
    std::printf("%s", twip::io::FormatSummaryText(sc, r).c_str());
    return r.ok() ? 0 : 1;
  } catch (const twip::scenario::ScenarioError& e) {
    return std::fprintf(stderr, "%s\n", e.what()), 2;
  }
}
