// Ghaffari, Shariati, Shamekhi (2015): the open loop of Table 6 (Figs. 4-6, the energies of
// Section 2.4) and the sliding-mode closed loop of Section 3.4 (Figs. 7-10). Each figure of the
// paper is one block: the runs' figures, then its claims, judged by the tolerances of
// apps/reproduce/data/ghaffari2015.toml.
#include <algorithm>
#include <cmath>

#include "claims.hpp"
#include "papers.hpp"
#include "runs.hpp"
#include "twip/analysis/compare.hpp"
#include "twip/analysis/path.hpp"
#include "twip/io/output.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

// Designated initializers leave the other members at their defaults, on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace twip::reproduce {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTable6File = "examples/ghaffari2015_table6.toml";
constexpr const char* kSmcFile = "examples/ghaffari2015_smc.toml";
constexpr const char* kDataFile = "apps/reproduce/data/ghaffari2015.toml";
// The closed loops are judged over their last seconds, where they have reached their circle [s].
constexpr double kFinalWindow = 10.0;
// The runs' places in Page::runs: the open loop's MM and CM, the MM- and the CM-based SMC.
constexpr int kOpen[] = {0, 1};
constexpr int kClosed[] = {2, 3};

// ---- Measures -----------------------------------------------------------------------------

std::pair<double, double> MinMax(const std::vector<double>& v) {
  if (v.empty()) return {NAN, NAN};
  const auto [a, b] = std::minmax_element(v.begin(), v.end());
  return {*a, *b};
}

std::pair<double, double> StateRange(const sim::SimulationResult& r, int state_index) {
  std::vector<double> v;
  for (const sim::Sample& s : r.samples) v.push_back(s.x[state_index]);
  return MinMax(v);
}

// The samples of the last `window` seconds of a run.
std::vector<const sim::Sample*> FinalSamples(const sim::SimulationResult& r, double window) {
  std::vector<const sim::Sample*> v;
  if (r.samples.empty()) return v;
  for (const sim::Sample& s : r.samples)
    if (s.t >= r.samples.back().t - window - 1e-9) v.push_back(&s);
  return v;
}

// Circle through the path over the last `window` seconds of a run.
analysis::CircleFit FinalCircle(const sim::SimulationResult& r, double window) {
  std::vector<double> x, y;
  for (const sim::Sample* s : FinalSamples(r, window)) {
    x.push_back(s->x.x());
    y.push_back(s->x.y());
  }
  if (x.size() < 3) return {.radius = NAN};
  return analysis::FitCircle(x, y);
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
  return {{"rms", m->rms},
          {"peak", m->peak},
          {"final", m->final},
          {"settling_time", num(m->settling_time)},
          {"overshoot_percent", m->overshoot},
          {"unit", m->unit}};
}

std::string MetricText(const sim::TrackingMetric* m) {
  if (!m) return "n/a";
  return "RMS " + G(m->rms, 3) + ", peak " + G(m->peak, 3) + ", final " + G(m->final, 2) + " " +
         m->unit + "; settled at " +
         (std::isfinite(m->settling_time) ? G(m->settling_time, 3) + " s"
                                          : "never (still outside its band)");
}

scenario::Scenario Example(std::string_view text, const char* file,
                           std::vector<std::string> sets = {}) {
  return scenario::Parse(text, file, sets);
}

// ---- Open loop: Table 6 ---------------------------------------------------------------------

struct OpenLoop {
  scenario::Scenario mm, eq;         // Table 6 as printed; with the wheel inertia of equations (14)
  sim::SimulationResult rm, rc, re;  // the MM, the CM, the MM with eq
  analysis::RunComparison cmp;       // MM (path_a) against CM (path_b)
  EnergyT<double> e5, e14;           // initial energies with Table 5's and eq's wheel inertia
};

