#include "twip/io/output.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "twip/common/text.hpp"

namespace twip::io {
namespace {

nlohmann::json StateJson(const State& x) {
  nlohmann::json j;
  for (int i = 0; i < kStateSize; ++i) j[std::string(kStateNames[i])] = x[i];
  return j;
}

nlohmann::json EnergyJson(const EnergyT<double>& e) {
  return {{"kinetic", e.kinetic}, {"potential", e.potential}, {"total", e.total()}};
}

// JSON has no infinity; write null there.
nlohmann::json MaybeFinite(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp);
      throw std::runtime_error(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw std::runtime_error(path.string() + ": cannot move into place: " + ec.message());
  }
}

std::string FormatCsv(const sim::SimulationResult& result) {
  std::string out;
  const auto signals = sim::Signals(result);
  out.reserve((result.samples.size() + 1) * signals.size() * 20);
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (i) out += ',';
    out += signals[i].name;
    out += '[';
    out += sim::SignalUnit(signals[i], result);
    out += ']';
  }
  out += '\n';
  for (const sim::Sample& s : result.samples) {
    for (std::size_t i = 0; i < signals.size(); ++i) {
      if (i) out += ',';
      common::AppendShortest(out, signals[i].get(s));
    }
    out += '\n';
  }
  return out;
}

namespace {
nlohmann::json ClosedLoopJson(const scenario::Scenario& sc, const sim::ClosedLoopSummary& c) {
  const sim::ClosedLoopSpec& cl = *sc.run.loop;
  nlohmann::json j;
  j["controller"] = {{"type", c.controller},
                     {"rate", cl.controller.rate},
                     {"delay", cl.controller.delay},
                     {"output", InputQuantityName(cl.controller.output)},
                     {"torque_limit", MaybeFinite(cl.controller.torque_limit)}};
  j["estimator"] = estimation::EstimatorKindName(cl.estimator.kind);
  j["sensors"] = cl.sensors.enabled;
  j["seed"] = cl.sensors.seed;
  j["fell"] = c.fell;
  j["fall_time"] = c.fell ? nlohmann::json(c.fall_time) : nlohmann::json(nullptr);
  j["peak_pitch"] = c.peak_pitch;
  j["peak_torque"] = c.peak_torque;
  if (cl.controller.output == InputQuantity::kVoltage) {
    j["peak_voltage"] = c.peak_voltage;
    j["peak_current"] = c.peak_current;
  }
  j["saturation_time"] = c.saturation_time;
  j["energy_drawn"] = c.energy_drawn;
  j["ticks"] = c.ticks;
  j["tracking"] = nlohmann::json::array();
  for (const sim::TrackingMetric& m : c.tracking) {
    j["tracking"].push_back({{"name", m.name},
                             {"unit", m.unit},
                             {"rms", m.rms},
                             {"peak", m.peak},
                             {"final", m.final},
                             {"settling_time", MaybeFinite(m.settling_time)},
                             {"overshoot_percent", m.overshoot}});
  }
  j["design_poles"] = nlohmann::json::array();
  for (const auto& p : c.design_poles) j["design_poles"].push_back({p.real(), p.imag()});
  j["gain"] = nlohmann::json::array();
  for (int i = 0; i < c.gain.rows(); ++i) {
    std::vector<double> row;
    for (int k = 0; k < c.gain.cols(); ++k) row.push_back(c.gain(i, k));
    j["gain"].push_back(row);
  }
  return j;
}
}  // namespace

