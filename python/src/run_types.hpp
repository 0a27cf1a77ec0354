// The scenario and run objects the binding files share.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::python {

// A scenario with the text it was parsed from, so that sweeps and regions of attraction can
// parse it again with their own overrides.
struct PyScenario {
  scenario::Scenario sc;
  std::string text, source;
  std::filesystem::path base_dir;
  std::vector<std::string> overrides;

  static PyScenario Load(const std::filesystem::path& path,
                         const std::vector<std::string>& overrides);
  static PyScenario Parse(const std::string& text, const std::string& source,
                          const std::vector<std::string>& overrides,
                          const std::filesystem::path& base_dir);
  // The same text with more overrides after its own.
  PyScenario With(const std::vector<std::string>& more) const;
};

// One simulated run of a scenario.
struct PyRun {
  std::shared_ptr<const PyScenario> scenario;
  sim::SimulationResult result;
  std::optional<sim::IntegrationError> error;
  std::span<const sim::Signal> Signals() const;  // the CSV's columns of this run
};

}  // namespace twip::python
