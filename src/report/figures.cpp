#include "twip/report/figures.hpp"

#include <cairo.h>
#include <librsvg/rsvg.h>

// Designated initializers leave the other members at their defaults, on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <stdexcept>

#include "twip/io/output.hpp"

namespace twip::report {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                    "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
constexpr const char* kSignalPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                          "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};
constexpr const char* kDashes[] = {"", "7,4", "2,3", "10,3,2,3", "4,2"};

const char* KindName(FigureKind k) {
  switch (k) {
    case FigureKind::kTime:
      return "time";
    case FigureKind::kXY:
      return "xy";
    case FigureKind::kLine:
      return "line";
  }
  return "line";
}

std::string Px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s(buf);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// Rough width of a text in the SVG's sans-serif font [px].
double TextWidth(std::string_view s, double size) {
  std::size_t chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
  return 0.56 * size * static_cast<double>(chars);
}

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// A range to draw: the data with a 3 % margin; a constant gets +-max(1, 10 %) around it.
Range Padded(Range r) {
  if (r.empty()) return {-1, 1};
  if (r.lo == r.hi) {
    const double d = std::max(1.0, std::abs(r.lo) * 0.1);
    return {r.lo - d, r.hi + d};
  }
  const double m = (r.hi - r.lo) * 0.03;
  return {r.lo - m, r.hi + m};
}

}  // namespace

std::span<const char* const> Palette() { return kPalette; }
std::span<const char* const> SignalPalette() { return kSignalPalette; }
std::span<const char* const> Dashes() { return kDashes; }

std::string EscapeXml(std::string_view s) { return EscapeHtml(s); }

std::vector<double> NiceTicks(double lo, double hi, int target, double* step_out) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || hi < lo) return ticks;
  if (hi == lo) {
    if (step_out) *step_out = std::max(std::abs(lo), 1.0);
    ticks.push_back(lo);
    return ticks;
  }
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // Of 1, 2, 5 and 10 times mag, the step that gives the number of intervals nearest to target.
  double step = mag, best = INFINITY;
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    const double miss = std::abs((hi - lo) / (f * mag) - std::max(target, 1));
    if (miss < best - 1e-9) {
      best = miss;
      step = f * mag;
    }
  }
  if (step_out) *step_out = step;
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1) {
    double v = k * step;
    if (v > hi + 1e-9 * step) break;
    if (std::abs(v) < 1e-12 * step) v = 0;
    ticks.push_back(v);
    if (ticks.size() > 1000) break;
  }
  return ticks;
}

std::string TickLabel(double value, double step) {
  char buf[40];
  if (std::abs(value) < 1e-9 * std::abs(step)) value = 0;  // round-off of a tick at zero
  const double a = std::abs(value);
  if (value != 0 && (a >= 1e6 || a < 1e-4 || step < 1e-5)) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
    return buf;
  }
  int decimals = 0;  // the fewest that show the step exactly (0.25 -> 2, 5 -> 0)
  while (decimals < 8) {
    const double scaled = step * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
    ++decimals;
  }
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos) s = "0";
  return s;
}

nlohmann::json FigureJson(const Figure& f, std::size_t max_points) {
  nlohmann::json series = nlohmann::json::array();
  for (const FigureSeries& s : f.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    std::vector<std::size_t> idx;
    if (f.kind == FigureKind::kXY) {
      const std::size_t stride = n <= max_points ? 1 : (n + max_points - 2) / (max_points - 1);
      for (std::size_t i = 0; i < n; i += stride) idx.push_back(i);
      if (n && idx.back() != n - 1) idx.push_back(n - 1);
    } else {
      idx = MinMaxDecimate(std::span<const double>(s.y.data(), n), max_points);
    }
    series.push_back({{"label", s.label},
                      {"colour", s.colour},
                      {"dash", s.dash},
                      {"run", s.run},
                      {"n_full", n},
                      {"n_shown", idx.size()},
                      {"x", RoundedValues(s.x, idx, f.kind == FigureKind::kTime ? 10 : 7)},
                      {"y", RoundedValues(s.y, idx, 7)}});
  }
  nlohmann::json j = {{"id", f.id},
                      {"title", f.title},
                      {"kind", KindName(f.kind)},
                      {"x_label", f.x_label},
                      {"y_label", f.y_label},
                      {"log_x", f.log_x},
                      {"equal_axes", f.equal_axes},
                      {"series", std::move(series)}};
  if (!f.x_track.empty()) {
    j["x_track"] = f.x_track;
    j["y_track"] = f.y_track;
  }
  return j;
}

