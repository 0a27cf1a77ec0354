// Appendix A ("Modelling of the TWIP system"): the printed transfer functions (A45)-(A47) from
// the motor voltages beside twip's exact linearisation of the voltage-driven robot, coefficient
// by coefficient, root by root and as frequency responses; the symmetry (A44); the step
// responses. The printed coefficients and the tolerances come from
// apps/reproduce/data/appendix_a.toml.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "claims.hpp"
#include "papers.hpp"
#include "reproduce/reproduce.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/io/linear_output.hpp"
#include "twip/io/output.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/minimal.hpp"
#include "twip/linear/responses.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/linear/transfer_function.hpp"
#include "twip/model/params.hpp"

// Designated initializers leave the other members at their defaults, on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace twip::reproduce {
namespace {

namespace fs = std::filesystem;
using linear::Complex;

constexpr const char* kDataFile = "apps/reproduce/data/appendix_a.toml";
// The frequency grid of the Bode plots [rad/s] and the step response's span and step [s].
constexpr double kOmegaMin = 1e-2, kOmegaMax = 1e3;
constexpr int kOmegaPoints = 400;
constexpr double kStepEnd = 2.0, kStepDt = 1e-3;

// One printed transfer function, from V_r to `output`.
struct PrintedTf {
  std::string eq, name, output, symbol;  // "(A45)", "G11 = G12", twip's output, the appendix's
  double sign = 1;                       // V_l's channel over V_r's
  std::vector<std::string> num_text, den_text;  // as printed, highest power first
  linear::TransferFunction tf;
};

std::vector<PrintedTf> ReadPrinted(const PaperData& d) {
  std::vector<PrintedTf> v;
  for (std::size_t i = 0; i < d.Size("transfer_functions"); ++i) {
    const std::string k = "transfer_functions[" + std::to_string(i) + "].";
    PrintedTf p{d.Text(k + "equation"),    d.Text(k + "name"),   d.Text(k + "output"),
                d.Text(k + "symbol"),      d.Number(k + "sign"), d.Texts(k + "numerator"),
                d.Texts(k + "denominator")};
    std::vector<double> num, den;
    for (const std::string& t : p.num_text) num.push_back(PrintedNumber(t));
    for (const std::string& t : p.den_text) den.push_back(PrintedNumber(t));
    p.tf = {linear::Polynomial{num}, linear::Polynomial{den}};
    v.push_back(std::move(p));
  }
  return v;
}

const PrintedTf& PrintedOf(const std::vector<PrintedTf>& printed, std::string_view output) {
  for (const PrintedTf& p : printed)
    if (p.output == output) return p;
  throw ReportError(std::string(kDataFile) + ": no transfer function to " + std::string(output));
}

// twip's side: the voltage-driven plant of the preset, linearised about upright rest.
struct Plant {
  linear::StateSpace sys;
  int v1 = 0, v2 = 0;  // the inputs V_l and V_r
};

Plant Linearised() {
  const Preset* preset = FindPreset("appendix-a");
  const drive::MotorPreset* motor = drive::FindMotorPreset("appendix-a");
  if (!preset || !motor) throw ReportError("appendix-a: the preset is missing from this build");
  const auto op =
      linear::FindEquilibrium(preset->params, motor->params, Variant::kModified, 0.0, 0.0);
  Plant p{
      linear::LinearizeVoltagePlant(preset->params, motor->params, Variant::kModified, op.x, op.v)};
  p.v1 = linear::InputIndex(p.sys, "V1");
  p.v2 = linear::InputIndex(p.sys, "V2");
  return p;
}

std::string PowerName(std::size_t power) {
  static const char* const kPowers[] = {"s⁰", "s¹", "s²", "s³", "s⁴", "s⁵"};
  return power < std::size(kPowers) ? kPowers[power] : "s^" + std::to_string(power);
}

// Roots with round-off parts set to 0, sorted by real then imaginary part.
std::vector<Complex> CleanRoots(std::vector<Complex> v) {
  double scale = 1;
  for (Complex z : v) scale = std::max(scale, std::abs(z));
  for (Complex& z : v) {
    if (std::abs(z.real()) <= 1e-9 * scale) z.real(0.0);
    if (std::abs(z.imag()) <= 1e-9 * scale) z.imag(0.0);
  }
  std::sort(v.begin(), v.end(), [](Complex a, Complex b) {
    return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
  });
  return v;
}

std::string ComplexText(Complex z, int digits = 6) {
  std::string s = G(z.real(), digits);
  if (z.imag() != 0) s += (z.imag() > 0 ? " + " : " − ") + G(std::abs(z.imag()), digits) + "j";
  return s;
}

nlohmann::json RootsJson(const std::vector<Complex>& roots) {
  nlohmann::json a = nlohmann::json::array();
  for (Complex z : CleanRoots(roots)) a.push_back({z.real(), z.imag()});
  return a;
}

// Frequency response of a printed polynomial ratio, phase unwrapped along omega, starting in
// (-180, 180].
linear::Bode PrintedBode(const linear::TransferFunction& tf, std::span<const double> omega) {
  linear::Bode b;
  double prev = 0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const Complex g = tf.num(Complex(0, omega[k])) / tf.den(Complex(0, omega[k]));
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

// Largest |a - sign b| over the largest |a|, coefficient by coefficient.
double RelativeDifference(const std::vector<double>& a, const std::vector<double>& b, double sign) {
  if (a.size() != b.size()) return INFINITY;
  double scale = 0, diff = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    scale = std::max(scale, std::abs(a[k]));
    diff = std::max(diff, std::abs(a[k] - sign * b[k]));
  }
  return scale > 0 ? diff / scale : diff;
}

// ---- One transfer function ------------------------------------------------------------------

// The printed coefficients against twip's: a row each, and the rows as JSON; `differing`
// counts the nonzero printed coefficients that twip does not reproduce.
Table CoefficientTable(const PaperData& d, const PrintedTf& p, const linear::TransferFunction& tf,
                       nlohmann::json& rows, int& differing) {
  Table t{p.eq + ": coefficients",
          {"coefficient", "printed", "twip", "relative difference", "verdict", "explanation"},
          {},
          4};
  const int digits = static_cast<int>(d.Number("tolerances.digits"));
  const double roundoff = d.Number("tolerances.roundoff");
  const auto add = [&](const char* part, const std::vector<double>& pc,
                       const std::vector<std::string>& text, const std::vector<double>& tc) {
    double big = 0;
    for (double c : pc) big = std::max(big, std::abs(c));
    for (std::size_t k = 0; k < pc.size(); ++k) {
      const std::size_t power = pc.size() - 1 - k;
      const double twip = power < tc.size() ? tc[tc.size() - 1 - power] : 0.0;
      const bool rounded_zero = pc[k] != 0 && std::abs(pc[k]) < roundoff * big;
      std::string verdict, why, reld = "—";
      if (pc[k] == 0 || rounded_zero) {
        verdict = Verdict(std::abs(twip) < roundoff * big, kDiffers);
        if (rounded_zero) why = d.Text("explanations.roundoff");
      } else {
        reld = G((twip - pc[k]) / pc[k], 2);
        const bool ok = MatchesPrinted(pc[k], twip, digits);
        verdict = Verdict(ok, kDiffers);
        if (!ok) {
          ++differing;
          why = d.Text("explanations.coefficient");
        }
      }
      const std::string name = std::string(part) + " " + PowerName(power);
      t.rows.push_back({name, text[k], G(twip, 8), reld, verdict, why});
      rows.push_back(
          {{"coefficient", name}, {"printed", pc[k]}, {"twip", twip}, {"verdict", verdict}});
    }
  };
  add("numerator", p.tf.num.coeffs, p.num_text, tf.num.coeffs);
  add("denominator", p.tf.den.coeffs, p.den_text, tf.den.coeffs);
  return t;
}

// The poles and zeros of the printed coefficients against twip's, agreeing to the printed
// digits.
Table RootTable(const PaperData& d, const PrintedTf& p, const linear::StateSpace& m) {
  Table t{p.eq + ": poles and zeros",
          {"", "from the printed coefficients", "twip", "difference", "verdict", "explanation"},
          {},
          4};
  const int digits = static_cast<int>(d.Number("tolerances.digits"));
  const auto add = [&](const char* what, std::vector<Complex> pr, std::vector<Complex> tw) {
    pr = CleanRoots(pr);
    tw = CleanRoots(tw);
    for (std::size_t k = 0; k < std::max(pr.size(), tw.size()); ++k) {
      const bool both = k < pr.size() && k < tw.size();
      const double diff = both ? std::abs(pr[k] - tw[k]) : INFINITY;
      const bool same =
          both && (pr[k] == tw[k] || (MatchesPrinted(pr[k].real(), tw[k].real(), digits) &&
                                      MatchesPrinted(pr[k].imag(), tw[k].imag(), digits)));
      const bool ok = same && !std::isnan(diff);
      t.rows.push_back({std::string(what) + " " + std::to_string(k + 1),
                        k < pr.size() ? ComplexText(pr[k]) : "—",
                        k < tw.size() ? ComplexText(tw[k]) : "—", both ? G(diff, 2) : "—",
                        Verdict(ok, kDiffers),
                        ok     ? ""
                        : both ? d.Text("explanations.root")
                               : "different order"});
    }
  };
  add("pole", linear::Roots(p.tf.den), linear::Poles(m));
  add("zero", p.tf.num.degree() > 0 ? linear::Roots(p.tf.num) : std::vector<Complex>{},
      linear::Zeros(m, 0, 0));
  return t;
}

// Twip's frequency response of the channel against that of the printed coefficients: the Bode
// plots and the claim that they agree, added to `b`. Returns the largest differences of
// magnitude [dB] and phase [deg].
std::pair<double, double> AddBode(Block& b, const PaperData& d, const PrintedTf& p,
                                  const Plant& plant, int out, std::span<const double> omega,
                                  int colour) {
  const linear::Bode bt = linear::BodeResponse(plant.sys, plant.v2, out, omega);
  const linear::Bode bp = PrintedBode(p.tf, omega);
  double dmag = 0, dph = 0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    dmag = std::max(dmag, std::abs(bt.magnitude_db[k] - bp.magnitude_db[k]));
    dph = std::max(dph, std::abs(bt.phase_deg[k] - bp.phase_deg[k]));
  }
  const std::string id = "appendix-a-" + p.eq.substr(1, 3) + "-bode-";  // "appendix-a-A45-bode-"
  const std::vector<double> x(omega.begin(), omega.end());
  const auto plot = [&](const char* what, const char* y_label, const std::vector<double>& twip,
                        const std::vector<double>& printed) {
    Figure f{.id = id + what,
             .title = p.eq + " V2 → " + p.output + ": " + what,
             .x_label = "ω [rad/s]",
             .y_label = y_label,
             .kind = FigureKind::kLine,
             .log_x = true};
    f.series.push_back({.label = "twip", .x = x, .y = twip, .colour = colour});
    f.series.push_back({.label = "printed " + p.eq, .x = x, .y = printed, .colour = 4, .dash = 1});
    b.figures.push_back(std::move(f));
  };
  plot("magnitude", "|G| [dB]", bt.magnitude_db, bp.magnitude_db);
  plot("phase", "arg G [deg]", bt.phase_deg, bp.phase_deg);
  const bool same = dmag < d.Number("tolerances.bode_magnitude_db") &&
                    dph < d.Number("tolerances.bode_phase_deg");
  b.tables.push_back(ClaimsTable(
      p.eq + ": frequency response",
      {{"frequency response over " + G(omega.front()) + " … " + G(omega.back()) + " rad/s",
        "from the printed coefficients",
        "max |Δ magnitude| " + G(dmag, 2) + " dB, max |Δ phase| " + G(dph, 2) + " deg",
        Verdict(same, kDiffers), same ? "" : "from the coefficients that differ"}}));
  return {dmag, dph};
}

