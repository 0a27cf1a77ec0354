// Figures as data: one model of a plot (title, axes, series of x-y points) that the HTML report
// draws with uPlot and that FigureSvg writes as a static SVG file, rendered to PNG by SvgToPng
// (librsvg; `--figures DIR` writes both). The standard plots of a report (floor path, phase
// portraits, energy, one per signal group) come from RunFigures, and the rules they follow
// (groups, phase pairs, palette) reach the page through DisplayRulesJson. See docs/reproduce.md
// ("Static figures").
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twip/report/report.hpp"

namespace twip::report {

/// The run colours of the page and of the figures, in order (CSS colours "#rrggbb").
std::span<const char* const> Palette();
/// The colours of the signals of a one-run time plot on the page, in order.
std::span<const char* const> SignalPalette();
/// The dash patterns of FigureSeries::dash: SVG stroke-dasharray values [px], "" solid.
std::span<const char* const> Dashes();

struct FigureSeries {
  std::string label;         ///< legend text
  std::vector<double> x, y;  ///< the points; a non-finite x or y breaks the line
  int colour = 0;            ///< index into Palette() (the run's index for run data)
  int dash = 0;              ///< index into Dashes(): 0 solid, 1.. dashed
  int run = -1;              ///< index of the run the points come from (page markers), or -1
};

enum class FigureKind {
  kTime,  ///< x is the time [s], ascending; time plots of one section share their cursor
  kXY,    ///< parametric: any order of points (floor path, phase portrait)
  kLine,  ///< x ascending, not a time (frequency responses)
};

struct Figure {
  std::string id;  ///< unique within a page and a figures folder: the file stem
  std::string title, x_label, y_label;
  FigureKind kind = FigureKind::kLine;
  bool log_x = false;       ///< logarithmic x axis (x > 0)
  bool equal_axes = false;  ///< the same scale on both axes (the floor path)
  /// For kXY figures of run data: the run track columns of x and y, so the page can put a dot at
  /// the current time (empty: no marker).
  std::string x_track, y_track;
  std::vector<FigureSeries> series;
};

/// The figure as the page reads it; each series shown with at most `max_points` points (time and
/// line figures: MinMaxDecimate of y; xy figures: every k-th point and the last). Records the
/// full and the shown point count of every series.
nlohmann::json FigureJson(const Figure& figure, std::size_t max_points = 4000);

struct SvgOptions {
  int width = 720;   ///< [px]
  int height = 440;  ///< [px], the legend rows included
};

/// A standalone SVG 1.1 document: title, frame, grid, ticks with labels (1-2-5 steps; decades
/// and 2..9 minor ticks on a log axis), axis labels, one polyline per series (broken at
/// non-finite points; time and line plots keep the first, lowest, highest and last point of each
/// pixel column, xy plots skip points closer than 0.4 px to the last drawn one), a legend
/// below the plot. All text is XML-escaped. Series without a finite point are listed in the
/// legend only. Throws std::invalid_argument for a log axis with no positive x.
std::string FigureSvg(const Figure& figure, const SvgOptions& options = {});

/// Tick positions: multiples of a 1, 2 or 5 times a power of ten step inside [lo, hi], about
/// `target` of them (at least 2 for lo < hi). `step` receives the step.
std::vector<double> NiceTicks(double lo, double hi, int target = 6, double* step = nullptr);

/// Tick label text: the tick rounded to the step's decimals ("0.25", "-3", "1e-05").
std::string TickLabel(double value, double step);

/// The signal group of a column: "position", "heading", "pitch", "speed", "wheels", "inputs",
/// "motors", "energy", "forces", "contacts" or "other". A name that no group's pattern matches
/// but that ends in _ref, _est, _meas or _err (optionally followed by digits) joins the group of
/// the name before that suffix (gamma_est: pitch); every signal twip writes has a group.
std::string GroupOf(std::string_view column);
/// Title of a group key ("Pitch γ, γ̇"); the keys in display order.
std::string GroupTitle(std::string_view key);
std::span<const char* const> GroupKeys();

/// A parametric plot of two run columns (the floor path, the phase portraits).
struct PhasePair {
  const char* id;  ///< "path", "phase-x", ...
  const char* title;
  const char* x;  ///< column on the x axis
  const char* y;  ///< column on the y axis
  const char* x_label;
  const char* y_label;
  bool equal_axes;  ///< the same scale on both axes
};
/// The parametric plots of a run report, in display order.
std::span<const PhasePair> PhasePairs();

/// The display rules the page shares with the figures, as the page reads them: "groups" (key and
/// title in display order), "phase_pairs" (PhasePairs) and "palette" ("runs": Palette(),
/// "signals": SignalPalette(), "dashes": Dashes()).
nlohmann::json DisplayRulesJson();

/// The plots of the report page of these runs: PhasePairs(), total energy,
/// and one figure per signal group and unit (ids "path", "phase-x", ..., "energy-total",
/// "group-pitch-rad", "group-pitch-rad_s", ...). Colours by run when there are several runs,
/// else by signal.
std::vector<Figure> RunFigures(const std::vector<Run>& runs);

/// PNG of an SVG document, rendered by librsvg with cairo at `scale` times its size (2: for print
/// and high-density screens). Throws std::runtime_error if librsvg cannot read the document.
std::string SvgToPng(std::string_view svg, double scale = 2.0);

/// Writes DIR/ID.svg and DIR/ID.png (SvgToPng) for each figure (atomically, creating DIR);
/// returns the files written: two per figure, the SVG first.
std::vector<std::filesystem::path> WriteFigures(std::span<const Figure> figures,
                                                const std::filesystem::path& dir,
                                                const SvgOptions& options = {});

/// XML text escaping (& < > " ').
std::string EscapeXml(std::string_view s);

}  // namespace twip::report
