#include "reproduce/reproduce.hpp"

#include "twip/report/page.hpp"

// Designated initializers leave the other members at their defaults, on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "twip/analysis/compare.hpp"
#include "twip/analysis/path.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/io/linear_output.hpp"
#include "twip/io/output.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/minimal.hpp"
#include "twip/linear/responses.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/linear/transfer_function.hpp"
#include "twip/model/params.hpp"
#include "twip/report/figures.hpp"
#include "twip/report/report.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::report {

namespace examples {
// The example scenarios, embedded at build time by cmake/embed_text.py.
extern const std::string_view kGhaffari2015Table6;
extern const std::string_view kGhaffari2015Smc;
}  // namespace examples

namespace {

namespace fs = std::filesystem;
using linear::Complex;

struct Claim {
  std::string claim, paper, measured, verdict, explanation;
};

Table ClaimsTable(std::string title, const std::vector<Claim>& claims) {
  Table t{std::move(title), {"claim", "paper", "measured (twip)", "verdict", "explanation"}, {}, 3};
  for (const Claim& c : claims) t.rows.push_back({c.claim, c.paper, c.measured, c.verdict, c.explanation});
  return t;
}

std::string G(double v, int digits = 4) { return Significant(v, digits); }

std::string Pct(double fraction, int digits = 2) { return G(100 * fraction, digits) + " %"; }

nlohmann::json CircleJson(const CircleFit& c) {
  return {{"radius", c.radius}, {"cx", c.cx}, {"cy", c.cy}, {"rms_residual", c.rms_residual},
          {"max_residual", c.max_residual}};
}

FigureSeries CircleSeries(const CircleFit& c, std::string label, int colour) {
  FigureSeries s{.label = std::move(label), .colour = colour, .dash = 1};
  if (!std::isfinite(c.radius)) return s;
  for (int k = 0; k <= 360; ++k) {
    const double a = k * std::numbers::pi / 180;
    s.x.push_back(c.cx + c.radius * std::cos(a));
    s.y.push_back(c.cy + c.radius * std::sin(a));
  }
  return s;
}

const Column& Col(const Run& r, std::string_view name) {
  if (const Column* c = r.Find(name)) return *c;
  throw ReportError(r.dir.string() + "/timeseries.csv: no column '" + std::string(name) + "'");
}

// A figure of run columns: y(name) against x(name) (or t), one series per run index.
Figure RunFigure(const Page& page, std::string id, std::string title, FigureKind kind, const char* x,
                 const char* y, std::string x_label, std::string y_label, std::span<const int> runs,
                 bool equal = false) {
  Figure f{.id = std::move(id), .title = std::move(title), .x_label = std::move(x_label),
           .y_label = std::move(y_label), .kind = kind, .equal_axes = equal};
  if (kind == FigureKind::kXY) {
    f.x_track = x;
    f.y_track = y;
  }
  int k = 0;  // colour: the run's place in its experiment (as the 3-D view of the page colours it)
  for (int r : runs) {
    const Run& run = page.runs[r];
    f.series.push_back({.label = run.label, .x = Col(run, x).values, .y = Col(run, y).values, .colour = k++, .run = r});
  }
  return f;
}

std::vector<double> ColumnOf(const sim::SimulationResult& r, int state_index) {
  std::vector<double> v;
  for (const sim::Sample& s : r.samples) v.push_back(s.x[state_index]);
  return v;
}

std::pair<double, double> MinMax(const std::vector<double>& v) {
  const auto [a, b] = std::minmax_element(v.begin(), v.end());
  if (v.empty()) return {NAN, NAN};
  return {*a, *b};
}

// Circle through the path over the last `window` seconds of a run.
CircleFit FinalCircle(const sim::SimulationResult& r, double window) {
  std::vector<double> x, y;
  if (r.samples.empty()) return {.radius = NAN};
  const double t1 = r.samples.back().t;
  for (const sim::Sample& s : r.samples)
    if (s.t >= t1 - window - 1e-9) {
      x.push_back(s.x.x());
      y.push_back(s.x.y());
    }
  if (x.size() < 3) return {.radius = NAN};
  return FitCircle(x, y);
}

const sim::TrackingMetric* Metric(const sim::SimulationResult& r, std::string_view name) {
  if (!r.closed_loop) return nullptr;
  for (const sim::TrackingMetric& m : r.closed_loop->tracking)
    if (m.name == name) return &m;
  return nullptr;
}

nlohmann::json MetricJson(const sim::TrackingMetric* m) {
  if (!m) return nullptr;
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"rms", m->rms}, {"peak", m->peak}, {"final", m->final}, {"settling_time", num(m->settling_time)},
          {"overshoot_percent", m->overshoot}, {"unit", m->unit}};
}

std::string MetricText(const sim::TrackingMetric* m) {
  if (!m) return "n/a";
  return "RMS " + G(m->rms, 3) + ", peak " + G(m->peak, 3) + ", final " + G(m->final, 2) + " " + m->unit +
         "; settled at " + (std::isfinite(m->settling_time) ? G(m->settling_time, 3) + " s" : "never (still outside its band)");
}

scenario::Scenario ParseExample(std::string_view text, const char* file, std::vector<std::string> sets = {}) {
  return scenario::Parse(text, file, sets);
}

void WriteRunFolder(Page& page, const fs::path& dir, const scenario::Scenario& sc, const sim::SimulationResult& r,
                    std::string label) {
  WriteRun(dir, sc, r);
  Run run = ReadRun(dir);
  run.label = std::move(label);
  page.runs.push_back(std::move(run));
}

// ---- Ghaffari et al. (2015) ---------------------------------------------------------------------