OpenLoop RunOpenLoop(Page& page, const fs::path& dir) {
  OpenLoop o;
  o.mm = Example(embedded::kGhaffari2015Table6, kTable6File);
  scenario::Scenario cm = o.mm;
  cm.run.plant.variant = Variant::kConventional;
  o.eq = Example(embedded::kGhaffari2015Table6, kTable6File, {"robot.preset=ghaffari2015-eq14"});
  o.rm = scenario::Simulate(o.mm);
  o.rc = scenario::Simulate(cm);
  o.re = scenario::Simulate(o.eq);
  o.cmp = analysis::CompareRuns(o.rm, o.rc);
  o.e5 = o.rm.samples.front().energy;
  o.e14 = o.re.samples.front().energy;
  AddRun(page, dir / "table6" / "modified", o.mm, o.rm, "MM (modified model)");
  AddRun(page, dir / "table6" / "conventional", cm, o.rc, "CM (conventional model)");
  io::WriteRun(dir / "table6" / "modified-eq14", o.eq, o.re);  // for the energies only
  io::WriteFileAtomically(dir / "table6" / "comparison.json",
                          io::ComparisonJson(o.cmp).dump(2) + "\n");
  return o;
}

nlohmann::json OpenLoopJson(const OpenLoop& o, const PaperData& d) {
  const auto run = [](const sim::SimulationResult& r, const analysis::CircleFit& c) {
    const auto [td0, td1] = StateRange(r, kThetaDot);
    return nlohmann::json{{"circle", io::CircleFitJson(c)},
                          {"max_relative_energy_drift", r.max_energy_drift},
                          {"theta_dot_min", td0},
                          {"theta_dot_max", td1},
                          {"final_x", r.samples.back().x.x()},
                          {"final_y", r.samples.back().x.y()}};
  };
  nlohmann::json cm = run(o.rc, o.cmp.path_b);
  std::vector<double> e;
  for (const sim::Sample& s : o.rc.samples) e.push_back(s.energy.total());
  std::tie(cm["energy_min"], cm["energy_max"]) = MinMax(e);
  const auto energies = [](const EnergyT<double>& en, double I1w) {
    return nlohmann::json{
        {"kinetic", en.kinetic}, {"potential", en.potential}, {"total", en.total()}, {"I1w", I1w}};
  };
  nlohmann::json eq14 = energies(o.e14, o.eq.run.plant.robot.I1w);
  eq14["max_relative_energy_drift"] = o.re.max_energy_drift;
  return {{"open_loop",
           {{"modified", run(o.rm, o.cmp.path_a)},
            {"conventional", cm},
            {"comparison", io::ComparisonJson(o.cmp)}}},
          {"energies",
           {{"paper",
             {{"kinetic", d.Number("energies.kinetic")},
              {"potential", d.Number("energies.potential")},
              {"total", d.Number("energies.total")}}},
            {"table5", energies(o.e5, o.mm.run.plant.robot.I1w)},
            {"eq14", eq14}}}};
}