// The block of one printed transfer function: text, Bode plots, coefficient, root and
// frequency-response tables; `json` receives what reproduction.json records of it.
Block TransferFunctionBlock(const PaperData& d, const PrintedTf& p, const Plant& plant,
                            std::span<const double> omega, int colour, nlohmann::json& json) {
  const int out = linear::OutputIndex(plant.sys, p.output);
  const linear::StateSpace m = linear::MinimalChannel(plant.sys, plant.v2, out);
  const linear::TransferFunction tf = linear::ToTransferFunction(m, 0, 0);
  Block b{.title = p.eq + " " + p.name + ": V_r → " + p.symbol};
  b.text = "printed: " + linear::FormatTransferFunction(p.tf, 4) +
           "\ntwip:    " + linear::FormatTransferFunction(tf, 4) + "   (order " +
           std::to_string(m.states()) + " of " + std::to_string(plant.sys.states()) + ")";
  nlohmann::json rows = nlohmann::json::array();
  int differing = 0;
  b.tables.push_back(CoefficientTable(d, p, tf, rows, differing));
  b.tables.push_back(RootTable(d, p, m));
  const auto [dmag, dph] = AddBode(b, d, p, plant, out, omega, colour);
  json = {{"equation", p.eq},
          {"name", p.name},
          {"input", "V2"},
          {"output", p.output},
          {"printed", {{"numerator", p.tf.num.coeffs}, {"denominator", p.tf.den.coeffs}}},
          {"twip",
           {{"numerator", tf.num.coeffs},
            {"denominator", tf.den.coeffs},
            {"text", linear::FormatTransferFunction(tf)},
            {"poles", RootsJson(linear::Poles(m))},
            {"zeros", RootsJson(linear::Zeros(m, 0, 0))}}},
          {"coefficients", rows},
          {"coefficients_differing", differing},
          {"bode_max_magnitude_difference_db", dmag},
          {"bode_max_phase_difference_deg", dph}};
  return b;
}

