#include "series_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <string_view>
#include <vector>

#include "twip/common/csv.hpp"
#include "twip/common/text.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip::scenario::detail {

using common::FormatShortest;
using common::ParseDouble;
using common::Trim;

// The t,CH1,CH2 CSV of a series input (tau1, tau2 or V1, V2). Errors name the CSV file and line.
void LoadSeries(const std::filesystem::path& path, const std::string& display,
                InputQuantity quantity, sim::InputSignal& in) {
  const auto fail = [&](int line, const std::string& message) {
    throw ScenarioError(display, line, "input.file", message);
  };
  const std::string what = std::string(InputQuantityName(quantity)) + " series";
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(0, "cannot read the " + what + ": " + std::string(std::strerror(errno)));
  const InputChannelNames ch = InputChannels(quantity);
  const std::string_view columns[] = {"t", ch.ch1, ch.ch2};
  const std::string header_text = "t," + std::string(ch.ch1) + "," + std::string(ch.ch2);
  const std::string unit = "[" + std::string(ch.unit) + "]";
  std::string raw;
  int line = 0;
  bool header = false;
  while (std::getline(f, raw)) {
    ++line;
    const std::string_view text = Trim(raw);
    if (text.empty() || text.front() == '#') continue;
    std::vector<std::string_view> cells;
    common::SplitCsvCells(text, cells);
    if (!header) {
      bool ok = cells.size() == 3;
      for (std::size_t i = 0; ok && i < 3; ++i) {
        const std::optional<common::CsvHeaderCell> h = common::ParseCsvHeaderCell(cells[i]);
        ok = h && h->name == columns[i];
      }
      if (!ok) {
        fail(line, "header must be '" + header_text + "' (units in brackets allowed, e.g. 't[s]," +
                       std::string(ch.ch1) + unit + "," + std::string(ch.ch2) + unit +
                       "'), found '" + std::string(text) + "'");
      }
      header = true;
      continue;
    }
    if (cells.size() != 3) {
      fail(line, "expected 3 values (" + header_text + "), found " + std::to_string(cells.size()));
    }
    double v[3];
    for (int i = 0; i < 3; ++i) {
      const std::optional<double> d = ParseDouble(cells[i]);
      if (!d) {
        fail(line, std::string(columns[i]) + ": not a number: '" + std::string(cells[i]) + "'");
      }
      if (!std::isfinite(*d)) {
        fail(line, std::string(columns[i]) + ": must be finite, got " + std::string(cells[i]));
      }
      v[i] = *d;
    }
    if (!in.times.empty() && !(v[0] > in.times.back())) {
      fail(line, "t must be strictly increasing: " + FormatShortest(v[0]) + " after " +
                     FormatShortest(in.times.back()));
    }
    in.times.push_back(v[0]);
    in.series1.push_back(v[1]);
    in.series2.push_back(v[2]);
  }
  if (!header) {
    fail(0, "empty file: expected a header '" + header_text + "' and at least one row");
  }
  if (in.times.empty()) fail(line, "no data rows after the header");
}

}  // namespace twip::scenario::detail