Block Fig4(const Page& page, const PaperData& d, const analysis::RunComparison& cmp) {
  Block b{.title = "Fig. 4: paths in the horizontal plane"};
  b.figures.push_back(RunFigure(page, "ghaffari2015-fig4-path",
                                "Fig. 4: path on the floor (y vs x)", FigureKind::kXY, "x", "y",
                                "x [m]", "y [m]", kOpen, true));
  const analysis::CircleFit &mm = cmp.path_a, &cm = cmp.path_b;
  std::vector<Claim> c;
  const double apart = d.Tolerance("paths_differ", "min_distance");
  const bool differ = cmp.max_distance > apart * cm.radius;
  c.push_back(d.Judged(
      "paths_differ",
      "largest distance between the robots " + G(cmp.max_distance) +
          " m (t = " + G(cmp.t_max_distance) + " s), RMS " + G(cmp.rms_distance) + " m, final " +
          G(cmp.final_distance) + " m",
      Verdict(differ),
      differ ? ""
             : "the paths stay within " + Pct(apart) + " of the CM circle's radius of each other"));
  const double rel_cm = cm.max_residual / cm.radius;
  const double off_cm = d.Tolerance("cm_circle", "max_off_circle");
  c.push_back(d.Judged(
      "cm_circle",
      "circle fit radius " + G(cm.radius) + " m, centre (" + G(cm.cx, 3) + ", " + G(cm.cy, 3) +
          ") m; max distance from it " + G(cm.max_residual, 3) + " m (" + Pct(rel_cm) +
          " of R), RMS " + G(cm.rms_residual, 3) + " m",
      Verdict(rel_cm < off_cm),
      rel_cm < off_cm
          ? "not exactly a circle: the chassis swings, so the speed and the yaw rate "
            "oscillate a little about their means"
          : "the CM path is more than " + Pct(off_cm) + " of its radius off the best circle"));
  const double rel_mm = mm.rms_residual / mm.radius;
  const double off_mm = d.Tolerance("mm_not_circle", "min_off_circle");
  c.push_back(d.Judged(
      "mm_not_circle",
      "best circle radius " + G(mm.radius) + " m, RMS distance from it " + G(mm.rms_residual, 3) +
          " m (" + Pct(rel_mm) + " of R), max " + G(mm.max_residual, 3) + " m",
      Verdict(rel_mm > off_mm),
      rel_mm > off_mm ? "a rounded polygon per revolution that precesses and fills an annulus "
                        "(docs/model.md §6)"
                      : "the MM path is within " + Pct(off_mm) + " of a circle"));
  b.tables.push_back(ClaimsTable("Fig. 4: claims", c));
  return b;
}

Block Fig5(const Page& page, const PaperData& d, const OpenLoop& o) {
  Block b{.title = "Fig. 5: time responses and phase portraits"};
  // Fig. 5a-k: each coordinate against time, then its phase portrait.
  static constexpr struct {
    const char *id, *title, *x, *y, *x_label, *y_label;
  } kFigures[] = {
      {"fig5a-x", "Fig. 5a: x vs time", "t", "x", "t [s]", "x [m]"},
      {"fig5b-phase-x", "Fig. 5b: phase portrait x – ẋ", "x", "x_dot", "x [m]", "ẋ [m/s]"},
      {"fig5c-y", "Fig. 5c: y vs time", "t", "y", "t [s]", "y [m]"},
      {"fig5d-phase-y", "Fig. 5d: phase portrait y – ẏ", "y", "y_dot", "y [m]", "ẏ [m/s]"},
      {"fig5e-theta", "Fig. 5e: heading θ vs time", "t", "theta", "t [s]", "θ [rad]"},
      {"fig5f-phase-theta", "Fig. 5f: phase portrait θ – θ̇", "theta", "theta_dot", "θ [rad]",
       "θ̇ [rad/s]"},
      {"fig5g-gamma", "Fig. 5g: pitch γ vs time", "t", "gamma", "t [s]", "γ [rad]"},
      {"fig5hk-phase-gamma", "Fig. 5h, k: phase portrait γ – γ̇", "gamma", "gamma_dot", "γ [rad]",
       "γ̇ [rad/s]"},
  };
  for (const auto& f : kFigures) {
    const FigureKind kind = std::string_view(f.x) == "t" ? FigureKind::kTime : FigureKind::kXY;
    b.figures.push_back(RunFigure(page, std::string("ghaffari2015-") + f.id, f.title, kind, f.x,
                                  f.y, f.x_label, f.y_label, kOpen));
  }
  const auto [tdm0, tdm1] = StateRange(o.rm, kThetaDot);
  const auto [tdc0, tdc1] = StateRange(o.rc, kThetaDot);
  const auto [gm0, gm1] = StateRange(o.rm, kGamma);
  const auto [gc0, gc1] = StateRange(o.rc, kGamma);
  const bool differ = std::abs(o.cmp.final_heading_difference) >
                          d.Tolerance("responses_differ", "min_heading_difference") &&
                      std::abs((tdm1 - tdm0) - (tdc1 - tdc0)) >
                          d.Tolerance("responses_differ", "min_rate_range_difference");
  std::vector<Claim> c;
  c.push_back(d.Judged("responses_differ",
                       "θ̇ ranges over " + G(tdm0, 3) + " … " + G(tdm1, 3) + " rad/s (MM) and " +
                           G(tdc0, 3) + " … " + G(tdc1, 3) +
                           " rad/s (CM); heading difference at 100 s " +
                           G(o.cmp.final_heading_difference) + " rad; max |γ_MM − γ_CM| " +
                           G(o.cmp.max_pitch_difference, 3) + " rad",
                       Verdict(differ)));
  c.push_back(d.Judged("chassis_swings",
                       "γ spans " + G(gm0, 3) + " … " + G(gm1, 3) + " rad (MM), " + G(gc0, 3) +
                           " … " + G(gc1, 3) + " rad (CM)",
                       kReproduced,
                       "the pendulum hangs below the axle (h + h' < r_w) and swings through the "
                       "bottom; along the MM run a wheel would lift off (docs/model.md §6)"));
  b.tables.push_back(ClaimsTable("Fig. 5: claims", c));
  return b;
}

