#include "twip/report/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "twip/common/csv.hpp"
#include "twip/common/text.hpp"
#include "twip/io/output.hpp"
#include "twip/report/figures.hpp"
#include "twip/sim/simulate.hpp"

namespace twip::report {

// The front end (src/report/web, bundled by esbuild), generated at build time by
// cmake/embed_text.py report into report_bundle.cpp.
extern const char kBundleJs[];
extern const std::size_t kBundleJsSize;
extern const char kBundleCss[];
extern const std::size_t kBundleCssSize;

namespace {

std::string ReadFile(const std::filesystem::path& path, bool required) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!required) return {};
    throw ReportError(path.string() +
                      ": cannot open (not a run folder written by `twip simulate`?)");
  }
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string_view DescriptionOf(std::string_view name) {
  for (const sim::Signal& s : sim::Signals(true))
    if (s.name == name) return s.description;
  return {};
}

std::string StringAt(const nlohmann::json& j, const char* a, const char* b) {
  if (j.is_object() && j.contains(a) && j[a].is_object() && j[a].contains(b) && j[a][b].is_string())
    return j[a][b].get<std::string>();
  return {};
}

// Escapes JSON text for a <script> element: no '<', '>' or '&' (all inside strings in JSON, so
// the \u escapes keep the same value), hence no "</script>" and no "<!--".
std::string ScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size() + json.size() / 50);
  for (char c : json) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

const Column* Run::Find(std::string_view name) const {
  for (const Column& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<Column> ParseCsv(std::string_view text, const std::string& file) {
  std::vector<Column> cols;
  std::vector<std::string_view> cells;
  std::size_t pos = 0;
  int line_no = 0;
  bool header_done = false;
  double last_t = -INFINITY;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = common::Trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    const std::string where = file + ":" + std::to_string(line_no) + ": ";
    if (!header_done) {
      if (line.empty()) throw ReportError(where + "empty header line (expected t[s],x[m],...)");
      common::SplitCsvCells(line, cells);
      std::set<std::string> seen;
      for (std::string_view cell : cells) {
        const std::optional<common::CsvHeaderCell> h = common::ParseCsvHeaderCell(cell);
        if (!h)
          throw ReportError(where + "header cell '" + std::string(cell) + "': expected name[unit]");
        Column c;
        c.name = std::string(h->name);
        c.unit = std::string(h->unit);
        if (c.name.empty()) throw ReportError(where + "empty column name in the header");
        if (!seen.insert(c.name).second)
          throw ReportError(where + "column '" + c.name + "' appears twice in the header");
        cols.push_back(std::move(c));
      }
      if (cols.front().name != "t")
        throw ReportError(where + "the first column must be the time t, found '" +
                          cols.front().name + "'");
      header_done = true;
      continue;
    }
    if (line.empty()) continue;
    common::SplitCsvCells(line, cells);
    if (cells.size() != cols.size())
      throw ReportError(where + "expected " + std::to_string(cols.size()) +
                        " values (as in the header), found " + std::to_string(cells.size()));
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::optional<double> v = common::ParseDouble(cells[i]);
      if (!v)
        throw ReportError(where + "column " + std::to_string(i + 1) + " (" + cols[i].name + "): '" +
                          std::string(cells[i]) + "' is not a number");
      cols[i].values.push_back(*v);
    }
    const double t = cols.front().values.back();
    if (!std::isfinite(t) || t < last_t)
      throw ReportError(where + "time t = " + std::string(cells[0]) +
                        " is not finite or goes backwards");
    last_t = t;
  }
  if (!header_done)
    throw ReportError(file + ": empty file (expected a header t[s],x[m],... and rows)");
  if (cols.front().values.empty()) throw ReportError(file + ": no data rows after the header");
  return cols;
}

Run ReadRun(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ReportError(dir.string() + ": no such run folder");
  Run run;
  run.dir = dir;
  const fs::path csv = dir / "timeseries.csv";
  run.columns = ParseCsv(ReadFile(csv, true), csv.string());
  const fs::path summary = dir / "summary.json";
  const std::string js = ReadFile(summary, true);
  try {
    run.summary = nlohmann::json::parse(js);
  } catch (const nlohmann::json::parse_error& e) {
    throw ReportError(summary.string() + ": invalid JSON: " + e.what());
  }
  if (!run.summary.is_object()) throw ReportError(summary.string() + ": expected a JSON object");
  run.scenario_text = ReadFile(dir / "scenario.toml", false);
  return run;
}

