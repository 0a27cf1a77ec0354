// Text helpers shared by every reader and writer: the one shortest round-trip number format,
// the one TOML string quoting, trimming, joining, and "did you mean" suggestions.
#pragma once

#include <complex>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace twip::common {

/// The shortest text that reads back as exactly v ("0.1", "1e-10", "100", "inf", "-nan").
std::string FormatShortest(double v);
/// v to `digits` significant digits, as printf's "%.*g" writes it ("inf", "nan" as they are).
std::string FormatSignificant(double v, int digits);
/// Appends FormatShortest(v) to out without a temporary string (CSV writers).
void AppendShortest(std::string& out, double v);
/// As FormatShortest, but always a TOML float: "100.0" for 100, "inf" and "nan" as they are.
std::string FormatTomlFloat(double v);
/// A TOML basic string: quotes, backslashes and control characters escaped.
std::string QuoteToml(std::string_view s);
/// A complex number as "re+imj" / "re-imj", or "re" when the imaginary part is 0: the parts in
/// shortest round-trip form, or with `digits` > 0 to that many significant digits; `spaced`
/// writes "re + imj" (tables).
std::string FormatComplex(std::complex<double> z, int digits = 0, bool spaced = false);

/// s without leading and trailing spaces, tabs, CR and LF.
std::string_view Trim(std::string_view s);
/// "a, b, c" or, with last_sep " or ", "a, b or c".
std::string Join(std::span<const std::string_view> items, std::string_view last_sep = ", ");
/// Levenshtein distance.
int EditDistance(std::string_view a, std::string_view b);
/// "; did you mean 'x'?" for the closest candidate within edit distance 2, else "".
std::string Suggest(std::string_view word, std::span<const std::string_view> candidates);
/// A plain decimal number, the whole text (leading '+' allowed); nullopt otherwise.
std::optional<double> ParseDouble(std::string_view s);
/// "a", "a+bj", "a-bj", "bj" (also with i) as a complex number; nullopt for other text.
std::optional<std::complex<double>> ParseComplex(std::string_view text);
/// Value of "[-][NUMBER*]pi[/NUMBER]" (spaces allowed between the parts), e.g. "pi/5",
/// "-3*pi/4", "0.5*pi"; nullopt if the text has another form or gives a non-finite value.
/// Computed as (NUMBER*pi)/NUMBER, so "pi/5" == M_PI/5 exactly.
std::optional<double> ParsePiExpression(std::string_view text);

}  // namespace twip::common
