// The CSV time series of a scenario's [input] type = "series". Internal to src/scenario.
#pragma once

#include <filesystem>
#include <string>

#include "twip/model/input.hpp"
#include "twip/sim/input.hpp"

namespace twip::scenario::detail {

/// Reads the t,CH1,CH2 CSV (tau1, tau2 or V1, V2 for `quantity`; units in brackets allowed)
/// into in.times, in.series1, in.series2. Errors are ScenarioErrors naming `display` and the
/// line, with key "input.file".
void LoadSeries(const std::filesystem::path& path, const std::string& display,
                InputQuantity quantity, sim::InputSignal& in);

}  // namespace twip::scenario::detail
