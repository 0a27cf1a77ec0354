#include "twip/sweep/plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "twip/common/text.hpp"
#include "twip/sim/closed_loop.hpp"
#include "twip/sweep/sampler.hpp"

namespace twip::sweep {

namespace {

// A CSV field: line breaks become spaces, quoted (quotes doubled) when it has a comma or quote.
std::string CsvField(std::string_view s) {
  std::string clean;
  clean.reserve(s.size());
  for (char c : s) clean += (c == '\n' || c == '\r') ? ' ' : c;
  if (clean.find_first_of(",\"") == std::string::npos) return clean;
  std::string out = "\"";
  for (char c : clean) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The file's contents with *ok = true, or why it cannot be read with *ok = false.
std::string ReadText(const std::filesystem::path& path, bool* ok) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    *ok = false;
    return std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
  }
  std::ostringstream text;
  text << f.rdbuf();
  *ok = true;
  return text.str();
}

}  // namespace

SweepPlan::SweepPlan(SweepSpec spec) : spec_(std::move(spec)), runs_(spec_.runs) {
  const std::string file = spec_.file.string();
  bool ok = false;
  base_text_ = ReadText(spec_.scenario, &ok);
  if (!ok) {
    throw scenario::ScenarioError(
        file, spec_.scenario_line, "sweep.scenario",
        "cannot read the scenario file " + spec_.scenario.string() + ": " + base_text_);
  }
  // The base scenario must be valid as it stands (its own errors name its file and line).
  // Its fixed overrides ([sweep] set) too: errors name the sweep file's line of `set`.
  scenario::Scenario probe;
  try {
    probe = scenario::Parse(base_text_, spec_.scenario.string(), spec_.set,
                            spec_.scenario.parent_path());
  } catch (const scenario::ScenarioError& e) {
    if (e.file != "--set") throw;
    throw scenario::ScenarioError(file, spec_.set_line, "sweep.set", e.what());
  }
  if (!probe.run.loop) {
    throw scenario::ScenarioError(
        file, spec_.scenario_line, "sweep.scenario",
        spec_.scenario.string() + " has no [controller]: a sweep runs closed-loop scenarios");
  }
  voltage_ = sim::DrivingQuantity(probe.run) == InputQuantity::kVoltage;
  template_.emplace(base_text_, spec_.scenario.string(), spec_.set, spec_.scenario.parent_path());
  // The metric columns: those of a probe run of one output step.
  probe.run.solver.duration = probe.run.solver.output_step;
  const sim::SimulationResult r = scenario::Simulate(probe);
  if (!r.closed_loop) throw std::logic_error("closed-loop run without a closed-loop summary");
  std::vector<Metric> all;
  for (auto& [m, v] : ClosedLoopMetrics(*r.closed_loop, voltage_)) all.push_back(m);
  if (spec_.metrics.empty()) {
    metrics_ = all;
  } else {
    for (const std::string& name : spec_.metrics) {
      const auto it =
          std::find_if(all.begin(), all.end(), [&](const Metric& m) { return m.name == name; });
      if (it == all.end()) {
        std::string list;
        for (const Metric& m : all) list += (list.empty() ? "" : ", ") + m.name;
        throw scenario::ScenarioError(
            file, spec_.metrics_line, "sweep.metrics.include",
            "unknown metric '" + name + "' (available for this scenario: " + list + ")");
      }
      if (std::any_of(metrics_.begin(), metrics_.end(),
                      [&](const Metric& m) { return m.name == name; }))
        throw scenario::ScenarioError(file, spec_.metrics_line, "sweep.metrics.include",
                                      "metric '" + name + "' is listed twice");
      metrics_.push_back(*it);
    }
  }
}

void SweepPlan::SetRuns(std::int64_t n) {
  if (n < 1) throw std::invalid_argument("--runs must be >= 1");
  if (spec_.mode == Mode::kGrid && n > spec_.runs) {
    throw std::invalid_argument("--runs " + std::to_string(n) + ": the grid has only " +
                                std::to_string(spec_.runs) + " points");
  }
  runs_ = n;
}

std::string SweepPlan::CsvHeader() const {
  std::string h = "index";
  // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive inside
  // libstdc++) on "," + a temporary std::string.
  for (const Parameter& p : spec_.parameters) h.append(",").append(CsvField(p.key));
  h += ",outcome,fall_time[s]";
  for (const Metric& m : metrics_)
    h.append(",").append(m.name).append("[").append(m.unit).append("]");
  return h + ",message\n";
}

std::vector<std::string> SweepPlan::ParameterOverrides(const std::vector<Value>& values) const {
  std::vector<std::string> o;
  for (std::size_t j = 0; j < values.size(); ++j)
    o.push_back(spec_.parameters[j].key + "=" + TomlText(values[j]));
  return o;
}

