#include "reproduce/reproduce.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "claims.hpp"
#include "papers.hpp"
#include "twip/io/output.hpp"

namespace twip::reproduce {
namespace {

// The console summary: per block its claims with their verdicts; a non-reproduced claim with
// its explanation, a coefficient row with its printed and twip's values.
std::string PageText(const Page& page) {
  std::ostringstream os;
  os << page.title << "\n";
  for (const Experiment& e : page.experiments) {
    os << "\n== " << e.title << "\n";
    for (const Block& b : e.blocks) {
      os << "-- " << b.title << "\n";
      if (!b.text.empty() && page.id == "appendix-a") {
        std::istringstream lines(b.text);
        for (std::string l; std::getline(lines, l);) os << "   " << l << "\n";
      }
      for (const Table& t : b.tables) {
        if (t.verdict_column < 0) continue;
        const bool claims = t.headers.size() == 5 && t.headers[0] == "claim";
        for (const auto& r : t.rows) {
          const std::string& v = r[t.verdict_column];
          os << "   [" << v << "] " << r[0] << ": ";
          if (claims) {
            os << r[2] << " (paper: " << r[1] << ")";
            if (!r[4].empty() && v != kReproduced) os << "\n      " << r[4];
          } else {
            os << "printed " << r[1] << ", twip " << r[2];
            if (r[3] != "—") os << " (" << r[3] << ")";
          }
          os << "\n";
        }
      }
    }
  }
  return os.str();
}

std::vector<Figure> FiguresOf(const Page& page) {
  std::vector<Figure> figs;
  for (const Experiment& e : page.experiments)
    for (const Block& b : e.blocks) figs.insert(figs.end(), b.figures.begin(), b.figures.end());
  return figs;
}

}  // namespace

std::span<const char* const> ReproductionNames() {
  static constexpr const char* kNames[] = {"ghaffari2015", "appendix-a"};
  return kNames;
}

std::filesystem::path DefaultReproductionDir(std::string_view name) {
  return std::filesystem::path("results") / ("reproduce-" + std::string(name));
}

bool MatchesPrinted(double printed, double value, int digits) {
  if (!std::isfinite(printed) || !std::isfinite(value)) return false;
  if (printed == 0) return value == 0;
  const double unit = std::pow(10.0, std::floor(std::log10(std::abs(printed))) - (digits - 1));
  return std::abs(value - printed) <= 0.5 * unit * (1 + 1e-9);
}

ReproductionResult Reproduce(std::string_view name, const ReproduceOptions& options) {
  const auto names = ReproductionNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string known;
    for (const char* n : names) known += std::string(known.empty() ? "" : ", ") + n;
    throw ReportError("unknown reproduction '" + std::string(name) + "' (known: " + known + ")");
  }
  ReproductionResult res;
  res.dir = options.out_dir.empty() ? DefaultReproductionDir(name) : options.out_dir;
  const Page page = name == "ghaffari2015" ? Ghaffari2015(res.dir) : AppendixA(res.dir);
  const std::array<int, 3> counts = CountVerdicts(page);
  std::copy(counts.begin(), counts.end(), res.verdicts);

  res.json = PageJson(page, false, ReportOptions{}.max_points);
  res.json["verdicts"] = {{kReproduced, res.verdicts[0]},
                          {kDiffers, res.verdicts[1]},
                          {kNotReproduced, res.verdicts[2]}};
  // Files: figures first (they may fail on bad data), then the JSON, then the page.
  if (!options.figures_dir.empty()) {
    const std::vector<Figure> figs = FiguresOf(page);
    res.figures = WriteFigures(figs, options.figures_dir);
    res.figure_count = figs.size();
  }
  io::WriteFileAtomically(res.dir / "reproduction.json", res.json.dump(2) + "\n");
  res.report = res.dir / "report.html";
  io::WriteFileAtomically(res.report, BuildBlocksPageHtml(page));

  std::ostringstream os;
  os << PageText(page) << "\nverdicts: " << res.verdicts[0] << " reproduced, " << res.verdicts[1]
     << " differ, " << res.verdicts[2] << " not reproduced\n";
  res.text = os.str();
  return res;
}

}  // namespace twip::reproduce