Block Fig6(const Page& page, const PaperData& d, const OpenLoop& o) {
  Block b{.title = "Fig. 6: total energy"};
  b.figures.push_back(TimeFigure(page, "ghaffari2015-fig6-energy",
                                 "Fig. 6: total energy E_kin + E_pot", "E_total", "E_total [J]",
                                 kOpen));
  const double printed = d.Number("energies.total");
  const double max_drift = d.Tolerance("mm_energy_constant", "max_drift");
  const bool constant = o.rm.max_energy_drift < max_drift;
  std::vector<Claim> c;
  c.push_back(d.Judged("mm_energy_constant",
                       "max relative change over 100 s " + G(o.rm.max_energy_drift, 2) + " (at " +
                           G(o.e5.total(), 5) + " J)",
                       Verdict(constant),
                       constant ? "the level is " + G(o.e5.total(), 4) + " J, not " + G(printed) +
                                      " J: see Section 2.4 below"
                                : "the integration error exceeds " + G(max_drift, 2)));
  c.back().paper += " (constant at " + G(printed) + " J)";
  std::vector<double> e;
  for (const sim::Sample& s : o.rc.samples) e.push_back(s.energy.total());
  const auto [e0, e1] = MinMax(e);
  c.push_back(
      d.Judged("cm_energy_varies",
               "max relative change " + G(o.rc.max_energy_drift, 2) + " (" + G(e0, 4) + " … " +
                   G(e1, 4) + " J)",
               Verdict(o.rc.max_energy_drift > d.Tolerance("cm_energy_varies", "min_drift")),
               "exactly the work of the dropped term: dE/dt = m_ch h sin γ θ̇² u "
               "(docs/model.md §4.2)"));
  b.tables.push_back(ClaimsTable("Fig. 6: claims", c));
  return b;
}