nlohmann::json SummaryJson(const scenario::Scenario& sc, const sim::SimulationResult& r,
                           const sim::IntegrationError* error) {
  const sim::RunSpec& run = sc.run;
  nlohmann::json j;
  j["twip_version"] = "0.1.0";
  j["scenario"] = {{"name", sc.name},
                   {"source", sc.source},
                   {"description", sc.description},
                   {"preset", sc.preset},
                   {"variant", VariantName(run.plant.variant)},
                   {"duration", run.solver.duration},
                   {"output_step", run.solver.output_step},
                   {"integrator", run.solver.method == numerics::Method::kRk4 ? "rk4" : "dopri5"},
                   {"step", run.solver.Step()},
                   {"rtol", run.solver.rtol},
                   {"atol", run.solver.atol},
                   {"max_step", run.solver.MaxStep()},
                   {"pitch_limit", run.events.pitch_limit ? nlohmann::json(*run.events.pitch_limit)
                                                          : nlohmann::json()},
                   {"floor_contact", run.events.floor_contact},
                   {"input_quantity", InputQuantityName(sim::DrivingQuantity(run))},
                   {"friction_coefficient", run.checks.friction_coefficient}};
  nlohmann::json params;
  for (const ParamField& f : ParamFields()) {
    params[std::string(f.name)] = {{"value", run.plant.robot.*f.member}, {"unit", f.unit}};
  }
  j["parameters"] = params;
  if (run.plant.motor) {
    nlohmann::json mp;
    for (const drive::MotorParamField& f : drive::MotorParamFields()) {
      mp[std::string(f.name)] = {{"value", MaybeFinite((*run.plant.motor).*f.member)},
                                 {"unit", f.unit}};
    }
    j["motor"] = {{"preset", sc.motor_preset},
                  {"back_emf_side", drive::BackEmfSideName(run.plant.motor->back_emf_side)},
                  {"driven", sim::DrivingQuantity(run) == InputQuantity::kVoltage},
                  {"parameters", mp}};
  }
  j["initial_state"] = StateJson(run.initial);
  j["status"] = numerics::OdeStatusName(r.status);
  if (!r.message.empty()) j["message"] = r.message;
  if (!r.samples.empty()) {
    const sim::Sample& first = r.samples.front();
    const sim::Sample& last = r.samples.back();
    j["final_time"] = last.t;
    j["final_state"] = StateJson(last.x);
    j["energy"] = {{"initial", EnergyJson(first.energy)},
                   {"final", EnergyJson(last.energy)},
                   {"max_relative_drift", r.max_energy_drift},
                   {"max_relative_drift_meaning",
                    "mechanical energy change: max over samples of |E(t) - E(0)| / |E(0)|, "
                    "E = kinetic + potential (no magnetic energy); a conservation error only "
                    "without input, motors and axle friction"}};
  }
  if (r.motor) {
    j["motor_summary"] = {{"peak_current", r.motor->peak_current},
                          {"peak_voltage", r.motor->peak_voltage},
                          {"peak_electrical_power", r.motor->peak_power},
                          {"time_in_voltage_saturation", r.motor->saturation_time}};
  }
  if (r.closed_loop) j["closed_loop"] = ClosedLoopJson(sc, *r.closed_loop);
  j["events"] = nlohmann::json::array();
  for (const auto& e : r.events)
    j["events"].push_back({{"name", e.name}, {"t", e.t}, {"description", e.description}});
  j["warnings"] = r.warnings;
  j["contact"] = {{"max_mu_required", r.max_mu_required},
                  {"min_normal_force", MaybeFinite(r.min_normal_force)}};
  j["solver"] = {{"steps_accepted", r.stats.steps_accepted},
                 {"steps_rejected", r.stats.steps_rejected},
                 {"rhs_evaluations", r.stats.rhs_evaluations},
                 {"smallest_step", MaybeFinite(r.stats.smallest_step)},
                 {"largest_step", r.stats.largest_step}};
  if (error) {
    j["integration_error"] = {{"reference", error->reference},
                              {"max_position", error->max_position},
                              {"max_angle", error->max_angle},
                              {"max_speed", error->max_speed},
                              {"max_rate", error->max_rate}};
  }
  j["samples"] = r.samples.size();
  j["wall_time_s"] = r.wall_time;
  return j;
}

nlohmann::json CircleFitJson(const analysis::CircleFit& f) {
  return {{"centre_x", f.cx},
          {"centre_y", f.cy},
          {"radius", f.radius},
          {"rms_residual", f.rms_residual},
          {"max_residual", f.max_residual}};
}

nlohmann::json ComparisonJson(const analysis::RunComparison& c) {
  return {{"samples", c.samples},
          {"t_end", c.t_end},
          {"final_distance", c.final_distance},
          {"max_distance", c.max_distance},
          {"t_max_distance", c.t_max_distance},
          {"rms_distance", c.rms_distance},
          {"final_heading_difference", c.final_heading_difference},
          {"max_pitch_difference", c.max_pitch_difference},
          {"circle_fit_a", CircleFitJson(c.path_a)},
          {"circle_fit_b", CircleFitJson(c.path_b)}};
}

