#include "twip/common/csv.hpp"

#include "twip/common/text.hpp"

namespace twip::common {

void SplitCsvCells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

std::optional<CsvHeaderCell> ParseCsvHeaderCell(std::string_view cell) {
  const std::size_t open = cell.find('[');
  if (open == std::string_view::npos) return CsvHeaderCell{Trim(cell), {}};
  if (cell.back() != ']') return std::nullopt;
  return CsvHeaderCell{Trim(cell.substr(0, open)), cell.substr(open + 1, cell.size() - open - 2)};
}

}  // namespace twip::common