std::string FigureSvg(const Figure& f, const SvgOptions& opt) {
  const double W = opt.width, H = opt.height;
  const double font = 12, title_font = 14;
  // Legend layout: items left to right, wrapping.
  struct Item {
    double x, y;
    std::size_t s;
  };
  std::vector<Item> items;
  const double left = 74, right = 22, top = 34;
  {
    double x = left, y = 0;
    for (std::size_t i = 0; i < f.series.size(); ++i) {
      const double w = 30 + TextWidth(f.series[i].label, font) + 18;
      if (x + w > W - right && x > left) {
        x = left;
        y += 18;
      }
      items.push_back({x, y, i});
      x += w;
    }
  }
  const double legend_h = items.empty() ? 0 : items.back().y + 18;
  const double bottom = 50 + legend_h;
  const double pw = W - left - right, ph = H - top - bottom;
  if (pw < 40 || ph < 40)
    throw std::invalid_argument("FigureSvg: the figure is too small for its legend");

  // Data ranges.
  Range rx, ry;
  for (const FigureSeries& s : f.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if (f.log_x && !(s.x[i] > 0)) continue;
      rx.Add(f.log_x ? std::log10(s.x[i]) : s.x[i]);
      ry.Add(s.y[i]);
    }
  }
  if (f.log_x && rx.empty() && !f.series.empty())
    throw std::invalid_argument("FigureSvg: " + f.id +
                                ": a logarithmic axis needs positive x values");
  Range X =
      f.log_x ? (rx.empty() ? Range{0, 1} : (rx.lo == rx.hi ? Range{rx.lo - 0.5, rx.hi + 0.5} : rx))
              : (f.kind == FigureKind::kXY ? Padded(rx)
                                           : (rx.empty() || rx.lo == rx.hi ? Padded(rx) : rx));
  Range Y = Padded(ry);
  if (f.equal_axes) {  // the same metres per pixel on both axes, centred on the data
    const double scale = std::max((X.hi - X.lo) / pw, (Y.hi - Y.lo) / ph);
    const double cx = (X.lo + X.hi) / 2, cy = (Y.lo + Y.hi) / 2;
    X = {cx - scale * pw / 2, cx + scale * pw / 2};
    Y = {cy - scale * ph / 2, cy + scale * ph / 2};
  }
  const auto px = [&](double v) { return left + (v - X.lo) / (X.hi - X.lo) * pw; };
  const auto py = [&](double v) { return top + ph - (v - Y.lo) / (Y.hi - Y.lo) * ph; };

  std::string o;
  o.reserve(4096);
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + Px(W) +
       "\" height=\"" + Px(H) + "\" viewBox=\"0 0 " + Px(W) + " " + Px(H) +
       "\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\" font-size=\"" + Px(font) +
       "\">\n";
  o += "<title>" + EscapeXml(f.title) + "</title>\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  o += "<defs><clipPath id=\"plot\"><rect x=\"" + Px(left) + "\" y=\"" + Px(top) + "\" width=\"" +
       Px(pw) + "\" height=\"" + Px(ph) + "\"/></clipPath></defs>\n";
  o += "<text x=\"" + Px(left + pw / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"" +
       Px(title_font) + "\" font-weight=\"bold\">" + EscapeXml(f.title) + "</text>\n";

  // Grid and ticks.
  std::string grid, ticks, labels;
  const auto vline = [&](double x, bool major) {
    grid += "<line x1=\"" + Px(x) + "\" y1=\"" + Px(top) + "\" x2=\"" + Px(x) + "\" y2=\"" +
            Px(top + ph) + "\" stroke=\"" + (major ? "#d9dde2" : "#eef0f2") + "\"/>\n";
    ticks += "<line x1=\"" + Px(x) + "\" y1=\"" + Px(top + ph) + "\" x2=\"" + Px(x) + "\" y2=\"" +
             Px(top + ph + (major ? 5 : 3)) + "\" stroke=\"#333\"/>\n";
  };
  if (f.log_x) {
    for (double k = std::ceil(X.lo - 1e-9); k <= X.hi + 1e-9; k += 1) {
      vline(px(k), true);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", std::pow(10.0, k));
      labels += "<text x=\"" + Px(px(k)) + "\" y=\"" + Px(top + ph + 18) +
                "\" text-anchor=\"middle\">" + buf + "</text>\n";
    }
    for (double k = std::floor(X.lo); k <= X.hi; k += 1)
      for (int m = 2; m <= 9; ++m) {
        const double v = k + std::log10(m);
        if (v > X.lo && v < X.hi) vline(px(v), false);
      }
  } else {
    double step = 1;
    for (double v :
         NiceTicks(X.lo, X.hi, static_cast<int>(std::clamp(pw / 90, 3.0, 10.0)), &step)) {
      vline(px(v), true);
      labels += "<text x=\"" + Px(px(v)) + "\" y=\"" + Px(top + ph + 18) +
                "\" text-anchor=\"middle\">" + EscapeXml(TickLabel(v, step)) + "</text>\n";
    }
  }
  {
    double step = 1;
    for (double v :
         NiceTicks(Y.lo, Y.hi, static_cast<int>(std::clamp(ph / 55, 3.0, 10.0)), &step)) {
      const double y = py(v);
      grid += "<line x1=\"" + Px(left) + "\" y1=\"" + Px(y) + "\" x2=\"" + Px(left + pw) +
              "\" y2=\"" + Px(y) + "\" stroke=\"#d9dde2\"/>\n";
      ticks += "<line x1=\"" + Px(left - 5) + "\" y1=\"" + Px(y) + "\" x2=\"" + Px(left) +
               "\" y2=\"" + Px(y) + "\" stroke=\"#333\"/>\n";
      labels += "<text x=\"" + Px(left - 8) + "\" y=\"" + Px(y + 4) + "\" text-anchor=\"end\">" +
                EscapeXml(TickLabel(v, step)) + "</text>\n";
    }
  }
  o += "<g class=\"grid\">\n" + grid + "</g>\n";

  // Series.
  o += "<g class=\"series\" clip-path=\"url(#plot)\" fill=\"none\" stroke-width=\"1.4\" "
       "stroke-linejoin=\"round\">\n";
  for (const FigureSeries& s : f.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const char* colour =
        kPalette[static_cast<std::size_t>(std::max(s.colour, 0)) % std::size(kPalette)];
    const char* dash = kDashes[static_cast<std::size_t>(std::max(s.dash, 0)) % std::size(kDashes)];
    std::string pts;
    double lx = 0, ly = 0;
    const auto flush = [&] {
      if (pts.empty()) return;
      o += std::string("<polyline stroke=\"") + colour + "\"" +
           (*dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : std::string()) +
           " points=\"" + pts + "\"/>\n";
      pts.clear();
    };
    const bool columns = f.kind != FigureKind::kXY;  // x ascending: min/max per pixel column
    struct Pt {
      double x, y;
    };
    std::vector<Pt> bucket;  // the points of the current pixel column
    double column = NAN;
    const auto emit = [&](double X1, double Y1) {
      if (!pts.empty()) pts += ' ';
      pts += Px(X1) + "," + Px(Y1);
      lx = X1;
      ly = Y1;
    };
    const auto close_bucket = [&] {
      if (bucket.empty()) return;
      // First, lowest, highest and last point of the column, in their order.
      std::size_t lo = 0, hi = 0;
      for (std::size_t k = 1; k < bucket.size(); ++k) {
        if (bucket[k].y < bucket[lo].y) lo = k;
        if (bucket[k].y > bucket[hi].y) hi = k;
      }
      std::size_t keep[4] = {0, std::min(lo, hi), std::max(lo, hi), bucket.size() - 1};
      for (int k = 0; k < 4; ++k)
        if (k == 0 || keep[k] != keep[k - 1]) emit(bucket[keep[k]].x, bucket[keep[k]].y);
      bucket.clear();
    };
    for (std::size_t i = 0; i < n; ++i) {
      const bool ok = std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!f.log_x || s.x[i] > 0);
      if (!ok) {
        close_bucket();
        flush();
        column = NAN;
        continue;
      }
      const double X1 = px(f.log_x ? std::log10(s.x[i]) : s.x[i]), Y1 = py(s.y[i]);
      if (columns) {
        const double c = std::floor(X1);
        if (c != column) {
          close_bucket();
          column = c;
        }
        bucket.push_back({X1, Y1});
        continue;
      }
      const bool last = i + 1 == n || !(std::isfinite(s.x[i + 1]) && std::isfinite(s.y[i + 1]));
      if (!pts.empty() && !last && std::abs(X1 - lx) < 0.4 && std::abs(Y1 - ly) < 0.4) continue;
      emit(X1, Y1);
    }
    close_bucket();
    flush();
  }
  o += "</g>\n";

  // Frame, ticks, labels, axis titles.
  o += "<rect x=\"" + Px(left) + "\" y=\"" + Px(top) + "\" width=\"" + Px(pw) + "\" height=\"" +
       Px(ph) + "\" fill=\"none\" stroke=\"#333\"/>\n";
  o += "<g class=\"ticks\">\n" + ticks + "</g>\n<g class=\"labels\" fill=\"#222\">\n" + labels +
       "</g>\n";
  o += "<text x=\"" + Px(left + pw / 2) + "\" y=\"" + Px(top + ph + 38) +
       "\" text-anchor=\"middle\">" + EscapeXml(f.x_label) + "</text>\n";
  o += "<text transform=\"translate(16 " + Px(top + ph / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">" + EscapeXml(f.y_label) + "</text>\n";

  // Legend.
  o += "<g class=\"legend\">\n";
  const double ly0 = top + ph + 56;
  for (const Item& it : items) {
    const FigureSeries& s = f.series[it.s];
    const char* colour =
        kPalette[static_cast<std::size_t>(std::max(s.colour, 0)) % std::size(kPalette)];
    const char* dash = kDashes[static_cast<std::size_t>(std::max(s.dash, 0)) % std::size(kDashes)];
    const double y = ly0 + it.y;
    o += std::string("<line x1=\"") + Px(it.x) + "\" y1=\"" + Px(y - 4) + "\" x2=\"" +
         Px(it.x + 24) + "\" y2=\"" + Px(y - 4) + "\" stroke=\"" + colour +
         "\" stroke-width=\"2\"" +
         (*dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : std::string()) + "/>\n";
    o +=
        "<text x=\"" + Px(it.x + 30) + "\" y=\"" + Px(y) + "\">" + EscapeXml(s.label) + "</text>\n";
  }
  o += "</g>\n</svg>\n";
  return o;
}