Block Energies(const PaperData& d, const OpenLoop& o) {
  Block b{.title = "Section 2.4: initial energies",
          .text =
              "E = (11) + (12) at the Table 6 state, from the runs' summaries "
              "(table6/modified and, with the wheel spin inertia that the printed equations "
              "(14) assume, table6/modified-eq14)."};
  const double kin = d.Number("energies.kinetic"), pot = d.Number("energies.potential"),
               tot = d.Number("energies.total"), tol = d.Number("energies.tolerance");
  const auto rel = [](double v, double p) { return (v - p) / p; };
  const auto close = [&](double v, double p) { return std::abs(rel(v, p)) < tol; };
  const auto row = [&](const char* what, double v, double paper, const std::string& reading,
                       const char* verdict_else, const std::string& why) {
    const bool ok = close(v, paper);
    return Claim{std::string(what) + " (" + reading + ")", G(paper, 4) + " J",
                 G(v, 6) + " J (" + (rel(v, paper) >= 0 ? "+" : "") + Pct(rel(v, paper), 2) + ")",
                 Verdict(ok, verdict_else), ok ? "" : why};
  };
  const std::string t5 = "Table 5 as printed, I1w = " + G(o.mm.run.plant.robot.I1w, 3) + " kg m²";
  const std::string e14 =
      "I1w = m_w r_w²/2 = " + G(o.eq.run.plant.robot.I1w, 4) + " kg m², preset ghaffari2015-eq14";
  std::vector<Claim> c;
  c.push_back(row("initial kinetic energy", o.e5.kinetic, kin, t5,
                  close(o.e14.kinetic, kin) ? kDiffers : kNotReproduced,
                  "the paper's " + G(kin) +
                      " J needs the wheel spin inertia m_w r_w²/2 that the "
                      "printed equations (14) assume, not Table 5's " +
                      G(o.mm.run.plant.robot.I1w, 3) + " (docs/model.md §4.1, §7)"));
  c.push_back(row("initial kinetic energy", o.e14.kinetic, kin, e14, kDiffers,
                  "close to the paper's value; I1w = 0.048 (the disc value to Table 5's three "
                  "decimals) gives 57.574 J"));
  c.push_back(row("initial potential energy", o.e5.potential, pot, "m_ch g h (1 + cos γ0), any I1w",
                  kNotReproduced,
                  G(pot) + " J is m_ch g × 0.2499 m (e.g. h = 0.25 m with g = 9.8); no single "
                           "change of one printed value gives it (docs/model.md §7)"));
  c.push_back(row("initial total energy", o.e5.total(), tot, t5, kNotReproduced,
                  "follows from the two rows above: the paper's " + G(tot) +
                      " J cannot be had from its own tables"));
  c.push_back(row("initial total energy", o.e14.total(), tot, e14, kNotReproduced,
                  "the kinetic part matches, the potential part does not"));
  b.tables.push_back(ClaimsTable("Section 2.4: energies", c));
  return b;
}

Experiment OpenLoopExperiment(const Page& page, const PaperData& d, const OpenLoop& o) {
  Experiment e{.id = "open-loop",
               .title = "Open loop: Table 6, MM and CM (Figs. 4-6)",
               .runs = {std::begin(kOpen), std::end(kOpen)},
               .view3d = true};
  e.text =
      "Table 5 as printed (preset ghaffari2015), x0 = y0 = θ0 = 0, γ0 = π/2, u0 = 4 m/s, "
      "θ̇0 = π/5 rad/s, γ̇0 = π/10 rad/s, no input, 100 s, DOPRI5 at rtol 1e-10 "
      "(examples/ghaffari2015_table6.toml); the CM is the same run without the term "
      "m_ch h θ̇ u sin γ.";
  e.blocks.push_back(Fig4(page, d, o.cmp));
  e.blocks.push_back(Fig5(page, d, o));
  e.blocks.push_back(Fig6(page, d, o));
  e.blocks.push_back(Energies(d, o));
  return e;
}

// ---- Closed loop: Section 3.4 ---------------------------------------------------------------

// One closed-loop run, measured.
struct LoopRun {
  sim::SimulationResult r;
  const sim::TrackingMetric *yaw = nullptr, *pitch = nullptr;
  bool fell = false;
  State final;                 // the state at the end
  analysis::CircleFit circle;  // through the path of the final window
  double u_spread = NAN;       // range of u over the final window [m/s]
};