std::vector<std::size_t> MinMaxDecimate(std::span<const double> v, std::size_t max_points) {
  const std::size_t n = v.size();
  std::vector<std::size_t> idx;
  if (n <= std::max<std::size_t>(max_points, 4)) {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    return idx;
  }
  const std::size_t buckets = std::max<std::size_t>((max_points - 2) / 2, 1);
  idx.reserve(2 * buckets + 2);
  idx.push_back(0);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = 1 + b * (n - 2) / buckets;
    const std::size_t hi = 1 + (b + 1) * (n - 2) / buckets;  // exclusive
    std::size_t imin = lo, imax = lo;
    bool any = false;
    for (std::size_t i = lo; i < hi; ++i) {
      if (std::isnan(v[i])) continue;
      if (!any) {
        imin = imax = i;
        any = true;
      } else {
        if (v[i] < v[imin]) imin = i;
        if (v[i] > v[imax]) imax = i;
      }
    }
    if (!any) {
      idx.push_back(lo);  // a NaN stays visible as a gap
      continue;
    }
    const std::size_t a = std::min(imin, imax), c = std::max(imin, imax);
    idx.push_back(a);
    if (c != a) idx.push_back(c);
  }
  idx.push_back(n - 1);
  return idx;
}

nlohmann::json ReportData(const std::vector<Run>& runs, const ReportOptions& opt) {
  nlohmann::json data = DisplayRulesJson();
  data["schema_version"] = kPageSchemaVersion;
  data["title"] = opt.title;
  data["generator"] = "twip 0.1.0";
  data["max_points"] = opt.max_points;
  data["runs"] = nlohmann::json::array();
  for (const Run& run : runs) {
    nlohmann::json r;
    r["label"] = run.label;
    r["dir"] = run.dir.string();
    r["rows"] = run.rows();
    r["summary"] = run.summary;
    r["scenario_toml"] = run.scenario_text;
    const std::vector<double>& t = run.columns.front().values;
    // Each column keeps its own points (MinMaxDecimate); their times are stored once per run, in
    // "t" at the union of the kept indices, and each column has "i": the positions of its points
    // in that union, delta-encoded (small numbers: a short page).
    std::vector<std::vector<std::size_t>> kept;
    std::vector<std::size_t> all;
    for (std::size_t c = 1; c < run.columns.size(); ++c) {
      kept.push_back(MinMaxDecimate(run.columns[c].values, opt.max_points));
      all.insert(all.end(), kept.back().begin(), kept.back().end());
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    r["t"] = RoundedValues(t, all, 10);
    nlohmann::json cols = nlohmann::json::array();
    for (std::size_t c = 1; c < run.columns.size(); ++c) {
      const Column& col = run.columns[c];
      const auto& idx = kept[c - 1];
      nlohmann::json pos = nlohmann::json::array();
      std::size_t prev = 0;
      for (std::size_t i : idx) {
        const auto p =
            static_cast<std::size_t>(std::lower_bound(all.begin(), all.end(), i) - all.begin());
        pos.push_back(p - prev);
        prev = p;
      }
      cols.push_back({{"name", col.name},
                      {"unit", col.unit},
                      {"group", GroupOf(col.name)},
                      {"description", std::string(DescriptionOf(col.name))},
                      {"n_full", col.values.size()},
                      {"n_shown", idx.size()},
                      {"i", std::move(pos)},
                      {"v", RoundedValues(col.values, idx, 7)}});
    }
    r["columns"] = std::move(cols);
    // The animation and phase-portrait track: every stride-th sample and the last.
    const std::size_t n = run.rows();
    const std::size_t frames = std::max<std::size_t>(opt.max_frames, 2);
    const std::size_t stride = n <= frames ? 1 : (n - 1 + frames - 2) / (frames - 1);
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < n; i += stride) idx.push_back(i);
    if (idx.back() != n - 1) idx.push_back(n - 1);
    nlohmann::json track = {{"n_full", n},
                            {"n_shown", idx.size()},
                            {"stride", stride},
                            {"t", RoundedValues(t, idx, 10)}};
    for (const char* name : {"x", "y", "theta", "gamma", "phi1", "phi2", "u", "x_dot", "y_dot",
                             "theta_dot", "gamma_dot", "E_total"}) {
      if (const Column* col = run.Find(name)) track[name] = RoundedValues(col->values, idx, 7);
    }
    r["track"] = std::move(track);
    data["runs"].push_back(std::move(r));
  }
  return data;
}