// ---- The report's standard plots --------------------------------------------------------------

namespace {

struct GroupDef {
  const char* key;
  const char* title;
  const char* pattern;
};
// Each signal twip writes matches one pattern, or ends in _ref, _est, _meas or _err (optionally
// followed by digits) after a name that does (GroupOf).
const GroupDef kGroups[] = {
    {"position", "Position x, y, travelled distance ξ", "^(x|y|xi|cross_track)$"},
    {"heading", "Heading θ, θ̇", "^theta(_dot)?$"},
    {"pitch", "Pitch γ, γ̇", "^(gamma(_dot|_wrapped)?|gyro_y|accel_pitch)$"},
    {"speed", "Speeds u, ẋ, ẏ", "^(u|x_dot|y_dot)$"},
    {"wheels", "Wheel angles and rates φ, encoders", "^(phi\\d*(_dot)?|enc\\d+)$"},
    {"inputs", "Inputs τ, V and commands", "^(tau|V|cmd|applied)\\d*$"},
    {"motors", "Motors: currents, shaft speeds, power", "^(i\\d+|omega_m\\d*|P_el)$"},
    {"energy", "Energies", "^E_.*"},
    {"forces", "Contact forces and needed friction", "^(N\\d+|F_\\w+|mu\\d*)$"},
    {"contacts", "Wheel floor contact points", "^[xy]_c\\d*$"},
};
constexpr const char* kGroupKeys[] = {"position", "heading",  "pitch",  "speed",
                                      "wheels",   "inputs",   "motors", "energy",
                                      "forces",   "contacts", "other"};

const PhasePair kPhasePairs[] = {
    {"path", "Path on the floor (y vs x)", "x", "y", "x [m]", "y [m]", true},
    {"phase-x", "Phase portrait x – ẋ", "x", "x_dot", "x [m]", "ẋ [m/s]", false},
    {"phase-y", "Phase portrait y – ẏ", "y", "y_dot", "y [m]", "ẏ [m/s]", false},
    {"phase-theta", "Phase portrait θ – θ̇", "theta", "theta_dot", "θ [rad]", "θ̇ [rad/s]", false},
    {"phase-gamma", "Phase portrait γ – γ̇", "gamma", "gamma_dot", "γ [rad]", "γ̇ [rad/s]", false},
};

const std::vector<std::regex>& GroupRegexes() {
  static const std::vector<std::regex> r = [] {
    std::vector<std::regex> v;
    for (const GroupDef& g : kGroups) v.emplace_back(g.pattern);
    return v;
  }();
  return r;
}

std::string UnitSlug(const std::string& unit) {
  std::string s;
  for (char c : unit) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s.empty() ? "1" : s;
}

}  // namespace