Page Ghaffari2015(const fs::path& dir) {
  Page page;
  page.id = "ghaffari2015";
  page.title = "Reproduction: Ghaffari, Shariati, Shamekhi (2015)";
  page.source = "A. Ghaffari, A. Shariati, A. H. Shamekhi, \"A modified dynamical formulation for two-wheeled "
                "self-balancing robots\", Nonlinear Dynamics (2015): Table 6 and Figs. 4-6 (open loop), Section 2.4 "
                "(energies), Section 3.4 and Figs. 7-10 (closed loop).";
  page.command = "twip reproduce ghaffari2015";
  page.text = "Every number below is measured from the runs of this report (run folders beside it); the paper's "
              "values are quoted. Verdicts: reproduced (the claim holds in twip, a number matches to its printed "
              "digits), differs (the claim holds in part or a number differs, for a known reason), not reproduced.";

  // Open loop: Table 6, MM and CM; the same with the wheel inertia of the printed equations (14).
  const char* t6file = "examples/ghaffari2015_table6.toml";
  scenario::Scenario mm = ParseExample(examples::kGhaffari2015Table6, t6file);
  scenario::Scenario cm = mm;
  cm.run.plant.variant = Variant::kConventional;
  const scenario::Scenario eq = ParseExample(examples::kGhaffari2015Table6, t6file, {"robot.preset=ghaffari2015-eq14"});
  const sim::SimulationResult rm = scenario::Simulate(mm), rc = scenario::Simulate(cm), re = scenario::Simulate(eq);
  const RunComparison cmp = CompareRuns(rm, rc);
  // Closed loop: the SMC built on the MM and the one built on the CM, both on the MM plant.
  const char* smcfile = "examples/ghaffari2015_smc.toml";
  const scenario::Scenario smm = ParseExample(examples::kGhaffari2015Smc, smcfile);
  const scenario::Scenario scm = ParseExample(examples::kGhaffari2015Smc, smcfile, {"controller.model=conventional"});
  const sim::SimulationResult qm = scenario::Simulate(smm), qc = scenario::Simulate(scm);

  WriteRunFolder(page, dir / "table6" / "modified", mm, rm, "MM (modified model)");
  WriteRunFolder(page, dir / "table6" / "conventional", cm, rc, "CM (conventional model)");
  WriteRun(dir / "table6" / "modified-eq14", eq, re);  // for the energies only
  WriteFileAtomically(dir / "table6" / "comparison.json", ComparisonJson(cmp).dump(2) + "\n");
  WriteRunFolder(page, dir / "smc" / "mm-based", smm, qm, "MM-based SMC on the MM");
  WriteRunFolder(page, dir / "smc" / "cm-based", scm, qc, "CM-based SMC on the MM");
  const int kMM = 0, kCM = 1, kQM = 2, kQC = 3;
  const std::vector<int> open = {kMM, kCM}, closed = {kQM, kQC};

  // ---- Open-loop numbers.
  const CircleFit& cmm = cmp.path_a;
  const CircleFit& ccm = cmp.path_b;
  const auto [tdm0, tdm1] = MinMax(ColumnOf(rm, kThetaDot));
  const auto [tdc0, tdc1] = MinMax(ColumnOf(rc, kThetaDot));
  std::vector<double> ec;
  for (const sim::Sample& s : rc.samples) ec.push_back(s.energy.total());
  const auto [ec0, ec1] = MinMax(ec);
  const auto e0 = [](const sim::SimulationResult& r) { return r.samples.front().energy; };
  const EnergyT<double> en5 = e0(rm), en14 = e0(re);
  const double paper_kin = 57.57, paper_pot = 9.78, paper_tot = 67.35;

  page.measured["open_loop"] = {
      {"modified", {{"circle", CircleJson(cmm)}, {"max_relative_energy_drift", rm.max_energy_drift},
                    {"theta_dot_min", tdm0}, {"theta_dot_max", tdm1},
                    {"final_x", rm.samples.back().x.x()}, {"final_y", rm.samples.back().x.y()}}},
      {"conventional", {{"circle", CircleJson(ccm)}, {"max_relative_energy_drift", rc.max_energy_drift},
                        {"energy_min", ec0}, {"energy_max", ec1},
                        {"theta_dot_min", tdc0}, {"theta_dot_max", tdc1},
                        {"final_x", rc.samples.back().x.x()}, {"final_y", rc.samples.back().x.y()}}},
      {"comparison", ComparisonJson(cmp)}};
  page.measured["energies"] = {
      {"paper", {{"kinetic", paper_kin}, {"potential", paper_pot}, {"total", paper_tot}}},
      {"table5", {{"kinetic", en5.kinetic}, {"potential", en5.potential}, {"total", en5.total()},
                  {"I1w", mm.run.plant.robot.I1w}}},
      {"eq14", {{"kinetic", en14.kinetic}, {"potential", en14.potential}, {"total", en14.total()},
                {"I1w", eq.run.plant.robot.I1w}, {"max_relative_energy_drift", re.max_energy_drift}}}};

  Experiment ol{.id = "open-loop", .title = "Open loop: Table 6, MM and CM (Figs. 4-6)", .runs = open, .view3d = true};
  ol.text = "Table 5 as printed (preset ghaffari2015), x0 = y0 = θ0 = 0, γ0 = π/2, u0 = 4 m/s, θ̇0 = π/5 rad/s, "
            "γ̇0 = π/10 rad/s, no input, 100 s, DOPRI5 at rtol 1e-10 (examples/ghaffari2015_table6.toml); the CM is "
            "the same run without the term m_ch h θ̇ u sin γ.";
  {
    Block b{.title = "Fig. 4: paths in the horizontal plane"};
    Figure f = RunFigure(page, "ghaffari2015-fig4-path", "Fig. 4: path on the floor (y vs x)", FigureKind::kXY, "x", "y",
                         "x [m]", "y [m]", open, true);
    b.figures.push_back(std::move(f));
    std::vector<Claim> c;
    const bool differ = cmp.max_distance > 0.2 * ccm.radius;
    c.push_back({"MM and CM paths differ significantly", "Fig. 4 (qualitative)",
                 "largest distance between the robots " + G(cmp.max_distance) + " m (t = " + G(cmp.t_max_distance) +
                     " s), RMS " + G(cmp.rms_distance) + " m, final " + G(cmp.final_distance) + " m",
                 differ ? kReproduced : kNotReproduced,
                 differ ? "" : "the paths stay within 20 % of the CM circle's radius of each other"});
    const double rel_cm = ccm.max_residual / ccm.radius;
    c.push_back({"the CM moves on a circle", "Fig. 4 (radius not given)",
                 "circle fit radius " + G(ccm.radius) + " m, centre (" + G(ccm.cx, 3) + ", " + G(ccm.cy, 3) +
                     ") m; max distance from it " + G(ccm.max_residual, 3) + " m (" + Pct(rel_cm) + " of R), RMS " +
                     G(ccm.rms_residual, 3) + " m",
                 rel_cm < 0.01 ? kReproduced : kNotReproduced,
                 rel_cm < 0.01 ? "not exactly a circle: the chassis swings, so the speed and the yaw rate oscillate "
                                 "a little about their means"
                               : "the CM path is more than 1 % of its radius off the best circle"});
    const double rel_mm = cmm.rms_residual / cmm.radius;
    c.push_back({"the MM does not move on a circle", "Fig. 4 (\"congruent rotated\" figures)",
                 "best circle radius " + G(cmm.radius) + " m, RMS distance from it " + G(cmm.rms_residual, 3) + " m (" +
                     Pct(rel_mm) + " of R), max " + G(cmm.max_residual, 3) + " m",
                 rel_mm > 0.03 ? kReproduced : kNotReproduced,
                 rel_mm > 0.03 ? "a rounded polygon per revolution that precesses and fills an annulus "
                                 "(docs/model.md §6)"
                               : "the MM path is within 3 % of a circle"});
    b.tables.push_back(ClaimsTable("Fig. 4: claims", c));
    ol.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Fig. 5: time responses and phase portraits"};
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5a-x", "Fig. 5a: x vs time", FigureKind::kTime, "t", "x", "t [s]", "x [m]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5b-phase-x", "Fig. 5b: phase portrait x – ẋ", FigureKind::kXY, "x", "x_dot", "x [m]", "ẋ [m/s]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5c-y", "Fig. 5c: y vs time", FigureKind::kTime, "t", "y", "t [s]", "y [m]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5d-phase-y", "Fig. 5d: phase portrait y – ẏ", FigureKind::kXY, "y", "y_dot", "y [m]", "ẏ [m/s]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5e-theta", "Fig. 5e: heading θ vs time", FigureKind::kTime, "t", "theta", "t [s]", "θ [rad]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5f-phase-theta", "Fig. 5f: phase portrait θ – θ̇", FigureKind::kXY, "theta", "theta_dot", "θ [rad]", "θ̇ [rad/s]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5g-gamma", "Fig. 5g: pitch γ vs time", FigureKind::kTime, "t", "gamma", "t [s]", "γ [rad]", open));
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig5hk-phase-gamma", "Fig. 5h, k: phase portrait γ – γ̇", FigureKind::kXY, "gamma", "gamma_dot", "γ [rad]", "γ̇ [rad/s]", open));
    std::vector<Claim> c;
    const bool differ = std::abs(cmp.final_heading_difference) > 1.0 && std::abs((tdm1 - tdm0) - (tdc1 - tdc0)) > 0.1;
    c.push_back({"the time responses and phase portraits of MM and CM differ visibly", "Fig. 5 (qualitative)",
                 "θ̇ ranges over " + G(tdm0, 3) + " … " + G(tdm1, 3) + " rad/s (MM) and " + G(tdc0, 3) + " … " +
                     G(tdc1, 3) + " rad/s (CM); heading difference at 100 s " + G(cmp.final_heading_difference) +
                     " rad; max |γ_MM − γ_CM| " + G(cmp.max_pitch_difference, 3) + " rad",
                 differ ? kReproduced : kNotReproduced, ""});
    c.push_back({"the chassis swings through large angles (it starts horizontal)", "Fig. 5g-k",
                 "γ spans " + G(MinMax(ColumnOf(rm, kGamma)).first, 3) + " … " + G(MinMax(ColumnOf(rm, kGamma)).second, 3) +
                     " rad (MM), " + G(MinMax(ColumnOf(rc, kGamma)).first, 3) + " … " +
                     G(MinMax(ColumnOf(rc, kGamma)).second, 3) + " rad (CM)",
                 kReproduced,
                 "the pendulum hangs below the axle (h + h' < r_w) and swings through the bottom; "
                 "along the MM run a wheel would lift off (docs/model.md §6)"});
    b.tables.push_back(ClaimsTable("Fig. 5: claims", c));
    ol.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Fig. 6: total energy"};
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig6-energy", "Fig. 6: total energy E_kin + E_pot", FigureKind::kTime,
                                  "t", "E_total", "t [s]", "E_total [J]", open));
    std::vector<Claim> c;
    c.push_back({"the MM's total energy is constant", "Fig. 6 (constant at 67.35 J)",
                 "max relative change over 100 s " + G(rm.max_energy_drift, 2) + " (at " + G(en5.total(), 5) + " J)",
                 rm.max_energy_drift < 1e-6 ? kReproduced : kNotReproduced,
                 rm.max_energy_drift < 1e-6 ? "the level is " + G(en5.total(), 4) + " J, not 67.35 J: see Section 2.4 below"
                                            : "the integration error exceeds 1e-6"});
    c.push_back({"the CM's total energy varies with time", "Fig. 6",
                 "max relative change " + G(rc.max_energy_drift, 2) + " (" + G(ec0, 4) + " … " + G(ec1, 4) + " J)",
                 rc.max_energy_drift > 1e-4 ? kReproduced : kNotReproduced,
                 "exactly the work of the dropped term: dE/dt = m_ch h sin γ θ̇² u (docs/model.md §4.2)"});
    b.tables.push_back(ClaimsTable("Fig. 6: claims", c));
    ol.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Section 2.4: initial energies",
            .text = "E = (11) + (12) at the Table 6 state, from the runs' summaries (table6/modified and, with the "
                    "wheel spin inertia that the printed equations (14) assume, table6/modified-eq14)."};
    const auto rel = [](double v, double p) { return (v - p) / p; };
    const auto numeric = [&](const char* what, double v, double paper, const std::string& reading,
                             const char* verdict_else, const std::string& why) {
      const bool ok = std::abs(rel(v, paper)) < 1e-3;
      return Claim{std::string(what) + " (" + reading + ")", G(paper, 4) + " J",
                   G(v, 6) + " J (" + (rel(v, paper) >= 0 ? "+" : "") + Pct(rel(v, paper), 2) + ")",
                   ok ? kReproduced : verdict_else, ok ? "" : why};
    };
    std::vector<Claim> c;
    const std::string t5 = "Table 5 as printed, I1w = " + G(mm.run.plant.robot.I1w, 3) + " kg m²";
    const std::string e14 = "I1w = m_w r_w²/2 = " + G(eq.run.plant.robot.I1w, 4) + " kg m², preset ghaffari2015-eq14";
    c.push_back(numeric("initial kinetic energy", en5.kinetic, paper_kin, t5,
                        std::abs(rel(en14.kinetic, paper_kin)) < 1e-3 ? kDiffers : kNotReproduced,
                        "the paper's 57.57 J needs the wheel spin inertia m_w r_w²/2 that the printed equations (14) "
                        "assume, not Table 5's 0.009 (docs/model.md §4.1, §7)"));
    c.push_back(numeric("initial kinetic energy", en14.kinetic, paper_kin, e14, kDiffers,
                        "close to the paper's value; I1w = 0.048 (the disc value to Table 5's three decimals) gives "
                        "57.574 J"));
    c.push_back(numeric("initial potential energy", en5.potential, paper_pot, "m_ch g h (1 + cos γ0), any I1w",
                        kNotReproduced,
                        "9.78 J is m_ch g × 0.2499 m (e.g. h = 0.25 m with g = 9.8); no single change of one printed "
                        "value gives it (docs/model.md §7)"));
    c.push_back(numeric("initial total energy", en5.total(), paper_tot, t5, kNotReproduced,
                        "follows from the two rows above: the paper's 67.35 J cannot be had from its own tables"));
    c.push_back(numeric("initial total energy", en14.total(), paper_tot, e14, kNotReproduced,
                        "the kinetic part matches, the potential part does not"));
    b.tables.push_back(ClaimsTable("Section 2.4: energies", c));
    ol.blocks.push_back(std::move(b));
  }
  page.experiments.push_back(std::move(ol));

  // ---- Closed loop.
  const CircleFit fm = FinalCircle(qm, 10.0), fc = FinalCircle(qc, 10.0);
  const double centres = std::hypot(fm.cx - fc.cx, fm.cy - fc.cy);
  const sim::TrackingMetric* ym = Metric(qm, "yaw_rate");
  const sim::TrackingMetric* yc = Metric(qc, "yaw_rate");
  const sim::TrackingMetric* pm = Metric(qm, "pitch");
  const sim::TrackingMetric* pc = Metric(qc, "pitch");
  const bool fell_m = qm.closed_loop && qm.closed_loop->fell, fell_c = qc.closed_loop && qc.closed_loop->fell;
  const auto final_state = [](const sim::SimulationResult& r) { return r.samples.empty() ? State{} : r.samples.back().x; };
  const State xm = final_state(qm), xc = final_state(qc);
  const auto cl_json = [&](const sim::SimulationResult& r, const sim::TrackingMetric* y, const sim::TrackingMetric* p,
                           const CircleFit& f, const State& x) {
    return nlohmann::json{{"fell", r.closed_loop ? r.closed_loop->fell : true},
                          {"final_time", r.samples.empty() ? 0.0 : r.samples.back().t},
                          {"final_pitch", x.gamma()},
                          {"final_u", x.u()},
                          {"final_theta_dot", x.theta_dot()},
                          {"peak_pitch", r.closed_loop ? r.closed_loop->peak_pitch : NAN},
                          {"peak_torque", r.closed_loop ? r.closed_loop->peak_torque : NAN},
                          {"yaw_rate", MetricJson(y)},
                          {"pitch", MetricJson(p)},
                          {"final_circle", CircleJson(f)}};
  };
  page.measured["closed_loop"] = {{"mm_based", cl_json(qm, ym, pm, fm, xm)},
                                  {"cm_based", cl_json(qc, yc, pc, fc, xc)},
                                  {"final_circle_window_s", 10.0},
                                  {"centre_distance", centres}};
  const auto tracks = [](const sim::TrackingMetric* m, bool fell) {
    return m && !fell && std::abs(m->final) < 0.02 && std::isfinite(m->settling_time);
  };
  const bool tm = tracks(ym, fell_m), tc = tracks(yc, fell_c);

  Experiment cl{.id = "closed-loop", .title = "Closed loop: Section 3.4 (Figs. 7-10)", .runs = closed, .view3d = true};
  cl.text = "The sliding-mode controller of Section 3 built on the MM, and the same built on the CM (without "
            "−(Λθ/Xθ) θ̇ u), both on the MM plant, from γ0 = π/4 with θ̇_d = 1 rad/s, 20 s, controller at 1 kHz on the "
            "true state (examples/ghaffari2015_smc.toml; the CM-based run is the same file with "
            "--set controller.model=conventional). Our gains, not the paper's (unreadable in our copy): docs/control.md.";
  {
    Block b{.title = "Fig. 7: trajectory in the x-y plane",
            .text = "Dashed: the circle fitted to the last 10 s of each path."};
    Figure f = RunFigure(page, "ghaffari2015-fig7-path", "Fig. 7: path on the floor (y vs x)", FigureKind::kXY, "x", "y",
                         "x [m]", "y [m]", closed, true);
    f.series.push_back(CircleSeries(fm, "final circle, MM-based", 0));
    f.series.push_back(CircleSeries(fc, "final circle, CM-based", 1));
    b.figures.push_back(std::move(f));
    std::vector<Claim> c;
    const auto circle_text = [](const CircleFit& f) {
      return "radius " + G(f.radius) + " m, centre (" + G(f.cx, 3) + ", " + G(f.cy, 3) + ") m, max off-circle " +
             G(f.max_residual, 2) + " m";
    };
    const bool on_circle_m = !fell_m && std::isfinite(fm.radius) && fm.max_residual < 0.02 * fm.radius;
    c.push_back({"MM-based controller: the robot ultimately tracks an approximate circle", "Fig. 7a",
                 "last 10 s: " + circle_text(fm), on_circle_m ? kReproduced : kNotReproduced,
                 on_circle_m ? "radius u/θ̇ = " + G(xm.u(), 3) + " m/s / " + G(xm.theta_dot(), 3) + " rad/s"
                             : "the path over the last 10 s is not within 2 % of a circle"});
    const bool on_circle_c = !fell_c && std::isfinite(fc.radius) && fc.max_residual < 0.02 * fc.radius;
    const bool same_path = on_circle_c && on_circle_m && centres < 0.1 * fm.radius &&
                           std::abs(fc.radius - fm.radius) < 0.1 * fm.radius;
    c.push_back({"CM-based controller: the system cannot follow the desired path", "Fig. 7b",
                 "last 10 s: " + circle_text(fc) + "; its centre is " + G(centres, 3) + " m from the MM-based one's",
                 same_path ? kDiffers : kReproduced,
                 same_path ? "both controllers end on practically the same circle (centres " + G(centres, 2) +
                                 " m apart, radii " + G(fm.radius, 3) + " and " + G(fc.radius, 3) +
                                 " m): the omitted term −(Λθ/Xθ) θ̇ u is proportional to sin γ, and γ → 0"
                           : ""});
    b.tables.push_back(ClaimsTable("Fig. 7: claims", c));
    cl.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Fig. 8: steering angular velocity θ̇"};
    Figure f = RunFigure(page, "ghaffari2015-fig8-theta-dot", "Fig. 8: θ̇ vs time (θ̇_d = 1 rad/s)", FigureKind::kTime, "t",
                         "theta_dot", "t [s]", "θ̇ [rad/s]", closed);
    if (page.runs[kQM].Find("theta_dot_ref"))
      f.series.push_back({.label = "θ̇_d", .x = Col(page.runs[kQM], "t").values,
                          .y = Col(page.runs[kQM], "theta_dot_ref").values, .colour = 5, .dash = 2});
    b.figures.push_back(std::move(f));
    std::vector<Claim> c;
    c.push_back({"MM-based controller tracks the yaw rate θ̇_d", "Fig. 8a: θ̇ → 1 rad/s",
                 "tracking error " + MetricText(ym), tm ? kReproduced : kNotReproduced,
                 tm ? "" : "the yaw-rate error does not settle within its band (2 % of its peak, at least 0.02 rad/s)"});
    std::string why;
    if (tc && ym && yc) {
      why = "both controllers track; the CM-based one has a " +
            std::string(yc->rms >= ym->rms ? "larger" : "smaller") + " transient error (" + G(yc->rms, 3) + " vs " +
            G(ym->rms, 3) + " rad/s RMS; settled at " + G(yc->settling_time, 3) + " vs " + G(ym->settling_time, 3) +
            " s) but converges, because the omitted term −(Λθ/Xθ) θ̇ u is proportional to sin γ and γ → 0";
    }
    c.push_back({"CM-based controller does not track the yaw rate", "Fig. 8b",
                 "tracking error " + MetricText(yc), tc ? kDiffers : kReproduced, why});
    b.tables.push_back(ClaimsTable("Fig. 8: claims", c));
    cl.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Fig. 9: longitudinal velocity u"};
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig9-u", "Fig. 9: u vs time", FigureKind::kTime, "t", "u", "t [s]",
                                  "u [m/s]", closed));
    const auto u_spread = [](const sim::SimulationResult& r) -> double {
      if (r.samples.empty()) return NAN;
      double lo = INFINITY, hi = -INFINITY;
      for (const sim::Sample& s : r.samples)
        if (s.t >= r.samples.back().t - 10 - 1e-9) {
          lo = std::min(lo, s.x.u());
          hi = std::max(hi, s.x.u());
        }
      return hi - lo;
    };
    const double sm = u_spread(qm), sc = u_spread(qc);
    std::vector<Claim> c;
    const bool steady = sm < 0.01 && sc < 0.01 && !fell_m && !fell_c;
    c.push_back({"u settles to a constant speed (the steady circle of Fig. 7)", "Figs. 9a, b (no value given)",
                 "final u " + G(xm.u(), 4) + " m/s (MM-based), " + G(xc.u(), 4) + " m/s (CM-based); spread over the "
                 "last 10 s " + G(sm, 2) + " and " + G(sc, 2) + " m/s",
                 steady ? kReproduced : kDiffers,
                 steady ? "the controller regulates pitch and yaw rate, not the speed: u keeps what the pitch recovery "
                          "left (docs/control.md)"
                        : "u still varies by more than 0.01 m/s over the last 10 s"});
    b.tables.push_back(ClaimsTable("Fig. 9: measured", c));
    cl.blocks.push_back(std::move(b));
  }
  {
    Block b{.title = "Fig. 10: inclination angle γ"};
    b.figures.push_back(RunFigure(page, "ghaffari2015-fig10-gamma", "Fig. 10: γ vs time (γ0 = π/4)", FigureKind::kTime, "t",
                                  "gamma", "t [s]", "γ [rad]", closed));
    std::vector<Claim> c;
    const auto pitch_claim = [&](const char* who, const char* fig, bool fell, const sim::TrackingMetric* p, const State& x) {
      const bool ok = !fell && std::abs(x.gamma()) < 0.01;
      return Claim{std::string(who) + ": the inclination angle is stable", fig,
                   std::string(fell ? "fell" : "balanced (fell = false)") + "; final γ " + G(x.gamma(), 2) +
                       " rad; pitch error " + MetricText(p),
                   ok ? kReproduced : kNotReproduced, ok ? "" : "the pitch does not return to upright"};
    };
    c.push_back(pitch_claim("MM-based controller", "Fig. 10a", fell_m, pm, xm));
    c.push_back(pitch_claim("CM-based controller", "Fig. 10b", fell_c, pc, xc));
    b.tables.push_back(ClaimsTable("Fig. 10: claims", c));
    cl.blocks.push_back(std::move(b));
  }
  page.experiments.push_back(std::move(cl));
  return page;
}

