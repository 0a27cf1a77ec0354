#include "twip/sweep/roa.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "parallel.hpp"
#include "twip/common/random.hpp"
#include "twip/common/text.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/closed_loop.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sweep/sampler.hpp"
#include "twip/sweep/statistics.hpp"
#include "twip/sweep/value.hpp"

namespace twip::sweep {

namespace {

// The resolved value of a numeric scenario field, from the canonical TOML of the scenario.
double NominalValue(const scenario::Scenario& sc, const std::string& key) {
  if (const std::string why = scenario::CheckOverrideKey(key); !why.empty())
    throw std::invalid_argument("--uncertainty " + key + ": " + why);
  const toml::table t = toml::parse(scenario::ToToml(sc));
  const auto dot = key.find('.');
  const toml::node* n = t.at_path(key.substr(0, dot) + "." + key.substr(dot + 1)).node();
  if (n) {
    if (const auto* f = n->as_floating_point()) return f->get();
    if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
  }
  throw std::invalid_argument(
      "--uncertainty " + key + ": the scenario has no numeric value for " + key +
      " (only numeric fields that the resolved scenario spells out can be uncertain)");
}

// 1: recovered, 0: fell or did not settle, -1: could not be run.
class Runner {
 public:
  Runner(std::string_view text, const std::string& source, const std::filesystem::path& base_dir,
         std::span<const std::string> overrides, double final_pitch,
         std::atomic<std::int64_t>* progress)
      : template_(text, source, overrides, base_dir),
        final_pitch_(final_pitch),
        progress_(progress) {}

  int Run(double gamma, double rate, const std::vector<std::string>& extra) const {
    const Job job{gamma, rate, &extra};
    return RunGroup(std::span(&job, 1))[0];
  }

  struct Job {
    double gamma, rate;                     // initial pitch [rad] and pitch rate [rad/s]
    const std::vector<std::string>* extra;  // the parameter sample's overrides
  };
  // Run() of each job; those that can share SIMD lanes (CanRunInLanes, SameTimeLine) run
  // together in batches of up to sim::kLaneCount (same results as on their own).
  std::vector<int> RunGroup(std::span<const Job> jobs) const {
    std::vector<int> out(jobs.size(), -1);
    std::vector<std::optional<scenario::Scenario>> scs(jobs.size());
    std::vector<const sim::RunSpec*> ptrs(jobs.size(), nullptr);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      std::vector<std::string> o = *jobs[j].extra;
      o.push_back("initial.gamma=" + TomlText(Value::Float(jobs[j].gamma)));
      o.push_back("initial.gamma_dot=" + TomlText(Value::Float(jobs[j].rate)));
      runs_.fetch_add(1);
      if (progress_) progress_->fetch_add(1);
      try {
        scs[j] = template_.With(o);
        ptrs[j] = &scs[j]->run;
      } catch (const std::exception&) {
      }
    }
    const std::vector<std::optional<sim::SimulationResult>> lanes = sim::SimulateGroupInLanes(ptrs);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      if (lanes[j]) {
        out[j] = Classify(*lanes[j]);
      } else if (scs[j]) {
        try {
          out[j] = Classify(scenario::Simulate(*scs[j]));
        } catch (const std::exception&) {
          out[j] = -1;
        }
      }
    }
    return out;
  }
  std::int64_t runs() const { return runs_.load(); }

 private:
  int Classify(const sim::SimulationResult& r) const {
    if (!r.ok() || !r.closed_loop) return -1;
    if (r.closed_loop->fell || r.samples.empty()) return 0;
    return std::abs(r.samples.back().x.gamma()) <= final_pitch_ ? 1 : 0;
  }

  scenario::Template template_;  // the scenario text, parsed once with the fixed overrides
  double final_pitch_;
  std::atomic<std::int64_t>* progress_;  // RoaOptions::runs_done
  mutable std::atomic<std::int64_t> runs_{0};
};

// Edge of the recoverable segment from 0 along sign * pitch at zero rate.
RoaEdge FindEdge(const Runner& run, const std::vector<std::string>& extra, double sign,
                 const RoaOptions& o) {
  RoaEdge e;
  e.failed = std::numeric_limits<double>::quiet_NaN();
  if (run.Run(0.0, 0.0, extra) != 1) return e;  // recovered = 0
  const int steps = std::max(2, o.n / 2);
  double lo = 0, hi = std::numeric_limits<double>::quiet_NaN();
  for (int k = 1; k <= steps; ++k) {
    const double g = k == steps ? o.gamma_max : o.gamma_max * k / steps;
    if (o.stop && o.stop->load()) break;
    if (run.Run(sign * g, 0.0, extra) == 1) {
      lo = g;
    } else {
      hi = g;
      break;
    }
  }
  if (std::isnan(hi)) {
    e.recovered = lo;
    return e;
  }
  while (hi - lo > o.tolerance && !(o.stop && o.stop->load())) {
    const double mid = 0.5 * (lo + hi);
    (run.Run(sign * mid, 0.0, extra) == 1 ? lo : hi) = mid;
  }
  e.recovered = lo;
  e.failed = hi;
  return e;
}

}  // namespace

