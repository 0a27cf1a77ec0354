// The claim tables of the reproductions and the papers' data their verdicts follow: each row a
// claim, where the paper makes it, what twip measured, the verdict and why. The data files
// (apps/reproduce/data/*.toml, embedded at build time) hold the printed numbers, the claims'
// texts and the tolerances; the experiments (ghaffari2015.cpp, appendix_a.cpp) measure and
// judge.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "report_model.hpp"

namespace twip::reproduce {

struct Claim {
  std::string claim, paper, measured, verdict, explanation;
};

/// A table of claims: columns claim, paper, measured (twip), verdict, explanation.
Table ClaimsTable(std::string title, const std::vector<Claim>& claims);

/// kReproduced when `holds`, else `otherwise`.
const char* Verdict(bool holds, const char* otherwise = kNotReproduced);

/// The rows of every table of the page with a verdict column, by verdict: reproduced, differs,
/// not reproduced.
std::array<int, 3> CountVerdicts(const Page& page);

/// A table cell: v to `digits` significant digits (Significant).
std::string G(double v, int digits = 4);
/// A table cell: a fraction in percent to `digits` significant digits ("1.2 %").
std::string Pct(double fraction, int digits = 2);

/// A number as printed: "−3.423e4" (the print's minus sign U+2212, or '-'), "473.8", "0".
/// Throws ReportError when the text is not a number.
double PrintedNumber(std::string_view text);

/// One paper's data file (TOML). Keys are dotted paths ("energies.kinetic",
/// "transfer_functions[1].output"); a key that is missing or of another type throws ReportError
/// naming the file and the key.
class PaperData {
 public:
  /// Parses `toml`, the text of `file`; throws ReportError on a syntax error.
  PaperData(std::string_view toml, std::string file);
  ~PaperData();
  PaperData(const PaperData&) = delete;
  PaperData& operator=(const PaperData&) = delete;

  double Number(std::string_view path) const;  ///< a float or an integer
  std::string Text(std::string_view path) const;
  std::vector<std::string> Texts(std::string_view path) const;  ///< an array of strings
  std::size_t Size(std::string_view path) const;                ///< the length of an array

  /// A tolerance of claim `key`: Number("claims.KEY.NAME").
  double Tolerance(std::string_view key, std::string_view name) const;
  /// The row of claim `key` (its claim and paper texts) with what twip measured, the verdict
  /// and why.
  Claim Judged(std::string_view key, std::string measured, const char* verdict,
               std::string why = "") const;
  /// The page of the paper: id, "twip reproduce ID", and [page] title, source and text.
  Page NewPage(std::string id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace twip::reproduce
