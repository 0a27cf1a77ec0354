#include "twip/report/page.hpp"

#include <cmath>
#include <cstdio>

#include "twip/common/text.hpp"

namespace twip::report {
namespace {

nlohmann::json TableJson(const Table& t) {
  return {{"title", t.title},
          {"headers", t.headers},
          {"rows", t.rows},
          {"verdict_column", t.verdict_column}};
}

nlohmann::json BlockJson(const Block& b, bool with_data, std::size_t max_points) {
  nlohmann::json figs = nlohmann::json::array(), tables = nlohmann::json::array();
  for (const Figure& f : b.figures) {
    if (with_data) {
      figs.push_back(FigureJson(f, max_points));
    } else {
      figs.push_back({{"id", f.id}, {"title", f.title}, {"series", f.series.size()}});
    }
  }
  for (const Table& t : b.tables) tables.push_back(TableJson(t));
  return {{"title", b.title}, {"text", b.text}, {"figures", figs}, {"tables", tables}};
}

}  // namespace

std::span<const char* const> VerdictWords() {
  static constexpr const char* kWords[] = {kReproduced, kDiffers, kNotReproduced};
  return kWords;
}

std::string Significant(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return common::FormatSignificant(v, digits);
}

nlohmann::json PageJson(const Page& page, bool with_data, std::size_t max_points) {
  nlohmann::json exps = nlohmann::json::array();
  for (const Experiment& e : page.experiments) {
    nlohmann::json blocks = nlohmann::json::array();
    for (const Block& b : e.blocks) blocks.push_back(BlockJson(b, with_data, max_points));
    exps.push_back({{"id", e.id},
                    {"title", e.title},
                    {"text", e.text},
                    {"runs", e.runs},
                    {"view3d", e.view3d},
                    {"blocks", blocks}});
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const Run& r : page.runs) runs.push_back({{"label", r.label}, {"dir", r.dir.string()}});
  return {{"id", page.id},           {"title", page.title},      {"source", page.source},
          {"command", page.command}, {"text", page.text},        {"experiments", exps},
          {"run_folders", runs},     {"measured", page.measured}};
}

std::string BuildBlocksPageHtml(const Page& page) {
  ReportOptions ropt;
  ropt.title = page.title;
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
  const auto words = VerdictWords();
  data["verdict_words"] = std::vector<std::string>(words.begin(), words.end());
  return BuildPageHtml(data, page.title);
}

}  // namespace twip::report