RoaResult ComputeRoa(std::string_view text, const std::string& source,
                     const std::filesystem::path& base_dir, std::span<const std::string> overrides,
                     const RoaOptions& o) {
  // Finite bounds: an infinite --gamma-max made the edge's scan from 0 step forever.
  const auto finite_positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!finite_positive(o.gamma_max) || !(o.rate_max >= 0 && std::isfinite(o.rate_max)) || o.n < 2 ||
      !finite_positive(o.tolerance) || !finite_positive(o.final_pitch))
    throw std::invalid_argument(
        "need finite --gamma-max > 0, --rate-max >= 0, tolerance > 0 and --final-pitch > 0, and "
        "--n >= 2");
  if (!o.uncertainty.empty() && o.samples < 1)
    throw std::invalid_argument("--samples must be >= 1");
  // The grid is held in memory (a cell and an outcome per run): refused before it is allocated.
  const double grid_cells = static_cast<double>(o.n) * (o.rate_max > 0 ? o.n : 1);
  const double grid_runs = grid_cells * (o.uncertainty.empty() ? 1 : 1 + o.samples);
  if (grid_cells > kMaxRoaCells || grid_runs > sim::fields::kMaxSteps)
    throw std::invalid_argument("--n " + std::to_string(o.n) + " gives " +
                                common::FormatSignificant(grid_cells, 3) + " grid cells and " +
                                common::FormatSignificant(grid_runs, 3) +
                                " runs; at most 1e6 cells and 1e8 runs are supported");
  const auto t0 = std::chrono::steady_clock::now();
  const scenario::Scenario base = scenario::Parse(text, source, overrides, base_dir);
  if (!base.run.loop) {
    throw scenario::ScenarioError(
        source, 0, "", "no [controller]: the region of attraction needs a closed-loop scenario");
  }
  RoaResult res;
  for (const auto& [key, std] : o.uncertainty) {
    if (!(std > 0) || !std::isfinite(std))
      throw std::invalid_argument("--uncertainty " + key + ": STD must be > 0");
    res.nominal.emplace_back(key, NominalValue(base, key));
  }
  const Runner runner(text, source, base_dir, overrides, o.final_pitch, o.runs_done);

  // Sample m's overrides (m = -1: nominal).
  const auto sample_overrides = [&](int m) {
    std::vector<std::string> extra;
    if (m < 0) return extra;
    for (std::size_t j = 0; j < res.nominal.size(); ++j) {
      common::CounterStream rng(o.seed, static_cast<std::uint64_t>(m), j);
      const double v = res.nominal[j].second + o.uncertainty[j].second * rng.Normal();
      extra.push_back(res.nominal[j].first + "=" + TomlText(Value::Float(v)));
    }
    return extra;
  };
  const int samples = o.uncertainty.empty() ? 0 : o.samples;
  std::vector<std::vector<std::string>> extras;
  for (int m = -1; m < samples; ++m) extras.push_back(sample_overrides(m));

  // The grid: every cell for the nominal parameters and each sample.
  const std::vector<double> gammas = Linspace(-o.gamma_max, o.gamma_max, o.n);
  const std::vector<double> rates =
      o.rate_max > 0 ? Linspace(-o.rate_max, o.rate_max, o.n) : std::vector<double>{0.0};
  const std::int64_t cells = static_cast<std::int64_t>(gammas.size() * rates.size());
  const std::int64_t per_cell = 1 + samples;
  std::vector<signed char> outcome(static_cast<std::size_t>(cells * per_cell), -2);
  // In groups of sim::kLaneCount consecutive runs, which share SIMD lanes where they can.
  const std::int64_t total = cells * per_cell, group = sim::kLaneCount;
  const std::int64_t done_groups = ParallelFor(
      (total + group - 1) / group, o.threads,
      [&](std::int64_t grp) {
        std::vector<Runner::Job> jobs;
        for (std::int64_t k = grp * group; k < std::min(total, (grp + 1) * group); ++k) {
          const std::int64_t c = k / per_cell, m = k % per_cell;
          jobs.push_back({gammas[static_cast<std::size_t>(c) / rates.size()],
                          rates[static_cast<std::size_t>(c) % rates.size()],
                          &extras[static_cast<std::size_t>(m)]});
        }
        const std::vector<int> r = runner.RunGroup(jobs);
        for (std::size_t j = 0; j < r.size(); ++j)
          outcome[static_cast<std::size_t>(grp * group) + j] = static_cast<signed char>(r[j]);
      },
      o.stop);
  res.interrupted = done_groups * group < total;
  for (std::int64_t c = 0; c < cells; ++c) {
    RoaCell cell;
    cell.gamma = gammas[static_cast<std::size_t>(c) / rates.size()];
    cell.gamma_dot = rates[static_cast<std::size_t>(c) % rates.size()];
    cell.recovered = outcome[static_cast<std::size_t>(c * per_cell)] == 1;
    for (std::int64_t m = 0; m < per_cell; ++m)
      cell.run &= outcome[static_cast<std::size_t>(c * per_cell + m)] != -2;
    int rec = 0;
    for (std::int64_t m = 1; m < per_cell; ++m) {
      const signed char v = outcome[static_cast<std::size_t>(c * per_cell + m)];
      rec += v == 1;
      cell.errors += v == -1;
    }
    cell.fraction = samples > 0 ? static_cast<double>(rec) / samples : (cell.recovered ? 1.0 : 0.0);
    res.cells.push_back(cell);
  }

  // Zero-rate edges: nominal on both sides, then each sample on the positive side.
  if (!res.interrupted) {
    std::vector<RoaEdge> edges(static_cast<std::size_t>(2 + samples));
    ParallelFor(
        static_cast<std::int64_t>(edges.size()), o.threads,
        [&](std::int64_t k) {
          const auto i = static_cast<std::size_t>(k);
          edges[i] = k < 2 ? FindEdge(runner, extras[0], k == 0 ? 1.0 : -1.0, o)
                           : FindEdge(runner, extras[i - 1], 1.0, o);
        },
        o.stop);
    res.positive = edges[0];
    res.negative = edges[1];
    res.sample_positive.assign(edges.begin() + 2, edges.end());
    res.interrupted = o.stop && o.stop->load();
  }
  res.runs = runner.runs();
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string RoaCsv(const RoaResult& r, bool with_uncertainty) {
  std::string out = "gamma[rad],gamma_dot[rad/s],recovered";
  out += with_uncertainty ? ",fraction,errors\n" : "\n";
  for (const RoaCell& c : r.cells) {
    if (!c.run) continue;
    common::AppendShortest(out, c.gamma);
    out += ',';
    common::AppendShortest(out, c.gamma_dot);
    out += c.recovered ? ",1" : ",0";
    if (with_uncertainty) {
      out += ',';
      common::AppendShortest(out, c.fraction);
      out += ',';
      out += std::to_string(c.errors);
    }
    out += '\n';
  }
  return out;
}

