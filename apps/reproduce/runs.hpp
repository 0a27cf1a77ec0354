// The runs of a reproduction page: their folders, written and read back as the page's runs, and
// figures of their recorded columns.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "report_model.hpp"
#include "twip/analysis/path.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::reproduce {

/// Writes the run folder `dir` (as `twip simulate` does) and appends it, read back, to the
/// page's runs with legend text `label`.
void AddRun(Page& page, const std::filesystem::path& dir, const scenario::Scenario& sc,
            const sim::SimulationResult& r, std::string label);

/// The column `name` of a run; throws ReportError naming the run's CSV when it has none.
const Column& Col(const Run& r, std::string_view name);

/// A figure of run columns: y against x, one series per run (indices into page.runs), coloured
/// by the run's place in `runs` (as the page's 3-D view colours it). kXY figures record x and y
/// as the track columns of their time markers.
Figure RunFigure(const Page& page, std::string id, std::string title, FigureKind kind,
                 const char* x, const char* y, std::string x_label, std::string y_label,
                 std::span<const int> runs, bool equal_axes = false);

/// A kTime figure of column y of the runs against t [s].
Figure TimeFigure(const Page& page, std::string id, std::string title, const char* y,
                  std::string y_label, std::span<const int> runs);

/// The circle `c` as a dashed series of 361 points (none when its radius is not finite).
FigureSeries CircleSeries(const analysis::CircleFit& c, std::string label, int colour);

}  // namespace twip::reproduce
