#include "twip/common/fields.hpp"

#include "twip/common/text.hpp"

namespace twip::common {
namespace {

// range_text with "{}" replaced by the value.
std::string RangeMessage(const FieldInfo& info, const std::string& value) {
  std::string t(info.range_text);
  if (t.empty()) {
    t = "must be in ";
    t += info.lo_open ? "(" : "[";
    t += FormatShortest(info.lo) + ", " + FormatShortest(info.hi);
    t += info.hi_open ? ")" : "]";
    t += " (got {})";
  }
  if (const std::size_t at = t.find("{}"); at != std::string::npos) t.replace(at, 2, value);
  return t;
}

}  // namespace

std::string CheckNumber(const FieldInfo& info, double v) {
  if (info.bound == Bound::kAny) return {};
  if (info.infinity_is_none && v == std::numeric_limits<double>::infinity()) return {};
  const std::string got = FormatShortest(v);
  if (!std::isfinite(v)) return "must be a finite number (got " + got + ")";
  switch (info.bound) {
    case Bound::kAny:
    case Bound::kFinite:
      return {};
    case Bound::kPositive:
      return v > 0 ? std::string() : "must be > 0 (got " + got + ")";
    case Bound::kNonNegative:
      return v >= 0 ? std::string() : "must be >= 0 (got " + got + ")";
    case Bound::kRange: {
      const bool low = info.lo_open ? !(v > info.lo) : !(v >= info.lo);
      const bool high = info.hi_open ? !(v < info.hi) : !(v <= info.hi);
      // A range from a closed 0 reads as the non-negative bound below, as every duration does.
      if (low && info.lo == 0 && !info.lo_open) return "must be >= 0 (got " + got + ")";
      return low || high ? RangeMessage(info, got) : std::string();
    }
  }
  return {};
}

std::string CheckInteger(const FieldInfo& info, long long v) {
  bool bad = false;
  switch (info.bound) {
    case Bound::kPositive:
      bad = v <= 0;
      break;
    case Bound::kNonNegative:
      bad = v < 0;
      break;
    case Bound::kRange:
      bad = static_cast<double>(v) < info.lo || static_cast<double>(v) > info.hi;
      break;
    default:
      break;
  }
  if (!bad) return {};
  return std::string(info.range_text) + ", found integer " + std::to_string(v);
}

int ChoiceIndex(const FieldInfo& info, std::string_view name) {
  for (std::size_t i = 0; i < info.choices.size(); ++i)
    if (info.choices[i] == name) return static_cast<int>(i);
  return -1;
}

std::string UnknownChoiceMessage(const FieldInfo& info, std::string_view name) {
  return "unknown " + std::string(info.choice_what) + " '" + std::string(name) + "' (expected " +
         Join(info.choices, " or ") + ")" + Suggest(name, info.choices);
}

}  // namespace twip::common