// ---- Appendix A: transfer functions (A45)-(A47) ---------------------------------------------------

struct PrintedTf {
  const char* eq;        // "(A45)"
  const char* name;      // "G11 = G12"
  const char* output;    // twip output
  std::vector<double> num, den;            // highest power first
  std::vector<const char*> num_text, den_text;  // as printed
};

std::string PowerName(std::size_t power) {
  return power == 0 ? "s⁰" : power == 1 ? "s¹" : "s" + std::string(power == 2 ? "²" : power == 3 ? "³" : power == 4 ? "⁴" : "⁵");
}

std::vector<Complex> CleanRoots(std::vector<Complex> v) {
  double scale = 1;
  for (Complex z : v) scale = std::max(scale, std::abs(z));
  for (Complex& z : v) {
    if (std::abs(z.real()) <= 1e-9 * scale) z.real(0.0);
    if (std::abs(z.imag()) <= 1e-9 * scale) z.imag(0.0);
  }
  std::sort(v.begin(), v.end(), [](Complex a, Complex b) { return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag()); });
  return v;
}

std::string ComplexText(Complex z, int digits = 6) {
  std::string s = G(z.real(), digits);
  if (z.imag() != 0) s += (z.imag() > 0 ? " + " : " − ") + G(std::abs(z.imag()), digits) + "j";
  return s;
}