std::string FormatSummaryText(const scenario::Scenario& sc, const sim::SimulationResult& r) {
  std::ostringstream os;
  os.precision(6);
  os << sc.name << " [" << VariantName(sc.run.plant.variant) << ", preset " << sc.preset
     << "]: " << numerics::OdeStatusName(r.status);
  if (!r.samples.empty()) os << " at t = " << r.samples.back().t << " s";
  os << " (" << r.stats.steps_accepted << " steps, " << r.wall_time * 1e3 << " ms)\n";
  if (!r.message.empty()) os << "  solver: " << r.message << "\n";
  if (!r.samples.empty()) {
    const auto& e0 = r.samples.front().energy;
    const auto& e1 = r.samples.back().energy;
    os << "  energy at t=0: kinetic " << e0.kinetic << " J, potential " << e0.potential
       << " J, total " << e0.total() << " J\n";
    os << "  energy at end: kinetic " << e1.kinetic << " J, potential " << e1.potential
       << " J, total " << e1.total() << " J; max relative drift " << r.max_energy_drift << "\n";
    const State& x = r.samples.back().x;
    os << "  final: x " << x.x() << " m, y " << x.y() << " m, theta " << x.theta() << " rad, gamma "
       << x.gamma() << " rad, u " << x.u() << " m/s\n";
  }
  if (r.motor) {
    os << "  motors [" << sc.motor_preset << "]: peak current " << r.motor->peak_current
       << " A, peak voltage " << r.motor->peak_voltage << " V, peak electrical power "
       << r.motor->peak_power << " W, " << r.motor->saturation_time << " s in voltage saturation\n";
  }
  if (r.closed_loop) {
    const sim::ClosedLoopSummary& c = *r.closed_loop;
    const sim::ClosedLoopSpec& cl = *sc.run.loop;
    os << "  closed loop [" << c.controller << ", " << cl.controller.rate << " Hz, "
       << estimation::EstimatorKindName(cl.estimator.kind) << "]: "
       << (c.fell ? "fell at t = " + std::to_string(c.fall_time) + " s" : std::string("balanced"))
       << "; peak pitch " << c.peak_pitch << " rad, peak torque " << c.peak_torque << " N m";
    if (cl.controller.output == InputQuantity::kVoltage)
      os << ", peak voltage " << c.peak_voltage << " V, peak current " << c.peak_current << " A";
    os << ", " << c.saturation_time << " s saturated, " << c.energy_drawn << " J drawn\n";
    for (const sim::TrackingMetric& m : c.tracking) {
      os << "    " << m.name << " error [" << m.unit << "]: rms " << m.rms << ", peak " << m.peak
         << ", final " << m.final << ", settled at " << m.settling_time << " s, overshoot "
         << m.overshoot << " %\n";
    }
  }
  for (const auto& e : r.events) os << "  event: " << e.description << "\n";
  for (const auto& w : r.warnings) os << "  warning: " << w << "\n";
  return os.str();
}

void WriteRun(const std::filesystem::path& dir, const scenario::Scenario& sc,
              const sim::SimulationResult& r, const sim::IntegrationError* error) {
  WriteFileAtomically(dir / "timeseries.csv", FormatCsv(r));
  WriteFileAtomically(dir / "scenario.toml", scenario::ToToml(sc));
  WriteFileAtomically(dir / "summary.json", SummaryJson(sc, r, error).dump(2) + "\n");
}

Comparison Compare(const scenario::Scenario& sc) {
  Comparison c{sc, sc, {}, {}, {}};
  c.modified.run.plant.variant = Variant::kModified;
  c.conventional.run.plant.variant = Variant::kConventional;
  c.modified_run = scenario::Simulate(c.modified);
  c.conventional_run = scenario::Simulate(c.conventional);
  c.comparison = analysis::CompareRuns(c.modified_run, c.conventional_run);
  return c;
}

void WriteComparison(const std::filesystem::path& dir, const Comparison& c) {
  WriteRun(dir / "modified", c.modified, c.modified_run);
  WriteRun(dir / "conventional", c.conventional, c.conventional_run);
  WriteFileAtomically(dir / "comparison.json", ComparisonJson(c.comparison).dump(2) + "\n");
}

}  // namespace twip::io