std::span<const char* const> GroupKeys() { return kGroupKeys; }

std::span<const PhasePair> PhasePairs() { return kPhasePairs; }

std::string GroupOf(std::string_view column) {
  const std::string name(column);
  const auto& re = GroupRegexes();
  for (std::size_t i = 0; i < re.size(); ++i)
    if (std::regex_match(name, re[i])) return kGroups[i].key;
  static const std::regex suffix("^(.+)_(ref|est|meas|err)\\d*$");
  std::smatch m;
  if (std::regex_match(name, m, suffix)) {
    const std::string base = GroupOf(m[1].str());
    if (base != "other") return base;
  }
  return "other";
}

std::string GroupTitle(std::string_view key) {
  for (const GroupDef& g : kGroups)
    if (key == g.key) return g.title;
  return "Other signals";
}

nlohmann::json DisplayRulesJson() {
  nlohmann::json groups = nlohmann::json::array(), pairs = nlohmann::json::array();
  for (const char* key : kGroupKeys) groups.push_back({{"key", key}, {"title", GroupTitle(key)}});
  for (const PhasePair& p : kPhasePairs)
    pairs.push_back({{"id", p.id},
                     {"title", p.title},
                     {"x", p.x},
                     {"y", p.y},
                     {"x_label", p.x_label},
                     {"y_label", p.y_label},
                     {"equal_axes", p.equal_axes}});
  const auto strings = [](std::span<const char* const> v) {
    return std::vector<std::string>(v.begin(), v.end());
  };
  return {{"groups", groups},
          {"phase_pairs", pairs},
          {"palette",
           {{"runs", strings(kPalette)},
            {"signals", strings(kSignalPalette)},
            {"dashes", strings(kDashes)}}}};
}