nlohmann::json RoaJson(const RoaResult& r, const RoaOptions& o, const std::string& source) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  const auto edge = [&](const RoaEdge& e) {
    return nlohmann::json{{"recovered", e.recovered}, {"failed", num(e.failed)}};
  };
  nlohmann::json j;
  j["scenario"] = source;
  j["grid"] = {{"gamma_max", o.gamma_max}, {"rate_max", o.rate_max}, {"n", o.n}};
  j["recovered_definition"] = "no terminal event and |gamma(end)| <= final_pitch";
  j["final_pitch"] = o.final_pitch;
  std::int64_t rec = 0;
  double frac = 0;
  std::int64_t robust = 0, errors = 0;
  std::int64_t cells_run = 0;
  for (const RoaCell& c : r.cells) {
    if (!c.run) continue;
    ++cells_run;
    rec += c.recovered;
    frac += c.fraction;
    robust += c.fraction >= 1.0;
    errors += c.errors;
  }
  const double n = static_cast<double>(std::max<std::int64_t>(cells_run, 1));
  j["cells"] = cells_run;
  if (r.interrupted) j["cells_planned"] = r.cells.size();
  j["cells_recovered"] = rec;
  j["recovered_fraction"] = static_cast<double>(rec) / n;
  j["largest_recoverable_pitch_at_zero_rate"] =
      r.interrupted
          ? nlohmann::json(nullptr)  // not searched to the end
          : nlohmann::json{{"positive", edge(r.positive)},
                           {"negative", edge(r.negative)},
                           {"tolerance", o.tolerance},
                           {"note",
                            "edge of the recoverable segment containing 0; failed = null: "
                            "recovers up to gamma_max"}};
  if (!o.uncertainty.empty()) {
    nlohmann::json u = nlohmann::json::array();
    for (std::size_t k = 0; k < o.uncertainty.size(); ++k)
      u.push_back({{"key", o.uncertainty[k].first},
                   {"nominal", r.nominal[k].second},
                   {"std", o.uncertainty[k].second}});
    j["uncertainty"] = {{"parameters", u}, {"samples", o.samples}, {"seed", o.seed}};
    j["mean_recovery_fraction"] = frac / n;
    j["cells_recovered_by_every_sample"] = robust;
    j["error_runs"] = errors;
    std::vector<double> e;
    for (const RoaEdge& s : r.sample_positive) e.push_back(s.recovered);
    std::sort(e.begin(), e.end());
    j["sample_largest_recoverable_pitch"] = {
        {"min", e.empty() ? nlohmann::json(nullptr) : num(e.front())},
        {"q05", num(Quantile(e, 0.05))},
        {"q50", num(Quantile(e, 0.5))},
        {"q95", num(Quantile(e, 0.95))},
        {"max", e.empty() ? nlohmann::json(nullptr) : num(e.back())}};
  }
  j["runs"] = r.runs;
  j["wall_time"] = r.wall_time;
  j["interrupted"] = r.interrupted;
  return j;
}

}  // namespace twip::sweep