std::string EscapeHtml(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string BuildPageHtml(const nlohmann::json& data, const std::string& title) {
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string html;
  html.reserve(json.size() + kBundleJsSize + kBundleCssSize + 1024);
  html +=
      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"twip 0.1.0\">\n<title>";
  html += EscapeHtml(title);
  html += "</title>\n<style>\n";
  html.append(kBundleCss, kBundleCssSize);
  html +=
      "\n</style>\n</head>\n<body>\n<div id=\"app\"><noscript>This report needs "
      "JavaScript.</noscript></div>\n"
      "<script type=\"application/json\" id=\"twip-data\">";
  html += ScriptSafe(json);
  html += "</script>\n<script>\n";
  html.append(kBundleJs, kBundleJsSize);
  html += "\n</script>\n</body>\n</html>\n";
  return html;
}

std::string BuildReportHtml(const std::vector<Run>& runs, const ReportOptions& options) {
  ReportOptions opt = options;
  if (opt.title.empty()) {
    std::vector<std::string> names;
    for (const Run& r : runs) {
      const std::string n = StringAt(r.summary, "scenario", "name");
      if (!n.empty() && std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
    opt.title = "twip report";
    for (std::size_t i = 0; i < names.size(); ++i) opt.title += (i ? ", " : ": ") + names[i];
  }
  return BuildPageHtml(ReportData(runs, opt), opt.title);
}

std::filesystem::path DefaultReportPath(const std::vector<std::filesystem::path>& dirs) {
  if (dirs.size() == 1) return dirs.front() / "report.html";
  std::filesystem::path first = dirs.front().lexically_normal();
  if (!first.has_filename()) first = first.parent_path();  // "dir/" -> "dir"
  return first.parent_path() / "report.html";
}

std::vector<Run> ReadRuns(const std::vector<std::filesystem::path>& dirs) {
  if (dirs.empty()) throw ReportError("no run folder given");
  std::vector<Run> runs;
  for (const auto& d : dirs) runs.push_back(ReadRun(d));
  // Labels: "name (variant)", or the folder when those repeat.
  std::map<std::string, int> count;
  for (Run& r : runs) {
    const std::string name = StringAt(r.summary, "scenario", "name");
    const std::string variant = StringAt(r.summary, "scenario", "variant");
    r.label = name.empty() ? r.dir.filename().string()
                           : name + (variant.empty() ? "" : " (" + variant + ")");
    ++count[r.label];
  }
  for (Run& r : runs)
    if (count[r.label] > 1) r.label = r.dir.lexically_normal().string();
  return runs;
}

void WriteReport(const std::vector<Run>& runs, const std::filesystem::path& out,
                 const ReportOptions& options) {
  io::WriteFileAtomically(out, BuildReportHtml(runs, options));
}

void WriteReport(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                 const ReportOptions& options) {
  WriteReport(ReadRuns(dirs), out, options);
}

namespace {
// Rounds to `digits` significant digits, so that the JSON (shortest round-trip form) is short.
double Round(double v, int digits) {
  if (!std::isfinite(v)) return v;
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  double out = v;
  std::from_chars(buf, r.ptr, out);
  return out;
}

}  // namespace

nlohmann::json RoundedValues(const std::vector<double>& v, const std::vector<std::size_t>& idx,
                             int digits) {
  nlohmann::json a = nlohmann::json::array();
  a.get_ref<nlohmann::json::array_t&>().reserve(idx.size());
  for (std::size_t i : idx) {
    const double x = v[i];
    a.push_back(std::isfinite(x) ? nlohmann::json(Round(x, digits)) : nlohmann::json());
  }
  return a;
}

}  // namespace twip::report