std::vector<Figure> RunFigures(const std::vector<Run>& runs) {
  std::vector<Figure> out;
  const bool multi = runs.size() > 1;
  for (const PhasePair& p : kPhasePairs) {
    Figure f{.id = p.id,
             .title = p.title,
             .x_label = p.x_label,
             .y_label = p.y_label,
             .kind = FigureKind::kXY,
             .equal_axes = p.equal_axes,
             .x_track = p.x,
             .y_track = p.y};
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const Column* a = runs[r].Find(p.x);
      const Column* b = runs[r].Find(p.y);
      if (a && b)
        f.series.push_back({.label = runs[r].label,
                            .x = a->values,
                            .y = b->values,
                            .colour = static_cast<int>(r),
                            .run = static_cast<int>(r)});
    }
    if (!f.series.empty()) out.push_back(std::move(f));
  }
  {
    Figure f{.id = "energy-total",
             .title = "Total mechanical energy E_total = E_kin + E_pot",
             .x_label = "t [s]",
             .y_label = "E_total [J]",
             .kind = FigureKind::kTime};
    for (std::size_t r = 0; r < runs.size(); ++r)
      if (const Column* e = runs[r].Find("E_total"))
        f.series.push_back({.label = runs[r].label,
                            .x = runs[r].columns.front().values,
                            .y = e->values,
                            .colour = static_cast<int>(r),
                            .run = static_cast<int>(r)});
    if (!f.series.empty()) out.push_back(std::move(f));
  }
  // One figure per group and unit, columns in first-seen order.
  std::vector<std::string> names;
  std::map<std::string, std::string> unit_of;
  for (const Run& r : runs)
    for (std::size_t c = 1; c < r.columns.size(); ++c)
      if (!unit_of.count(r.columns[c].name)) {
        names.push_back(r.columns[c].name);
        unit_of[r.columns[c].name] = r.columns[c].unit;
      }
  for (const char* key : kGroupKeys) {
    std::vector<std::string> units;
    for (const auto& n : names)
      if (GroupOf(n) == key && std::find(units.begin(), units.end(), unit_of[n]) == units.end())
        units.push_back(unit_of[n]);
    for (const std::string& unit : units) {
      Figure f{.id = "group-" + std::string(key) + (units.size() > 1 ? "-" + UnitSlug(unit) : ""),
               .title = GroupTitle(key) + (units.size() > 1 ? " [" + unit + "]" : ""),
               .x_label = "t [s]",
               .y_label = unit.empty() ? "1" : unit,
               .kind = FigureKind::kTime};
      int si = 0;
      for (const auto& n : names) {
        if (GroupOf(n) != key || unit_of[n] != unit) continue;
        for (std::size_t r = 0; r < runs.size(); ++r)
          if (const Column* c = runs[r].Find(n))
            f.series.push_back(
                {.label = n + " [" + unit + "]" + (multi ? " · " + runs[r].label : ""),
                 .x = runs[r].columns.front().values,
                 .y = c->values,
                 .colour = multi ? static_cast<int>(r) : si,
                 .dash = multi ? si : 0,
                 .run = static_cast<int>(r)});
        ++si;
      }
      if (!f.series.empty()) out.push_back(std::move(f));
    }
  }
  return out;
}