std::vector<std::string> SweepPlan::Overrides(std::int64_t index) const {
  std::vector<std::string> o = spec_.set;
  for (std::string& v : ParameterOverrides(SampleRun(spec_, index))) o.push_back(std::move(v));
  return o;
}

// Run i's sampled values and scenario, or why it has none.
struct SweepPlan::Prepared {
  std::int64_t index = 0;
  std::vector<Value> values;
  std::optional<scenario::Scenario> sc;
  std::string error;
};

SweepPlan::Prepared SweepPlan::Prepare(std::int64_t index) const {
  Prepared p;
  p.index = index;
  try {
    p.values = SampleRun(spec_, index);
    // The scenario text was parsed once, with the [sweep] set overrides (template_).
    p.sc = template_->With(ParameterOverrides(p.values));
  } catch (const std::exception& e) {
    p.sc.reset();
    p.error = e.what();
  }
  return p;
}

RunRecord SweepPlan::MakeRecord(const Prepared& p, const sim::SimulationResult* res,
                                std::string error) const {
  RunRecord r;
  r.index = p.index;
  if (res) r.steps = res->stats.steps_accepted;
  if (!res) {
    r.outcome = Outcome::kError;
    r.message = std::move(error);
  } else if (!res->ok()) {
    r.outcome = Outcome::kError;
    r.message = "the simulation failed: " + res->message;
  } else if (!res->closed_loop) {
    r.outcome = Outcome::kError;
    r.message = "the run has no closed loop (a parameter removed the controller?)";
  } else {
    const sim::ClosedLoopSummary& cl = *res->closed_loop;
    r.outcome = cl.fell ? Outcome::kFell : Outcome::kOk;
    r.fall_time = cl.fall_time;
    const auto got = ClosedLoopMetrics(cl, voltage_);
    r.metrics.resize(metrics_.size());
    for (std::size_t k = 0; k < metrics_.size(); ++k) {
      for (const auto& [m, v] : got) {
        if (m.name == metrics_[k].name) {
          r.metrics[k] = v;
          break;
        }
      }
    }
  }
  if (r.outcome == Outcome::kError) r.metrics.assign(metrics_.size(), std::nullopt);

  std::string row = std::to_string(p.index);
  for (std::size_t j = 0; j < spec_.parameters.size(); ++j) {
    row += ',';
    if (j < p.values.size()) row += CsvText(p.values[j]);
  }
  row += ',';
  row += OutcomeName(r.outcome);
  row += ',';
  if (r.outcome == Outcome::kFell) common::AppendShortest(row, r.fall_time);
  for (const auto& m : r.metrics) {
    row += ',';
    if (m) common::AppendShortest(row, *m);
  }
  row += ',';
  row += CsvField(r.message);
  row += '\n';
  r.row = std::move(row);
  return r;
}

RunRecord SweepPlan::RunOnItsOwn(const Prepared& p) const {
  if (!p.sc) return MakeRecord(p, nullptr, p.error);
  try {
    const sim::SimulationResult res = scenario::Simulate(*p.sc);
    return MakeRecord(p, &res, "");
  } catch (const std::exception& e) {
    return MakeRecord(p, nullptr, e.what());
  }
}

RunRecord SweepPlan::Run(std::int64_t index) const { return RunOnItsOwn(Prepare(index)); }

std::int64_t SweepPlan::groups() const { return (runs_ + kGroupSize - 1) / kGroupSize; }

std::vector<RunRecord> SweepPlan::RunGroup(std::int64_t group) const {
  const std::int64_t first = group * kGroupSize;
  const std::int64_t count = std::min<std::int64_t>(kGroupSize, runs_ - first);
  std::vector<Prepared> prepared;
  for (std::int64_t i = first; i < first + count; ++i) prepared.push_back(Prepare(i));
  std::vector<const sim::RunSpec*> runs;
  for (const Prepared& p : prepared) runs.push_back(lanes_ && p.sc ? &p.sc->run : nullptr);
  const std::vector<std::optional<sim::SimulationResult>> res = sim::SimulateGroupInLanes(runs);
  std::vector<std::optional<RunRecord>> records(prepared.size());
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    if (!res[k]) continue;
    records[k] = MakeRecord(prepared[k], &*res[k], "");
    records[k]->in_lanes = true;
  }
  std::vector<RunRecord> out;
  for (std::size_t k = 0; k < prepared.size(); ++k)
    out.push_back(records[k] ? std::move(*records[k]) : RunOnItsOwn(prepared[k]));
  return out;
}

}  // namespace twip::sweep
