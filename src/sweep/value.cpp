#include "twip/sweep/value.hpp"

#include <cmath>

#include "twip/common/text.hpp"

namespace twip::sweep {

std::string TomlText(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kFloat: {
      if (std::isnan(v.f)) return "nan";
      if (std::isinf(v.f)) return v.f > 0 ? "inf" : "-inf";
      return common::FormatShortest(v.f);
    }
    case Value::Kind::kInteger:
      return std::to_string(v.i);
    case Value::Kind::kString:
      return common::QuoteToml(v.s);
    case Value::Kind::kBool:
      return v.b ? "true" : "false";
  }
  return {};
}

std::string CsvText(const Value& v) {
  if (v.kind != Value::Kind::kString) return TomlText(v);
  if (v.s.find_first_of(",\"\n\r") == std::string::npos) return v.s;
  std::string out = "\"";
  for (const char c : v.s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace twip::sweep
