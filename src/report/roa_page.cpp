#include "twip/report/roa_page.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "twip/io/output.hpp"
#include "twip/sweep/sweep.hpp"

namespace twip::report {

FigureSeries RoaOutline(const sweep::RoaResult& r, bool (*selected)(const sweep::RoaCell&),
                        std::string label, int colour, int dash) {
  // Per rate row: the smallest and largest selected pitch.
  std::map<double, std::pair<double, double>> rows;
  std::vector<double> all_rates;
  for (const sweep::RoaCell& c : r.cells) {
    all_rates.push_back(c.gamma_dot);
    if (!selected(c)) continue;
    auto [it, fresh] = rows.try_emplace(c.gamma_dot, c.gamma, c.gamma);
    if (!fresh)
      it->second = {std::min(it->second.first, c.gamma), std::max(it->second.second, c.gamma)};
  }
  std::sort(all_rates.begin(), all_rates.end());
  all_rates.erase(std::unique(all_rates.begin(), all_rates.end()), all_rates.end());
  FigureSeries s;
  s.label = std::move(label);
  s.colour = colour;
  s.dash = dash;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Runs of consecutive rows with a selected cell, each drawn as its own closed outline.
  std::vector<std::vector<double>> runs;
  for (double rate : all_rates) {
    if (rows.count(rate)) {
      if (runs.empty() || runs.back().empty()) runs.emplace_back();
      runs.back().push_back(rate);
    } else if (!runs.empty() && !runs.back().empty()) {
      runs.emplace_back();
    }
  }
  for (const std::vector<double>& run : runs) {
    if (run.empty()) continue;
    for (double rate : run) s.x.push_back(rows[rate].second), s.y.push_back(rate);
    for (auto it = run.rbegin(); it != run.rend(); ++it)
      s.x.push_back(rows[*it].first), s.y.push_back(*it);
    s.x.push_back(rows[run.front()].second), s.y.push_back(run.front());  // closed
    s.x.push_back(nan), s.y.push_back(nan);
  }
  return s;
}

Page RoaPage(const sweep::RoaResult& r, const sweep::RoaOptions& o, const std::string& source,
             const std::string& command) {
  Page page;
  page.id = "roa";
  page.title = "Region of attraction: " + source;
  page.source = source;
  page.command = command;
  const bool unc = !o.uncertainty.empty();
  page.text =
      "Each grid cell is one closed-loop run from the initial pitch γ0 and pitch rate γ̇0 (the "
      "other "
      "initial values as in the scenario); it recovers when it ends without a terminal event and "
      "with "
      "|γ(end)| ≤ " +
      Significant(o.final_pitch) +
      " rad. The outlines pass through the centres of the outermost "
      "recovered cells of each pitch-rate row.";
  Experiment e;
  e.id = "roa";
  e.title = "Recovered initial states";
  Block b;
  b.title = "Map";
  Figure f;
  f.id = "roa-map";
  f.title = "Recovered initial pitch and pitch rate";
  f.x_label = "initial pitch γ0 [rad]";
  f.y_label = "initial pitch rate γ̇0 [rad/s]";
  f.kind = FigureKind::kXY;
  f.series.push_back(RoaOutline(
      r, [](const sweep::RoaCell& c) { return c.recovered; },
      unc ? "recovered (nominal parameters)" : "recovered", 0));
  if (unc) {
    f.series.push_back(RoaOutline(
        r, [](const sweep::RoaCell& c) { return c.fraction >= 0.5; },
        "recovered for at least half the samples", 1, 1));
    f.series.push_back(RoaOutline(
        r, [](const sweep::RoaCell& c) { return c.fraction >= 1.0; }, "recovered for every sample",
        2, 2));
  }
  FigureSeries edge;
  edge.label = "largest recoverable pitch at zero rate (bisection)";
  edge.colour = 3;
  edge.x = {-r.negative.recovered, r.positive.recovered};
  edge.y = {0, 0};
  f.series.push_back(edge);
  b.figures.push_back(f);

  int recovered = 0, all = 0;
  for (const sweep::RoaCell& c : r.cells) recovered += c.recovered, all += unc && c.fraction >= 1.0;
  Table settings{"Grid and runs", {"quantity", "value"}, {}, -1};
  settings.rows.push_back({"grid", std::to_string(o.n) + " × " +
                                       std::to_string(o.rate_max > 0 ? o.n : 1) +
                                       " cells, |γ0| ≤ " + Significant(o.gamma_max) +
                                       " rad, |γ̇0| ≤ " + Significant(o.rate_max) + " rad/s"});
  settings.rows.push_back({"cells recovered (nominal)",
                           std::to_string(recovered) + " of " + std::to_string(r.cells.size())});
  if (unc) {
    std::string keys;
    for (const auto& [k, s] : o.uncertainty)
      keys += (keys.empty() ? "" : ", ") + k + " ± " + Significant(s);
    settings.rows.push_back(
        {"parameter uncertainty", keys + " (" + std::to_string(o.samples) + " samples)"});
    settings.rows.push_back({"cells recovered for every sample", std::to_string(all)});
  }
  settings.rows.push_back(
      {"closed-loop runs", std::to_string(r.runs) + (r.interrupted ? " (interrupted)" : "")});
  settings.rows.push_back({"wall time", Significant(r.wall_time, 3) + " s"});
  b.tables.push_back(settings);

  Table edges{"Largest recoverable initial pitch at zero rate (bisection to " +
                  Significant(o.tolerance) + " rad)",
              {"side", "recovers up to [rad]", "fails at [rad]"},
              {},
              -1};
  edges.rows.push_back(
      {"γ0 > 0", Significant(r.positive.recovered), Significant(r.positive.failed)});
  edges.rows.push_back(
      {"γ0 < 0", Significant(-r.negative.recovered), Significant(-r.negative.failed)});
  if (unc && !r.sample_positive.empty()) {
    std::vector<double> v;
    for (const sweep::RoaEdge& s : r.sample_positive) v.push_back(s.recovered);
    std::sort(v.begin(), v.end());
    const auto q = [&](double p) { return Significant(sweep::Quantile(v, p)); };
    edges.rows.push_back({"γ0 > 0, parameter samples: 5 / 50 / 95 %",
                          q(0.05) + " / " + q(0.5) + " / " + q(0.95), ""});
  }
  b.tables.push_back(edges);
  e.blocks.push_back(std::move(b));
  page.experiments.push_back(std::move(e));
  return page;
}

void WriteRoa(const std::filesystem::path& dir, const sweep::RoaResult& r,
              const sweep::RoaOptions& o, const std::string& source, const std::string& command) {
  const bool uncertainty = !o.uncertainty.empty();
  io::WriteFileAtomically(dir / "roa.csv", sweep::RoaCsv(r, uncertainty));
  io::WriteFileAtomically(dir / "roa.json", sweep::RoaJson(r, o, source).dump(2) + "\n");
  io::WriteFileAtomically(dir / "report.html", BuildBlocksPageHtml(RoaPage(r, o, source, command)));
}

}  // namespace twip::report