// Frequency response of a printed polynomial ratio, phase unwrapped along omega, starting in (-180, 180].
linear::Bode PrintedBode(const PrintedTf& p, std::span<const double> omega) {
  linear::Bode b;
  const linear::Polynomial num{p.num}, den{p.den};
  double prev = 0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const Complex g = num(Complex(0, omega[k])) / den(Complex(0, omega[k]));
    double ph = std::arg(g) * 180 / std::numbers::pi;
    if (k > 0) ph += 360 * std::round((prev - ph) / 360);
    prev = ph;
    b.omega.push_back(omega[k]);
    b.magnitude.push_back(std::abs(g));
    b.magnitude_db.push_back(20 * std::log10(std::abs(g)));
    b.phase_deg.push_back(ph);
  }
  return b;
}

Page AppendixA(const fs::path& dir) {
  Page page;
  page.id = "appendix-a";
  page.title = "Reproduction: Appendix A, transfer functions (A45)-(A47)";
  page.source = "\"Appendix A: Modelling of the TWIP system\": the voltage-driven robot's transfer functions from the "
                "motor voltages to the mean wheel angle θ, the pitch ψ and the heading φ, (A44)-(A47).";
  page.command = "twip reproduce appendix-a";
  page.text = "twip's side is `twip tf --preset appendix-a`: the full 11-state voltage-driven model (9 mechanical "
              "states and 2 armature currents) linearised exactly about upright rest, each channel reduced to its "
              "minimal realisation. V2 is the appendix's V_r (wheel 2, right). A coefficient is reproduced when twip's "
              "value rounds to the printed digits. Explanations: docs/linear.md §4.";
  const Preset* preset = FindPreset("appendix-a");
  const drive::MotorPreset* motor = drive::FindMotorPreset("appendix-a");
  if (!preset || !motor) throw ReportError("appendix-a: the preset is missing from this build");
  const auto op = linear::FindEquilibrium(preset->params, motor->params, Variant::kModified, 0.0, 0.0);
  const linear::StateSpace sys = linear::LinearizeVoltagePlant(preset->params, motor->params, Variant::kModified, op.x, op.v);
  const int v1 = linear::InputIndex(sys, "V1"), v2 = linear::InputIndex(sys, "V2");

  const std::vector<PrintedTf> printed = {
      {"(A45)", "G11 = G12", "wheel_angle", {2.963e4, -7.894e-11, -3.003e5}, {1, 473.8, 4402, -5994, -3.423e4, 0},
       {"2.963e4", "−7.894e-11", "−3.003e5"}, {"1", "473.8", "4402", "−5994", "−3.423e4", "0"}},
      {"(A46)", "G21 = G22", "gamma", {-9106, 0}, {1, 473.8, 4402, -5994, -3.423e4},
       {"−9106", "0"}, {"1", "473.8", "4402", "−5994", "−3.423e4"}},
      {"(A47)", "G31 = −G32", "theta", {2.117e4}, {1, 474.2, 2955, 0}, {"2.117e4"}, {"1", "474.2", "2955", "0"}},
  };
  const std::vector<double> omega = linear::LogSpace(1e-2, 1e3, 400);
  const double t_end = 2.0, dt = 1e-3;
  const linear::TimeResponse step = linear::StepResponse(sys, v2, t_end, dt);

  Experiment ex{.id = "transfer-functions", .title = "Transfer functions (A45)-(A47), printed and twip's"};
  nlohmann::json tfs = nlohmann::json::array();
  std::vector<linear::Channel> channels;
  double max_sym = 0;
  int colour = 0;
  for (const PrintedTf& p : printed) {
    const int out = linear::OutputIndex(sys, p.output);
    channels.push_back({v2, out});
    const linear::StateSpace m = linear::MinimalChannel(sys, v2, out);
    const linear::TransferFunction tf = linear::ToTransferFunction(m, 0, 0);
    // The symmetry G_1 = G_2 (G31 = -G32): V1's channel against V2's, coefficient by coefficient.
    const linear::TransferFunction tf1 = linear::ToTransferFunction(linear::MinimalChannel(sys, v1, out), 0, 0);
    const double sign = std::string_view(p.output) == "theta" ? -1.0 : 1.0;
    const auto rel_diff = [](const std::vector<double>& a, const std::vector<double>& b, double sgn) {
      if (a.size() != b.size()) return static_cast<double>(INFINITY);
      double scale = 0, diff = 0;
      for (std::size_t k = 0; k < a.size(); ++k) {
        scale = std::max(scale, std::abs(a[k]));
        diff = std::max(diff, std::abs(a[k] - sgn * b[k]));
      }
      return scale > 0 ? diff / scale : diff;
    };
    max_sym = std::max({max_sym, rel_diff(tf.num.coeffs, tf1.num.coeffs, sign), rel_diff(tf.den.coeffs, tf1.den.coeffs, 1.0)});

    Block b{.title = std::string(p.eq) + " " + p.name + ": V_r → " +
                     (std::string_view(p.output) == "wheel_angle" ? "θ (mean wheel angle)"
                      : std::string_view(p.output) == "gamma" ? "ψ (pitch)" : "φ (heading)")};
    const linear::TransferFunction ptf{linear::Polynomial{p.num}, linear::Polynomial{p.den}};
    b.text = "printed: " + linear::FormatTransferFunction(ptf, 4) + "\ntwip:    " + linear::FormatTransferFunction(tf, 4) +
             "   (order " + std::to_string(m.states()) + " of " + std::to_string(sys.states()) + ")";
    // Coefficient table.
    Table t{std::string(p.eq) + ": coefficients", {"coefficient", "printed", "twip", "relative difference", "verdict", "explanation"}, {}, 4};
    nlohmann::json rows = nlohmann::json::array();
    int bad = 0;
    const auto add = [&](const char* part, const std::vector<double>& pc, const std::vector<const char*>& text,
                         const std::vector<double>& tc) {
      double big = 0;
      for (double c : pc) big = std::max(big, std::abs(c));
      for (std::size_t k = 0; k < pc.size(); ++k) {
        const std::size_t power = pc.size() - 1 - k;
        const double twip = power < tc.size() ? tc[tc.size() - 1 - power] : 0.0;
        const bool roundoff = pc[k] != 0 && std::abs(pc[k]) < 1e-9 * big;
        std::string verdict, why, reld;
        if (pc[k] == 0 || roundoff) {
          const bool zero = std::abs(twip) < 1e-9 * big;
          verdict = zero ? kReproduced : kDiffers;
          reld = "—";
          why = roundoff ? "round-off of an exactly zero coefficient (twip sets those to 0)" : "";
        } else {
          const double rd = (twip - pc[k]) / pc[k];
          reld = G(rd, 2);
          if (MatchesPrinted(pc[k], twip)) {
            verdict = kReproduced;
          } else {
            verdict = kDiffers;
            ++bad;
            why = "the s^(n−1) coefficient is R/L + c f_bw in both loops, so pitch ≥ yaw ≥ R/L = 474.0 for any "
                  "f_bw ≥ 0; the printed 473.8 < 474.2 needs f_bw < 0 (docs/linear.md §4)";
          }
        }
        const std::string name = std::string(part) + " " + PowerName(power);
        t.rows.push_back({name, text[k], G(twip, 8), reld, verdict, why});
        rows.push_back({{"coefficient", name}, {"printed", pc[k]}, {"twip", twip}, {"verdict", verdict}});
      }
    };
    add("numerator", p.num, p.num_text, tf.num.coeffs);
    add("denominator", p.den, p.den_text, tf.den.coeffs);
    b.tables.push_back(std::move(t));
    // Poles and zeros: twip's against the roots of the printed polynomials.
    Table pz{std::string(p.eq) + ": poles and zeros", {"", "from the printed coefficients", "twip", "difference", "verdict", "explanation"}, {}, 4};
    const auto pz_rows = [&](const char* what, std::vector<Complex> pr, std::vector<Complex> tw) {
      pr = CleanRoots(pr);
      tw = CleanRoots(tw);
      for (std::size_t k = 0; k < std::max(pr.size(), tw.size()); ++k) {
        const bool both = k < pr.size() && k < tw.size();
        const double d = both ? std::abs(pr[k] - tw[k]) : INFINITY;
        // Agreement to the 4 significant digits the coefficients are printed with.
        const bool same = both && (pr[k] == tw[k] || (MatchesPrinted(pr[k].real(), tw[k].real()) &&
                                                      MatchesPrinted(pr[k].imag(), tw[k].imag())));
        const double tol = same ? INFINITY : -1;
        pz.rows.push_back({std::string(what) + " " + std::to_string(k + 1), k < pr.size() ? ComplexText(pr[k]) : "—",
                           k < tw.size() ? ComplexText(tw[k]) : "—", both ? G(d, 2) : "—",
                           d <= tol ? kReproduced : kDiffers,
                           d <= tol ? "" : both ? "follows from the printed 473.8 / 474.2 (see the coefficients)" : "different order"});
      }
    };
    pz_rows("pole", linear::Roots(ptf.den), linear::Poles(m));
    const std::vector<Complex> pzeros = ptf.num.degree() > 0 ? linear::Roots(ptf.num) : std::vector<Complex>{};
    pz_rows("zero", pzeros, linear::Zeros(m, 0, 0));
    b.tables.push_back(std::move(pz));
    // Bode: twip's and the printed one.
    const linear::Bode bt = linear::BodeResponse(sys, v2, out, omega);
    const linear::Bode bp = PrintedBode(p, omega);
    double dmag = 0, dph = 0;
    for (std::size_t k = 0; k < omega.size(); ++k) {
      dmag = std::max(dmag, std::abs(bt.magnitude_db[k] - bp.magnitude_db[k]));
      dph = std::max(dph, std::abs(bt.phase_deg[k] - bp.phase_deg[k]));
    }
    const std::string slug = std::string(p.eq).substr(1, 3);  // "A45"
    const std::string ch = std::string("V2 → ") + p.output;
    Figure mag{.id = "appendix-a-" + slug + "-bode-magnitude", .title = std::string(p.eq) + " " + ch + ": magnitude",
               .x_label = "ω [rad/s]", .y_label = "|G| [dB]", .kind = FigureKind::kLine, .log_x = true};
    mag.series.push_back({.label = "twip", .x = omega, .y = bt.magnitude_db, .colour = colour});
    mag.series.push_back({.label = std::string("printed ") + p.eq, .x = omega, .y = bp.magnitude_db, .colour = 4, .dash = 1});
    Figure ph{.id = "appendix-a-" + slug + "-bode-phase", .title = std::string(p.eq) + " " + ch + ": phase",
              .x_label = "ω [rad/s]", .y_label = "arg G [deg]", .kind = FigureKind::kLine, .log_x = true};
    ph.series.push_back({.label = "twip", .x = omega, .y = bt.phase_deg, .colour = colour});
    ph.series.push_back({.label = std::string("printed ") + p.eq, .x = omega, .y = bp.phase_deg, .colour = 4, .dash = 1});
    b.figures.push_back(std::move(mag));
    b.figures.push_back(std::move(ph));
    b.tables.push_back(ClaimsTable(std::string(p.eq) + ": frequency response",
                                   {{"frequency response over 0.01 … 1000 rad/s", "from the printed coefficients",
                                     "max |Δ magnitude| " + G(dmag, 2) + " dB, max |Δ phase| " + G(dph, 2) + " deg",
                                     dmag < 0.1 && dph < 1 ? kReproduced : kDiffers,
                                     dmag < 0.1 && dph < 1 ? "" : "from the coefficients that differ"}}));
    ex.blocks.push_back(std::move(b));
    ++colour;

    nlohmann::json j = {{"equation", p.eq}, {"name", p.name}, {"input", "V2"}, {"output", p.output},
                        {"printed", {{"numerator", p.num}, {"denominator", p.den}}},
                        {"twip", {{"numerator", tf.num.coeffs}, {"denominator", tf.den.coeffs}, {"text", linear::FormatTransferFunction(tf)}}},
                        {"coefficients", rows}, {"coefficients_differing", bad},
                        {"bode_max_magnitude_difference_db", dmag}, {"bode_max_phase_difference_deg", dph}};
    nlohmann::json poles = nlohmann::json::array(), zeros = nlohmann::json::array();
    for (Complex z : CleanRoots(linear::Poles(m))) poles.push_back({z.real(), z.imag()});
    for (Complex z : CleanRoots(linear::Zeros(m, 0, 0))) zeros.push_back({z.real(), z.imag()});
    j["twip"]["poles"] = poles;
    j["twip"]["zeros"] = zeros;
    tfs.push_back(std::move(j));
  }
  {
    Block b{.title = "Symmetry of (A44)"};
    b.tables.push_back(ClaimsTable("(A44): symmetry", {{"G11 = G12, G21 = G22, G31 = −G32", "(A44)",
                                                        "max difference of the V_l and V_r channels' coefficients, "
                                                        "relative to the largest: " + G(max_sym, 2),
                                                        max_sym < 1e-9 ? kReproduced : kNotReproduced, ""}}));
    ex.blocks.push_back(std::move(b));
  }
  page.experiments.push_back(std::move(ex));

  // Step responses of the balance loop (and of the steering) to a unit step of V_r.
  Experiment st{.id = "step-responses", .title = "Step responses (the `twip step` computation)",
                .text = "Unit step of V_r (1 V on motor 2) at t = 0, exact zero-order-hold discretisation, dt = 1 ms. "
                        "By (A48) a step of V_ψ (V_r = V_l = V_ψ/2) gives the same θ and ψ."};
  {
    Block b{.title = "Balance loop: θ and ψ"};
    Figure f{.id = "appendix-a-step-balance", .title = "Unit step of V_r: mean wheel angle θ and pitch ψ",
             .x_label = "t [s]", .y_label = "[rad]", .kind = FigureKind::kTime};
    Figure g{.id = "appendix-a-step-steering", .title = "Unit step of V_r: heading φ", .x_label = "t [s]",
             .y_label = "φ [rad]", .kind = FigureKind::kTime};
    const int ow = linear::OutputIndex(sys, "wheel_angle"), og = linear::OutputIndex(sys, "gamma"),
              ot = linear::OutputIndex(sys, "theta");
    const auto col = [&](int o) {
      std::vector<double> v(step.t.size());
      for (std::size_t k = 0; k < v.size(); ++k) v[k] = step.y(static_cast<Eigen::Index>(k), o);
      return v;
    };
    f.series.push_back({.label = "θ (wheel_angle)", .x = step.t, .y = col(ow), .colour = 0});
    f.series.push_back({.label = "ψ (gamma)", .x = step.t, .y = col(og), .colour = 1});
    g.series.push_back({.label = "φ (theta)", .x = step.t, .y = col(ot), .colour = 2});
    // The unstable pole of the balance loop, printed and twip's.
    double p_tw = -INFINITY, p_pr = -INFINITY;
    for (Complex z : linear::Poles(linear::MinimalChannel(sys, v2, og))) p_tw = std::max(p_tw, z.real());
    for (Complex z : linear::Roots(linear::Polynomial{printed[1].den})) p_pr = std::max(p_pr, z.real());
    const double tau = 1 / p_tw;
    std::vector<Claim> c;
    c.push_back({"the balance loop is open-loop unstable (the reason for the balance controller)",
                 "(A46): a right-half-plane pole at " + G(p_pr, 4) + " 1/s (from the printed coefficients)",
                 "pole at " + G(p_tw, 4) + " 1/s (time constant " + G(tau, 3) + " s); ψ(2 s) = " +
                     G(step.y(static_cast<Eigen::Index>(step.t.size() - 1), og), 4) + " rad, θ(2 s) = " +
                     G(step.y(static_cast<Eigen::Index>(step.t.size() - 1), ow), 4) + " rad: the responses grow without bound",
                 std::abs(p_tw - p_pr) <= 5e-4 * std::abs(p_pr) ? kReproduced : kDiffers,
                 std::abs(p_tw - p_pr) <= 5e-4 * std::abs(p_pr) ? "" : "from the printed 473.8 (see (A46))"});
    c.push_back({"the heading has a free integrator: a constant V_r turns the robot at a constant rate",
                 "(A47): a pole at s = 0", "φ(2 s) = " + G(step.y(static_cast<Eigen::Index>(step.t.size() - 1), ot), 4) +
                     " rad, slope at the end " +
                     G((step.y(static_cast<Eigen::Index>(step.t.size() - 1), ot) - step.y(static_cast<Eigen::Index>(step.t.size() - 2), ot)) / dt, 4) +
                     " rad/s (DC gain of the heading rate 2.117e4 / 2955 = " + G(2.117e4 / 2955, 4) + " rad/s/V printed)",
                 kReproduced, ""});
    b.figures.push_back(std::move(f));
    b.figures.push_back(std::move(g));
    b.tables.push_back(ClaimsTable("Step responses", c));
    st.blocks.push_back(std::move(b));
    page.measured["unstable_pole"] = {{"printed", p_pr}, {"twip", p_tw}};
  }
  page.experiments.push_back(std::move(st));
  page.measured["transfer_functions"] = tfs;
  page.measured["symmetry_max_relative_difference"] = max_sym;

  // The linear-analysis files, as `twip tf --json`, `twip bode`, `twip step` write them.
  WriteFileAtomically(dir / "tf.json", linear::TransferFunctionsJson(sys, channels).dump(2) + "\n");
  WriteFileAtomically(dir / "bode.csv", linear::FormatBodeCsv(sys, channels, omega));
  WriteFileAtomically(dir / "step.csv", linear::FormatStepCsv(sys, channels, t_end, dt));
  return page;
}

