// One swept parameter's value in one run, and its text in a --set override and in runs.csv.
#pragma once

#include <cstdint>
#include <string>

namespace twip::sweep {

/// One parameter's value in one run: `kind` says which of f, i, s, b holds it.
struct Value {
  enum class Kind { kFloat, kInteger, kString, kBool };
  Kind kind = Kind::kFloat;
  double f = 0;
  std::int64_t i = 0;
  std::string s;
  bool b = false;

  static Value Float(double v) { return {Kind::kFloat, v, 0, {}, false}; }
  static Value Integer(std::int64_t v) { return {Kind::kInteger, 0, v, {}, false}; }
  static Value String(std::string v) { return {Kind::kString, 0, 0, std::move(v), false}; }
  static Value Bool(bool v) { return {Kind::kBool, 0, 0, {}, v}; }
  bool operator==(const Value&) const = default;
};

/// The value as a TOML value: floats in shortest round-trip form ("nan", "inf", "-inf" when not
/// finite), integers as integers, strings quoted (common::QuoteToml), booleans true/false.
std::string TomlText(const Value& v);
/// The value as a CSV field: numbers as in TomlText, strings as they are, quoted (with doubled
/// quotes) when they contain a comma, a quote or a line break.
std::string CsvText(const Value& v);

}  // namespace twip::sweep