// (A44): the channels from V_l equal those from V_r (G31 = −G32): the largest relative
// difference of their coefficients over the printed transfer functions' outputs.
double SymmetryDifference(const std::vector<PrintedTf>& printed, const Plant& plant) {
  double worst = 0;
  for (const PrintedTf& p : printed) {
    const int out = linear::OutputIndex(plant.sys, p.output);
    const auto tf = [&](int in) {
      return linear::ToTransferFunction(linear::MinimalChannel(plant.sys, in, out), 0, 0);
    };
    const linear::TransferFunction r = tf(plant.v2), l = tf(plant.v1);
    worst = std::max({worst, RelativeDifference(r.num.coeffs, l.num.coeffs, p.sign),
                      RelativeDifference(r.den.coeffs, l.den.coeffs, 1.0)});
  }
  return worst;
}

Experiment TransferFunctions(Page& page, const PaperData& d, const std::vector<PrintedTf>& printed,
                             const Plant& plant, std::span<const double> omega) {
  Experiment e{.id = "transfer-functions",
               .title = "Transfer functions (A45)-(A47), printed and twip's"};
  nlohmann::json tfs = nlohmann::json::array();
  for (std::size_t i = 0; i < printed.size(); ++i) {
    nlohmann::json j;
    e.blocks.push_back(TransferFunctionBlock(d, printed[i], plant, omega, static_cast<int>(i), j));
    tfs.push_back(std::move(j));
  }
  const double sym = SymmetryDifference(printed, plant);
  Block b{.title = "Symmetry of (A44)"};
  b.tables.push_back(ClaimsTable(
      "(A44): symmetry",
      {d.Judged("symmetry",
                "max difference of the V_l and V_r channels' coefficients, relative to the "
                "largest: " +
                    G(sym, 2),
                Verdict(sym < d.Number("tolerances.symmetry")))}));
  e.blocks.push_back(std::move(b));
  page.measured["transfer_functions"] = tfs;
  page.measured["symmetry_max_relative_difference"] = sym;
  return e;
}