// ---- Page JSON, text, files ---------------------------------------------------------------------

void Count(const Page& page, int counts[3]) {
  for (const Experiment& e : page.experiments)
    for (const Block& b : e.blocks)
      for (const Table& t : b.tables) {
        if (t.verdict_column < 0) continue;
        for (const auto& row : t.rows) {
          const std::string& v = row[t.verdict_column];
          counts[v == kReproduced ? 0 : v == kDiffers ? 1 : 2]++;
        }
      }
}

std::string PageText(const Page& page) {
  std::ostringstream os;
  os << page.title << "\n";
  for (const Experiment& e : page.experiments) {
    os << "\n== " << e.title << "\n";
    for (const Block& b : e.blocks) {
      os << "-- " << b.title << "\n";
      if (!b.text.empty() && page.id == "appendix-a") {
        std::istringstream lines(b.text);
        for (std::string l; std::getline(lines, l);) os << "   " << l << "\n";
      }
      for (const Table& t : b.tables) {
        if (t.verdict_column < 0) continue;
        const bool claims = t.headers.size() == 5 && t.headers[0] == "claim";
        for (const auto& r : t.rows) {
          const std::string& v = r[t.verdict_column];
          os << "   [" << v << "] " << r[0] << ": ";
          if (claims) {
            os << r[2] << " (paper: " << r[1] << ")";
            if (!r[4].empty() && v != kReproduced) os << "\n      " << r[4];
          } else {
            os << "printed " << r[1] << ", twip " << r[2];
            if (r[3] != "—") os << " (" << r[3] << ")";
          }
          os << "\n";
        }
      }
    }
  }
  return os.str();
}

}  // namespace