LoopRun MeasureLoop(sim::SimulationResult r) {
  LoopRun m{.r = std::move(r)};
  m.yaw = Metric(m.r, "yaw_rate");
  m.pitch = Metric(m.r, "pitch");
  m.fell = m.r.closed_loop && m.r.closed_loop->fell;
  m.final = m.r.samples.empty() ? State{} : m.r.samples.back().x;
  m.circle = FinalCircle(m.r, kFinalWindow);
  if (!m.r.samples.empty()) {
    double lo = INFINITY, hi = -INFINITY;
    for (const sim::Sample* s : FinalSamples(m.r, kFinalWindow)) {
      lo = std::min(lo, s->x.u());
      hi = std::max(hi, s->x.u());
    }
    m.u_spread = hi - lo;
  }
  return m;
}

struct ClosedLoop {
  LoopRun mm, cm;        // the SMC built on the MM and the one built on the CM, on the MM plant
  double centres = NAN;  // distance of the final circles' centres [m]
};

ClosedLoop RunClosedLoop(Page& page, const fs::path& dir) {
  const scenario::Scenario smm = Example(embedded::kGhaffari2015Smc, kSmcFile);
  const scenario::Scenario scm =
      Example(embedded::kGhaffari2015Smc, kSmcFile, {"controller.model=conventional"});
  ClosedLoop c{.mm = MeasureLoop(scenario::Simulate(smm)),
               .cm = MeasureLoop(scenario::Simulate(scm))};
  c.centres = std::hypot(c.mm.circle.cx - c.cm.circle.cx, c.mm.circle.cy - c.cm.circle.cy);
  AddRun(page, dir / "smc" / "mm-based", smm, c.mm.r, "MM-based SMC on the MM");
  AddRun(page, dir / "smc" / "cm-based", scm, c.cm.r, "CM-based SMC on the MM");
  return c;
}

nlohmann::json ClosedLoopJson(const ClosedLoop& c) {
  const auto run = [](const LoopRun& m) {
    const sim::SimulationResult& r = m.r;
    return nlohmann::json{{"fell", r.closed_loop ? r.closed_loop->fell : true},
                          {"final_time", r.samples.empty() ? 0.0 : r.samples.back().t},
                          {"final_pitch", m.final.gamma()},
                          {"final_u", m.final.u()},
                          {"final_theta_dot", m.final.theta_dot()},
                          {"peak_pitch", r.closed_loop ? r.closed_loop->peak_pitch : NAN},
                          {"peak_torque", r.closed_loop ? r.closed_loop->peak_torque : NAN},
                          {"yaw_rate", MetricJson(m.yaw)},
                          {"pitch", MetricJson(m.pitch)},
                          {"final_circle", io::CircleFitJson(m.circle)}};
  };
  return {{"mm_based", run(c.mm)},
          {"cm_based", run(c.cm)},
          {"final_circle_window_s", kFinalWindow},
          {"centre_distance", c.centres}};
}