// ---- Step responses -------------------------------------------------------------------------

// The responses to a unit step of V_r: the balance loop's outputs and the heading.
struct Step {
  linear::TimeResponse r;
  int wheel = 0, pitch = 0, heading = 0;  // output indices

  std::vector<double> Column(int output) const {
    std::vector<double> v(r.t.size());
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = r.y(static_cast<Eigen::Index>(k), output);
    return v;
  }
  // The value `back` samples before the end (1: the last).
  double AtEnd(int output, Eigen::Index back = 1) const {
    return r.y(static_cast<Eigen::Index>(r.t.size()) - back, output);
  }
};

void AddStepFigures(Block& b, const Step& s) {
  Figure f{.id = "appendix-a-step-balance",
           .title = "Unit step of V_r: mean wheel angle θ and pitch ψ",
           .x_label = "t [s]",
           .y_label = "[rad]",
           .kind = FigureKind::kTime};
  Figure g{.id = "appendix-a-step-steering",
           .title = "Unit step of V_r: heading φ",
           .x_label = "t [s]",
           .y_label = "φ [rad]",
           .kind = FigureKind::kTime};
  f.series.push_back({.label = "θ (wheel_angle)", .x = s.r.t, .y = s.Column(s.wheel), .colour = 0});
  f.series.push_back({.label = "ψ (gamma)", .x = s.r.t, .y = s.Column(s.pitch), .colour = 1});
  g.series.push_back({.label = "φ (theta)", .x = s.r.t, .y = s.Column(s.heading), .colour = 2});
  b.figures.push_back(std::move(f));
  b.figures.push_back(std::move(g));
}