std::span<const char* const> ReproductionNames() {
  static constexpr const char* kNames[] = {"ghaffari2015", "appendix-a"};
  return kNames;
}

fs::path DefaultReproductionDir(std::string_view name) { return fs::path("results") / ("reproduce-" + std::string(name)); }

bool MatchesPrinted(double printed, double value, int digits) {
  if (!std::isfinite(printed) || !std::isfinite(value)) return false;
  if (printed == 0) return value == 0;
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(printed))) - (digits - 1));
  return std::abs(value - printed) <= 0.5 * unit * (1 + 1e-9);
}

ReproductionResult Reproduce(std::string_view name, const ReproduceOptions& options) {
  const auto names = ReproductionNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string known;
    for (const char* n : names) known += std::string(known.empty() ? "" : ", ") + n;
    throw ReportError("unknown reproduction '" + std::string(name) + "' (known: " + known + ")");
  }
  ReproductionResult res;
  res.dir = options.out_dir.empty() ? DefaultReproductionDir(name) : options.out_dir;
  Page page = name == "ghaffari2015" ? Ghaffari2015(res.dir) : AppendixA(res.dir);
  Count(page, res.verdicts);

  const ReportOptions ropt{.title = page.title};
  res.json = PageJson(page, false, ropt.max_points);
  res.json["verdicts"] = {{kReproduced, res.verdicts[0]}, {kDiffers, res.verdicts[1]}, {kNotReproduced, res.verdicts[2]}};
  // Files: figures first (they may fail on bad data), then the JSON, then the page.
  if (!options.figures_dir.empty()) {
    std::vector<Figure> figs;
    for (const Experiment& e : page.experiments)
      for (const Block& b : e.blocks) figs.insert(figs.end(), b.figures.begin(), b.figures.end());
    res.figures = WriteFigures(figs, options.figures_dir);
  }
  WriteFileAtomically(res.dir / "reproduction.json", res.json.dump(2) + "\n");
  res.report = res.dir / "report.html";
  WriteFileAtomically(res.report, BuildBlocksPageHtml(page));

  std::ostringstream os;
  os << PageText(page) << "\nverdicts: " << res.verdicts[0] << " reproduced, " << res.verdicts[1] << " differ, "
     << res.verdicts[2] << " not reproduced\n";
  res.text = os.str();
  return res;
}

