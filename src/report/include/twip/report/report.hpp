// The HTML report: reads run folders (timeseries.csv, summary.json, scenario.toml) and writes one
// self-contained page (uPlot time series, phase portraits, three.js 3-D view; the front end in
// src/report/web is bundled at build time and embedded in the binary). See docs/report.md.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace twip::report {

/// Bad input (a missing run folder, a malformed file): the message names the file (and line).
struct ReportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Column {
  std::string name;
  std::string unit;  // from the header's "name[unit]"; empty when the header has none
  std::vector<double> values;
};

/// One run folder, read.
struct Run {
  std::filesystem::path dir;
  std::string label;            // legend text; unique among the runs of one report
  std::vector<Column> columns;  // in CSV order; the first is the time t
  nlohmann::json summary;       // summary.json as written by `twip simulate`
  std::string scenario_text;    // scenario.toml (empty when the folder has none)

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().values.size(); }
  const Column* Find(std::string_view name) const;
};

/// Parses a time-series CSV: a header of "name[unit]" cells, then rows of numbers (inf and nan
/// allowed). The first column must be t. Throws ReportError "FILE:LINE: ..." on malformed input.
std::vector<Column> ParseCsv(std::string_view text, const std::string& file);

/// Reads DIR/timeseries.csv, DIR/summary.json and DIR/scenario.toml (optional).
/// Throws ReportError naming the file.
Run ReadRun(const std::filesystem::path& dir);

/// Indices of the points kept for display: all when values.size() <= max_points, else the first,
/// the last, and the minimum and maximum of each of (max_points - 2) / 2 equal index buckets (in
/// index order, NaN ignored), so the drawn envelope is exact at bucket resolution.
std::vector<std::size_t> MinMaxDecimate(std::span<const double> values, std::size_t max_points);

struct ReportOptions {
  std::string title;              // empty: "twip report: " + the runs' scenario names
  std::size_t max_points = 4000;  // per displayed trace
  std::size_t max_frames = 4000;  // samples of the animation / phase-portrait track
};

/// The layout version of the page data (ReportData); the front end refuses data of another one.
inline constexpr int kPageSchemaVersion = 1;

/// The data embedded in the page (JSON), as the front end reads it: "schema_version"
/// (kPageSchemaVersion), "title", "generator", "max_points", the display rules
/// (DisplayRulesJson: "groups", "phase_pairs", "palette") and "runs", each with its label,
/// folder, row count, summary, scenario text, decimated columns (name, unit, description,
/// "group" (GroupOf), point counts, values) and the track of the 3-D view.
nlohmann::json ReportData(const std::vector<Run>& runs, const ReportOptions& options);

/// The whole page: HTML, the embedded front end, the data in <script type="application/json">.
std::string BuildReportHtml(const std::vector<Run>& runs, const ReportOptions& options);

/// The page around a data object (ReportData, possibly with more keys such as "reproduction"):
/// HTML, the embedded front end, the data in <script type="application/json">. `title` goes to
/// <title> (HTML-escaped).
std::string BuildPageHtml(const nlohmann::json& data, const std::string& title);

/// Reads the folders (ReadRun) and labels the runs by scenario name and variant (by folder when
/// those repeat). Throws ReportError naming the file.
std::vector<Run> ReadRuns(const std::vector<std::filesystem::path>& dirs);

/// Builds the page of runs already read and writes it atomically to `out`.
void WriteReport(const std::vector<Run>& runs, const std::filesystem::path& out,
                 const ReportOptions& options);

/// Reads the folders, builds the page and writes it atomically to `out`. Labels runs by scenario
/// name and variant (by folder when those repeat). Throws ReportError on bad input (nothing
/// written), std::runtime_error when the file cannot be written.
void WriteReport(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                 const ReportOptions& options);

/// Default output file: DIR/report.html for one run, else report.html in the first run's parent.
std::filesystem::path DefaultReportPath(const std::vector<std::filesystem::path>& dirs);

/// HTML text escaping (& < > " ').
std::string EscapeHtml(std::string_view s);

/// JSON array of v[i] for i in idx, each rounded to `digits` significant digits (so that the
/// shortest round-trip form is short); non-finite values become null.
nlohmann::json RoundedValues(const std::vector<double>& v, const std::vector<std::size_t>& idx,
                             int digits);

}  // namespace twip::report