std::vector<std::filesystem::path> WriteFigures(std::span<const Figure> figures,
                                                const std::filesystem::path& dir,
                                                const SvgOptions& options) {
  std::vector<std::filesystem::path> files;
  std::vector<std::string> svgs;
  for (const Figure& f : figures)
    svgs.push_back(FigureSvg(f, options));  // all or nothing on errors
  std::vector<std::string> pngs;
  for (const std::string& svg : svgs) pngs.push_back(SvgToPng(svg));
  for (std::size_t i = 0; i < figures.size(); ++i) {
    files.push_back(dir / (figures[i].id + ".svg"));
    io::WriteFileAtomically(files.back(), svgs[i]);
    files.push_back(dir / (figures[i].id + ".png"));
    io::WriteFileAtomically(files.back(), pngs[i]);
  }
  return files;
}

std::string SvgToPng(std::string_view svg, double scale) {
  GError* error = nullptr;
  RsvgHandle* handle =
      rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &error);
  if (!handle) {
    const std::string why = error ? error->message : "unknown error";
    if (error) g_error_free(error);
    throw std::runtime_error("SvgToPng: librsvg cannot read the SVG: " + why);
  }
  gdouble w = 0, h = 0;
  if (!rsvg_handle_get_intrinsic_size_in_pixels(handle, &w, &h)) w = 720, h = 440;
  const int pw = static_cast<int>(std::ceil(w * scale)),
            ph = static_cast<int>(std::ceil(h * scale));
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, pw, ph);
  cairo_t* cr = cairo_create(surface);
  const RsvgRectangle viewport{0, 0, static_cast<double>(pw), static_cast<double>(ph)};
  const bool ok = rsvg_handle_render_document(handle, cr, &viewport, &error);
  cairo_destroy(cr);
  std::string png;
  if (ok) {
    cairo_surface_write_to_png_stream(
        surface,
        [](void* closure, const unsigned char* data, unsigned int length) {
          static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
          return CAIRO_STATUS_SUCCESS;
        },
        &png);
  }
  cairo_surface_destroy(surface);
  g_object_unref(handle);
  if (!ok) {
    const std::string why = error ? error->message : "unknown error";
    if (error) g_error_free(error);
    throw std::runtime_error("SvgToPng: librsvg cannot render the SVG: " + why);
  }
  return png;
}

}  // namespace twip::report
