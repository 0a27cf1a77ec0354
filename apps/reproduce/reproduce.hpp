// `twip reproduce NAME`: runs every experiment of a paper, writes the run folders, a JSON of the
// measured values with a verdict per claim, and one self-contained HTML report whose figures sit
// beside tables of claim, paper value, measured value, verdict and explanation.
//   ghaffari2015: Ghaffari, Shariati, Shamekhi (2015) — Table 6 open loop (Figs. 4-6), the
//                 energies of Section 2.4, the closed loop of Section 3.4 (Figs. 7-10).
//   appendix-a:   the appendix's transfer functions (A45)-(A47) beside twip's, poles and zeros,
//                 frequency and step responses.
// The experiments are apps/reproduce/ghaffari2015.cpp and appendix_a.cpp; the papers' printed
// numbers, claims and tolerances apps/reproduce/data/*.toml. See docs/reproduce.md.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "report_model.hpp"  // the verdict words kReproduced, kDiffers, kNotReproduced

namespace twip::reproduce {

/// The reproductions twip knows: "ghaffari2015", "appendix-a".
std::span<const char* const> ReproductionNames();

/// results/reproduce-NAME
std::filesystem::path DefaultReproductionDir(std::string_view name);

struct ReproduceOptions {
  std::filesystem::path out_dir;      ///< empty: DefaultReproductionDir(name)
  std::filesystem::path figures_dir;  ///< non-empty: also each figure as SVG and PNG there
};

struct ReproductionResult {
  std::filesystem::path dir;                   ///< the output folder
  std::filesystem::path report;                ///< DIR/report.html
  std::vector<std::filesystem::path> figures;  ///< with figures_dir: the SVG and PNG files
  std::size_t figure_count = 0;                ///< figures written (each as SVG and PNG)
  nlohmann::json json;                         ///< what DIR/reproduction.json holds
  std::string text;                            ///< the summary `twip reproduce` prints
  int verdicts[3] = {0, 0, 0};                 ///< rows reproduced, differs, not reproduced
};

/// Runs the reproduction `name` and writes DIR/report.html, DIR/reproduction.json and the run
/// folders (ghaffari2015) or the linear-analysis files (appendix-a). Throws ReportError for an
/// unknown name, std::runtime_error when a file cannot be written.
ReproductionResult Reproduce(std::string_view name, const ReproduceOptions& options);

/// True when `value` rounded to `digits` significant digits gives `printed` (read as the paper
/// prints it, also to `digits` digits): |value - printed| <= half a unit in the last printed digit.
bool MatchesPrinted(double printed, double value, int digits = 4);

}  // namespace twip::reproduce