Block Fig7(const Page& page, const PaperData& d, const ClosedLoop& c) {
  Block b{.title = "Fig. 7: trajectory in the x-y plane",
          .text = "Dashed: the circle fitted to the last " + G(kFinalWindow) + " s of each path."};
  Figure f = RunFigure(page, "ghaffari2015-fig7-path", "Fig. 7: path on the floor (y vs x)",
                       FigureKind::kXY, "x", "y", "x [m]", "y [m]", kClosed, true);
  f.series.push_back(CircleSeries(c.mm.circle, "final circle, MM-based", 0));
  f.series.push_back(CircleSeries(c.cm.circle, "final circle, CM-based", 1));
  b.figures.push_back(std::move(f));
  const auto circle_text = [](const analysis::CircleFit& f) {
    return "radius " + G(f.radius) + " m, centre (" + G(f.cx, 3) + ", " + G(f.cy, 3) +
           ") m, max off-circle " + G(f.max_residual, 2) + " m";
  };
  const double off = d.Tolerance("mm_circle", "max_off_circle");
  const auto on_circle = [&](const LoopRun& m) {
    return !m.fell && std::isfinite(m.circle.radius) &&
           m.circle.max_residual < off * m.circle.radius;
  };
  const analysis::CircleFit &fm = c.mm.circle, &fc = c.cm.circle;
  const double same = d.Tolerance("cm_path", "same_circle");
  const bool same_path = on_circle(c.cm) && on_circle(c.mm) && c.centres < same * fm.radius &&
                         std::abs(fc.radius - fm.radius) < same * fm.radius;
  const std::string last = "last " + G(kFinalWindow) + " s";
  std::vector<Claim> v;
  v.push_back(d.Judged("mm_circle", last + ": " + circle_text(fm), Verdict(on_circle(c.mm)),
                       on_circle(c.mm) ? "radius u/θ̇ = " + G(c.mm.final.u(), 3) + " m/s / " +
                                             G(c.mm.final.theta_dot(), 3) + " rad/s"
                                       : "the path over the " + last + " is not within " +
                                             Pct(off) + " of a circle"));
  v.push_back(d.Judged("cm_path",
                       last + ": " + circle_text(fc) + "; its centre is " + G(c.centres, 3) +
                           " m from the MM-based one's",
                       same_path ? kDiffers : kReproduced,
                       same_path ? "both controllers end on practically the same circle "
                                   "(centres " +
                                       G(c.centres, 2) + " m apart, radii " + G(fm.radius, 3) +
                                       " and " + G(fc.radius, 3) +
                                       " m): the omitted term −(Λθ/Xθ) θ̇ u is proportional to "
                                       "sin γ, and γ → 0"
                                 : ""));
  b.tables.push_back(ClaimsTable("Fig. 7: claims", v));
  return b;
}

Block Fig8(const Page& page, const PaperData& d, const ClosedLoop& c) {
  Block b{.title = "Fig. 8: steering angular velocity θ̇"};
  Figure f = TimeFigure(page, "ghaffari2015-fig8-theta-dot", "Fig. 8: θ̇ vs time (θ̇_d = 1 rad/s)",
                        "theta_dot", "θ̇ [rad/s]", kClosed);
  const Run& ref = page.runs[kClosed[0]];
  if (ref.Find("theta_dot_ref"))
    f.series.push_back({.label = "θ̇_d",
                        .x = Col(ref, "t").values,
                        .y = Col(ref, "theta_dot_ref").values,
                        .colour = 5,
                        .dash = 2});
  b.figures.push_back(std::move(f));
  const double final_error = d.Tolerance("mm_tracks_yaw", "max_final_error");
  const auto tracks = [&](const LoopRun& m) {
    return m.yaw && !m.fell && std::abs(m.yaw->final) < final_error &&
           std::isfinite(m.yaw->settling_time);
  };
  const sim::TrackingMetric *ym = c.mm.yaw, *yc = c.cm.yaw;
  std::string why;
  if (tracks(c.cm) && ym && yc) {
    why = "both controllers track; the CM-based one has a " +
          std::string(yc->rms >= ym->rms ? "larger" : "smaller") + " transient error (" +
          G(yc->rms, 3) + " vs " + G(ym->rms, 3) + " rad/s RMS; settled at " +
          G(yc->settling_time, 3) + " vs " + G(ym->settling_time, 3) +
          " s) but converges, because the omitted term −(Λθ/Xθ) θ̇ u is proportional to sin γ "
          "and γ → 0";
  }
  std::vector<Claim> v;
  v.push_back(d.Judged("mm_tracks_yaw", "tracking error " + MetricText(ym), Verdict(tracks(c.mm)),
                       tracks(c.mm) ? ""
                                    : "the yaw-rate error does not settle within its band "
                                      "(2 % of its peak, at least 0.02 rad/s)"));
  v.push_back(d.Judged("cm_no_yaw", "tracking error " + MetricText(yc),
                       tracks(c.cm) ? kDiffers : kReproduced, why));
  b.tables.push_back(ClaimsTable("Fig. 8: claims", v));
  return b;
}

