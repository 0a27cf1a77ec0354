// The page model of the reproduction and region-of-attraction reports: experiments made of
// blocks, each block figures (figures.hpp) beside tables. src/report/web/src/reproduce.js draws
// it.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "twip/report/figures.hpp"
#include "twip/report/report.hpp"

namespace twip::report {

/// The verdict words of claim tables, best first (the page styles them in this order).
inline constexpr const char* kReproduced = "reproduced";
inline constexpr const char* kDiffers = "differs";
inline constexpr const char* kNotReproduced = "not reproduced";

/// kReproduced, kDiffers, kNotReproduced.
std::span<const char* const> VerdictWords();

struct Table {
  std::string title;
  std::vector<std::string> headers;
  std::vector<std::vector<std::string>> rows;
  int verdict_column = -1;  ///< the column holding a verdict (VerdictWords()), or -1
};

struct Block {
  std::string title, text;
  std::vector<Figure> figures;
  std::vector<Table> tables;
};

struct Experiment {
  std::string id, title, text;
  std::vector<int> runs;  ///< indices into Page::runs
  bool view3d = false;
  std::vector<Block> blocks;
};

struct Page {
  std::string id, title, source, command, text;
  std::vector<Experiment> experiments;
  std::vector<Run> runs;
  nlohmann::json measured = nlohmann::json::object();
};

/// v to `digits` significant digits ("%.*g"), "n/a" for NaN, "inf"/"-inf": table cells.
std::string Significant(double v, int digits = 4);

/// The page as JSON: with_data includes the figures' points (at most max_points per series),
/// without it only their ids and titles (for the JSON files next to the page).
nlohmann::json PageJson(const Page& page, bool with_data, std::size_t max_points);

/// The self-contained HTML page of `page` (the report front end, the figures' data embedded,
/// under "reproduction" beside ReportData of the page's runs and "verdict_words").
std::string BuildBlocksPageHtml(const Page& page);

}  // namespace twip::report