// The claims of the step responses: the unstable pole of the balance loop (printed and twip's,
// recorded in page.measured) and the heading's free integrator.
Table StepClaims(Page& page, const PaperData& d, const std::vector<PrintedTf>& printed,
                 const Plant& plant, const Step& s) {
  double p_tw = -INFINITY, p_pr = -INFINITY;
  for (Complex z : linear::Poles(linear::MinimalChannel(plant.sys, plant.v2, s.pitch)))
    p_tw = std::max(p_tw, z.real());
  for (Complex z : linear::Roots(PrintedOf(printed, "gamma").tf.den))
    p_pr = std::max(p_pr, z.real());
  page.measured["unstable_pole"] = {{"printed", p_pr}, {"twip", p_tw}};
  const bool same = std::abs(p_tw - p_pr) <= d.Number("tolerances.unstable_pole") * std::abs(p_pr);
  const std::string at_end = "(" + G(kStepEnd) + " s) = ";
  std::vector<Claim> c;
  c.push_back(d.Judged("unstable",
                       "pole at " + G(p_tw, 4) + " 1/s (time constant " + G(1 / p_tw, 3) +
                           " s); ψ" + at_end + G(s.AtEnd(s.pitch), 4) + " rad, θ" + at_end +
                           G(s.AtEnd(s.wheel), 4) + " rad: the responses grow without bound",
                       Verdict(same, kDiffers), same ? "" : d.Text("explanations.unstable_pole")));
  c.back().paper +=
      ": a right-half-plane pole at " + G(p_pr, 4) + " 1/s (from the printed coefficients)";
  // The heading rate's DC gain, from the printed (A47): numerator over the s¹ coefficient.
  const PrintedTf& heading = PrintedOf(printed, "theta");
  const std::size_t s1 = heading.den_text.size() - 2;
  c.push_back(d.Judged("integrator",
                       "φ" + at_end + G(s.AtEnd(s.heading), 4) + " rad, slope at the end " +
                           G((s.AtEnd(s.heading) - s.AtEnd(s.heading, 2)) / kStepDt, 4) +
                           " rad/s (DC gain of the heading rate " + heading.num_text.back() +
                           " / " + heading.den_text[s1] + " = " +
                           G(heading.tf.num.coeffs.back() / heading.tf.den.coeffs[s1], 4) +
                           " rad/s/V printed)",
                       kReproduced));
  return ClaimsTable("Step responses", c);
}

Experiment StepResponses(Page& page, const PaperData& d, const std::vector<PrintedTf>& printed,
                         const Plant& plant) {
  Experiment e{.id = "step-responses", .title = "Step responses (the `twip step` computation)"};
  e.text =
      "Unit step of V_r (1 V on motor 2) at t = 0, exact zero-order-hold discretisation, "
      "dt = " +
      G(kStepDt * 1e3) +
      " ms. By (A48) a step of V_ψ (V_r = V_l = V_ψ/2) gives "
      "the same θ and ψ.";
  const Step s{linear::StepResponse(plant.sys, plant.v2, kStepEnd, kStepDt),
               linear::OutputIndex(plant.sys, "wheel_angle"),
               linear::OutputIndex(plant.sys, "gamma"), linear::OutputIndex(plant.sys, "theta")};
  Block b{.title = "Balance loop: θ and ψ"};
  AddStepFigures(b, s);
  b.tables.push_back(StepClaims(page, d, printed, plant, s));
  e.blocks.push_back(std::move(b));
  return e;
}

}  // namespace

Page AppendixA(const fs::path& dir) {
  const PaperData data(embedded::kAppendixAData, kDataFile);
  Page page = data.NewPage("appendix-a");
  const std::vector<PrintedTf> printed = ReadPrinted(data);
  const Plant plant = Linearised();
  const std::vector<double> omega = linear::LogSpace(kOmegaMin, kOmegaMax, kOmegaPoints);
  page.experiments.push_back(TransferFunctions(page, data, printed, plant, omega));
  page.experiments.push_back(StepResponses(page, data, printed, plant));

  // The linear-analysis files, as `twip tf --json`, `twip bode`, `twip step` write them.
  std::vector<io::Channel> channels;
  for (const PrintedTf& p : printed)
    channels.push_back({plant.v2, linear::OutputIndex(plant.sys, p.output)});
  io::WriteFileAtomically(dir / "tf.json",
                          io::TransferFunctionsJson(plant.sys, channels).dump(2) + "\n");
  io::WriteFileAtomically(dir / "bode.csv", io::FormatBodeCsv(plant.sys, channels, omega));
  io::WriteFileAtomically(dir / "step.csv",
                          io::FormatStepCsv(plant.sys, channels, kStepEnd, kStepDt));
  return page;
}

}  // namespace twip::reproduce
