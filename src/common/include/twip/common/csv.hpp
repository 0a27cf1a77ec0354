// The CSV of twip's time series: comma-separated cells, a header of "name[unit]" cells. One
// reading of it for the series inputs of scenarios and the run folders the report reads.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace twip::common {

/// The comma-separated cells of one CSV line, each without surrounding blanks, into `cells`.
void SplitCsvCells(std::string_view line, std::vector<std::string_view>& cells);

/// A header cell "name[unit]" or "name": the name (without surrounding blanks) and the unit
/// between the brackets ("" without brackets).
struct CsvHeaderCell {
  std::string_view name, unit;
};
/// std::nullopt when the cell opens a bracket that does not close at its end.
std::optional<CsvHeaderCell> ParseCsvHeaderCell(std::string_view cell);

}  // namespace twip::common
