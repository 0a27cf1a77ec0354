#include "runs.hpp"

#include <cmath>
#include <numbers>

#include "twip/io/output.hpp"

// Designated initializers leave the other members at their defaults, on purpose.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace twip::reproduce {

void AddRun(Page& page, const std::filesystem::path& dir, const scenario::Scenario& sc,
            const sim::SimulationResult& r, std::string label) {
  io::WriteRun(dir, sc, r);
  Run run = ReadRun(dir);
  run.label = std::move(label);
  page.runs.push_back(std::move(run));
}

const Column& Col(const Run& r, std::string_view name) {
  if (const Column* c = r.Find(name)) return *c;
  throw ReportError(r.dir.string() + "/timeseries.csv: no column '" + std::string(name) + "'");
}

Figure RunFigure(const Page& page, std::string id, std::string title, FigureKind kind,
                 const char* x, const char* y, std::string x_label, std::string y_label,
                 std::span<const int> runs, bool equal_axes) {
  Figure f{.id = std::move(id),
           .title = std::move(title),
           .x_label = std::move(x_label),
           .y_label = std::move(y_label),
           .kind = kind,
           .equal_axes = equal_axes};
  if (kind == FigureKind::kXY) {
    f.x_track = x;
    f.y_track = y;
  }
  int k = 0;
  for (int r : runs) {
    const Run& run = page.runs[r];
    f.series.push_back({.label = run.label,
                        .x = Col(run, x).values,
                        .y = Col(run, y).values,
                        .colour = k++,
                        .run = r});
  }
  return f;
}

Figure TimeFigure(const Page& page, std::string id, std::string title, const char* y,
                  std::string y_label, std::span<const int> runs) {
  return RunFigure(page, std::move(id), std::move(title), FigureKind::kTime, "t", y, "t [s]",
                   std::move(y_label), runs);
}

FigureSeries CircleSeries(const analysis::CircleFit& c, std::string label, int colour) {
  FigureSeries s{.label = std::move(label), .colour = colour, .dash = 1};
  if (!std::isfinite(c.radius)) return s;
  for (int k = 0; k <= 360; ++k) {
    const double a = k * std::numbers::pi / 180;
    s.x.push_back(c.cx + c.radius * std::cos(a));
    s.y.push_back(c.cy + c.radius * std::sin(a));
  }
  return s;
}

}  // namespace twip::reproduce