Block Fig9(const Page& page, const PaperData& d, const ClosedLoop& c) {
  Block b{.title = "Fig. 9: longitudinal velocity u"};
  b.figures.push_back(
      TimeFigure(page, "ghaffari2015-fig9-u", "Fig. 9: u vs time", "u", "u [m/s]", kClosed));
  const double spread = d.Tolerance("u_settles", "max_spread");
  const bool steady = c.mm.u_spread < spread && c.cm.u_spread < spread && !c.mm.fell && !c.cm.fell;
  const std::string last = "last " + G(kFinalWindow) + " s";
  std::vector<Claim> v;
  v.push_back(d.Judged(
      "u_settles",
      "final u " + G(c.mm.final.u(), 4) + " m/s (MM-based), " + G(c.cm.final.u(), 4) +
          " m/s (CM-based); spread over the " + last + " " + G(c.mm.u_spread, 2) + " and " +
          G(c.cm.u_spread, 2) + " m/s",
      Verdict(steady, kDiffers),
      steady ? "the controller regulates pitch and yaw rate, not the speed: u keeps what the "
               "pitch recovery left (docs/control.md)"
             : "u still varies by more than " + G(spread, 2) + " m/s over the " + last));
  b.tables.push_back(ClaimsTable("Fig. 9: measured", v));
  return b;
}

Block Fig10(const Page& page, const PaperData& d, const ClosedLoop& c) {
  Block b{.title = "Fig. 10: inclination angle γ"};
  b.figures.push_back(TimeFigure(page, "ghaffari2015-fig10-gamma", "Fig. 10: γ vs time (γ0 = π/4)",
                                 "gamma", "γ [rad]", kClosed));
  const auto pitch_claim = [&](const char* key, const LoopRun& m) {
    const bool ok = !m.fell && std::abs(m.final.gamma()) < d.Tolerance(key, "max_final_pitch");
    return d.Judged(key,
                    std::string(m.fell ? "fell" : "balanced (fell = false)") + "; final γ " +
                        G(m.final.gamma(), 2) + " rad; pitch error " + MetricText(m.pitch),
                    Verdict(ok), ok ? "" : "the pitch does not return to upright");
  };
  b.tables.push_back(ClaimsTable("Fig. 10: claims", {pitch_claim("mm_pitch_stable", c.mm),
                                                     pitch_claim("cm_pitch_stable", c.cm)}));
  return b;
}

Experiment ClosedLoopExperiment(const Page& page, const PaperData& d, const ClosedLoop& c) {
  Experiment e{.id = "closed-loop",
               .title = "Closed loop: Section 3.4 (Figs. 7-10)",
               .runs = {std::begin(kClosed), std::end(kClosed)},
               .view3d = true};
  e.text =
      "The sliding-mode controller of Section 3 built on the MM, and the same built on the "
      "CM (without −(Λθ/Xθ) θ̇ u), both on the MM plant, from γ0 = π/4 with θ̇_d = 1 rad/s, "
      "20 s, controller at 1 kHz on the true state (examples/ghaffari2015_smc.toml; the "
      "CM-based run is the same file with --set controller.model=conventional). Our gains, "
      "not the paper's (unreadable in our copy): docs/control.md.";
  e.blocks.push_back(Fig7(page, d, c));
  e.blocks.push_back(Fig8(page, d, c));
  e.blocks.push_back(Fig9(page, d, c));
  e.blocks.push_back(Fig10(page, d, c));
  return e;
}

}  // namespace

Page Ghaffari2015(const fs::path& dir) {
  const PaperData data(embedded::kGhaffari2015Data, kDataFile);
  Page page = data.NewPage("ghaffari2015");
  const OpenLoop open = RunOpenLoop(page, dir);
  const ClosedLoop closed = RunClosedLoop(page, dir);
  page.measured = OpenLoopJson(open, data);
  page.measured["closed_loop"] = ClosedLoopJson(closed);
  page.experiments.push_back(OpenLoopExperiment(page, data, open));
  page.experiments.push_back(ClosedLoopExperiment(page, data, closed));
  return page;
}

}  // namespace twip::reproduce