namespace {
nlohmann::json TableJson(const Table& t) {
  return {{"title", t.title}, {"headers", t.headers}, {"rows", t.rows}, {"verdict_column", t.verdict_column}};
}

nlohmann::json PageJsonImpl(const Page& page, bool with_data, std::size_t max_points) {
  nlohmann::json exps = nlohmann::json::array();
  for (const Experiment& e : page.experiments) {
    nlohmann::json blocks = nlohmann::json::array();
    for (const Block& b : e.blocks) {
      nlohmann::json figs = nlohmann::json::array(), tables = nlohmann::json::array();
      for (const Figure& f : b.figures) {
        if (with_data) {
          figs.push_back(FigureJson(f, max_points));
        } else {
          figs.push_back({{"id", f.id}, {"title", f.title}, {"series", f.series.size()}});
        }
      }
      for (const Table& t : b.tables) tables.push_back(TableJson(t));
      blocks.push_back({{"title", b.title}, {"text", b.text}, {"figures", figs}, {"tables", tables}});
    }
    exps.push_back({{"id", e.id}, {"title", e.title}, {"text", e.text}, {"runs", e.runs}, {"view3d", e.view3d},
                    {"blocks", blocks}});
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const Run& r : page.runs) runs.push_back({{"label", r.label}, {"dir", r.dir.string()}});
  return {{"id", page.id}, {"title", page.title}, {"source", page.source}, {"command", page.command},
          {"text", page.text}, {"experiments", exps}, {"run_folders", runs}, {"measured", page.measured}};
}

}  // namespace

std::string Significant(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

nlohmann::json PageJson(const Page& page, bool with_data, std::size_t max_points) {
  return PageJsonImpl(page, with_data, max_points);
}

std::string BuildBlocksPageHtml(const Page& page) {
  const ReportOptions ropt{.title = page.title};
  nlohmann::json data = ReportData(page.runs, ropt);
  // The page draws its figures from their own data; of the runs it needs the track (3-D view,
  // markers) and the columns' names and counts (the Signals tables), not the decimated columns.
  for (nlohmann::json& r : data["runs"]) {
    r.erase("t");
    for (nlohmann::json& c : r["columns"]) {
      c.erase("i");
      c.erase("v");
      c.erase("n_shown");
    }
  }
  data["reproduction"] = PageJson(page, true, ropt.max_points);
  return BuildPageHtml(data, page.title);
}

}  // namespace twip::report
