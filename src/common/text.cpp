#include "twip/common/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <system_error>
#include <vector>

namespace twip::common {

std::string FormatShortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string FormatSignificant(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

void AppendShortest(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string FormatTomlFloat(double v) {
  std::string s = FormatShortest(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string QuoteToml(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string FormatComplex(std::complex<double> z, int digits, bool spaced) {
  const auto num = [digits](double v) {
    return digits > 0 ? FormatSignificant(v, digits) : FormatShortest(v);
  };
  std::string t = num(z.real());
  if (z.imag() != 0) {
    const bool minus = !(z.imag() > 0);
    t += spaced ? (minus ? " - " : " + ") : (minus ? "-" : "+");
    t += num(std::abs(z.imag())) + "j";
  }
  return t;
}

std::string_view Trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::string Join(std::span<const std::string_view> items, std::string_view last_sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? last_sep : std::string_view(", ");
    out += items[i];
  }
  return out;
}

int EditDistance(std::string_view a, std::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string Suggest(std::string_view word, std::span<const std::string_view> candidates) {
  int best = 3;
  std::string_view pick;
  for (std::string_view c : candidates) {
    const int d = EditDistance(word, c);
    if (d < best) best = d, pick = c;
  }
  return pick.empty() ? std::string() : "; did you mean '" + std::string(pick) + "'?";
}

std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::complex<double>> ParseComplex(std::string_view text) {
  std::string t;
  for (char c : text)
    if (c != ' ') t += c;
  if (t.empty()) return std::nullopt;
  if (t.back() != 'j' && t.back() != 'i') {
    const auto v = ParseDouble(t);
    return v ? std::optional<std::complex<double>>(*v) : std::nullopt;
  }
  t.pop_back();
  std::size_t split = std::string::npos;
  for (std::size_t k = t.size(); k-- > 1;) {
    if ((t[k] == '+' || t[k] == '-') && t[k - 1] != 'e' && t[k - 1] != 'E') {
      split = k;
      break;
    }
  }
  const std::string re = split == std::string::npos ? "0" : t.substr(0, split);
  std::string im = split == std::string::npos ? t : t.substr(split);
  if (im == "+" || im == "-" || im.empty()) im += "1";
  const auto r = ParseDouble(re), i = ParseDouble(im);
  if (!r || !i) return std::nullopt;
  return std::complex<double>(*r, *i);
}

std::optional<double> ParsePiExpression(std::string_view text) {
  std::string_view s = Trim(text);
  double sign = 1;
  if (!s.empty() && s.front() == '-') sign = -1, s = Trim(s.substr(1));
  double factor = 1;
  if (const std::size_t star = s.find('*'); star != std::string_view::npos) {
    const std::string_view ft = Trim(s.substr(0, star));
    const std::optional<double> f = ParseDouble(ft);
    if (!f || !std::isfinite(*f) || ft.front() == '+' || ft.front() == '-') return std::nullopt;
    factor = *f;
    s = Trim(s.substr(star + 1));
  }
  if (s.substr(0, 2) != "pi") return std::nullopt;
  s = Trim(s.substr(2));
  double divisor = 1;
  if (!s.empty()) {
    if (s.front() != '/') return std::nullopt;
    const std::string_view d = Trim(s.substr(1));
    const std::optional<double> v = ParseDouble(d);
    // A finite, nonzero divisor: "pi/inf" is not 0, "pi/0" not infinite.
    if (!v || !std::isfinite(*v) || d.front() == '+' || d.front() == '-' || *v == 0)
      return std::nullopt;
    divisor = *v;
  }
  // (k*pi)/d in this order: "pi/5" gives exactly M_PI/5 and "-3*pi/4" exactly -3*M_PI/4.
  const double value = sign * (factor * std::numbers::pi) / divisor;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace twip::common
