// Writing runs to disk: CSV time series, JSON summaries, all-or-nothing file replacement.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "twip/analysis/compare.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::io {

/// Writes `content` to `path.tmp-PID`, then renames it over `path`, so a reader never sees a
/// half-written file. Creates missing parent folders. Throws std::runtime_error naming the path.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

/// One header line "t[s],x[m],...", then one row per sample, every value round-trip exact. The
/// columns are Signals(), with the motor columns for a voltage-driven run.
std::string FormatCsv(const sim::SimulationResult& result);

/// Parameters, scenario, initial/final state, energies, events, warnings, solver statistics.
/// With a [motor] table, "motor": its preset, back_emf_side, whether it drove this run and its
/// parameters (value, unit; V_max null = no limit). A voltage-driven run adds "motor_summary":
/// peak_current [A], peak_voltage [V], peak_electrical_power [W], time_in_voltage_saturation [s].
/// energy.max_relative_drift is the mechanical energy change (see SimulationResult).
/// With `error`, also the estimated global integration error.
nlohmann::json SummaryJson(const scenario::Scenario& sc, const sim::SimulationResult& result,
                           const sim::IntegrationError* error = nullptr);
/// An MM-against-CM comparison: sample count, largest state differences, both circle fits.
nlohmann::json ComparisonJson(const analysis::RunComparison& c);

/// A circle fit as every JSON output writes it: centre_x, centre_y, radius, rms_residual,
/// max_residual [m].
nlohmann::json CircleFitJson(const analysis::CircleFit& f);

/// A few lines for the terminal: status, energies, drift, events, warnings.
std::string FormatSummaryText(const scenario::Scenario& sc, const sim::SimulationResult& result);

/// Run folder layout: timeseries.csv, summary.json, scenario.toml (the resolved scenario).
void WriteRun(const std::filesystem::path& dir, const scenario::Scenario& sc,
              const sim::SimulationResult& result, const sim::IntegrationError* error = nullptr);

/// A scenario run as the paper's modified model (MM) and as its conventional model (CM).
struct Comparison {
  scenario::Scenario modified, conventional;  ///< the scenario with model.variant set
  sim::SimulationResult modified_run, conventional_run;
  analysis::RunComparison comparison;  ///< MM as path_a against CM as path_b
};

/// Runs both variants of `sc` (scenario::Simulate) and compares them (analysis::CompareRuns).
/// Throws scenario::ScenarioError as scenario::Simulate.
Comparison Compare(const scenario::Scenario& sc);

/// The folder of a comparison: modified/ and conventional/ (WriteRun) and comparison.json
/// (ComparisonJson).
void WriteComparison(const std::filesystem::path& dir, const Comparison& c);

}  // namespace twip::io
