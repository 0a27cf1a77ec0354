// One field list per spec struct, read by every consumer: the scenario reader and writer, --set
// and its "did you mean", validation, the generated scenario reference and the Python bindings.
//
// A spec struct S publishes its fields with a free function template in its own header,
//   template <class V> void VisitFields(S& s, V& v);
// which calls, for each field in document order, one of the visitor's methods below with a
// FieldInfo and a reference to the member. A visitor is any type with these methods:
//   v.Number(info, double&)                       a real number (TOML integer or float)
//   v.OptionalNumber(info, std::optional<double>&, std::optional<double> effective)
//                                                 absent means "the default", which is `effective`
//                                                 (nullopt: no value, e.g. no pitch limit)
//   v.Integer(info, int&) / v.Integer(info, std::uint64_t&)
//   v.Bool(info, bool&)
//   v.Choice(info, E&)                            an enum whose values are 0..n-1 in the order of
//                                                 info.choices (its names in files)
//   v.Numbers(info, std::vector<double>&, const std::vector<double>& effective)
//                                                 an array; empty means `effective`
//   v.Complexes(info, std::vector<std::complex<double>>&)    numbers or strings like "-3+2j"
//   v.Points(info, std::vector<std::pair<double, double>>&)  [[x, y], ...]
//   v.When(bool condition, std::string_view what, body)      fields that apply only in some
//                                                 configurations ("type = lqr"): body() visits
//                                                 them; a visitor that lists every field always
//                                                 calls it, the others only when `condition` holds
//   v.Group(prefix, std::optional<T>&, visit)     an optional sub-struct whose keys share a prefix
//                                                 ("push_"): present when any of its keys is
//   v.Section(name, visit)                        (VisitSections only) one table of a document
// A reader writes the references, a writer and a validator only read them (they are handed a
// copy or a const_cast of a const spec, and never write through it).
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace twip::common {

/// What a number field must satisfy (beyond its type).
enum class Bound {
  kAny,          ///< anything, infinity and NaN included (checked elsewhere, e.g. Validate(Params))
  kFinite,       ///< a finite number
  kPositive,     ///< finite and > 0
  kNonNegative,  ///< finite and >= 0
  kRange,        ///< finite and within [lo, hi] (ends open when lo_open / hi_open)
};

/// The description of one field: its key in files, unit, meaning and constraints.
struct FieldInfo {
  std::string_view key;   ///< the name in the file's table and in --set, e.g. "imu_rate"
  std::string_view unit;  ///< SI unit ("s", "rad/s", "N*m"), "1" dimensionless, "" none
  std::string_view doc;   ///< one line of meaning
  Bound bound = Bound::kFinite;
  double lo = -std::numeric_limits<double>::infinity();  ///< kRange
  double hi = std::numeric_limits<double>::infinity();   ///< kRange
  bool lo_open = false, hi_open = false;                 ///< kRange: ends excluded
  /// kRange: how the message states the range, e.g. "must be in (0, pi] rad"; empty: generated.
  std::string_view range_text;
  /// +infinity is the field's "none" (no limit): the default, not written to files, never a
  /// violation of the bound.
  bool infinity_is_none = false;
  bool angle = false;              ///< also accepts strings like "pi/5" (angles and their rates)
  bool required = false;           ///< a file must give it (the spec's default is only for code)
  std::string_view required_text;  ///< what the missing message says the value is
  std::span<const std::string_view> choices;  ///< Choice: the names, in enum order
  std::string_view choice_what;  ///< Choice: what the names name, e.g. "controller type"
  /// How the default follows from other fields when it is not a constant ("output_step",
  /// "the robot's h"); empty: the default is the value of a default-constructed spec.
  std::string_view default_text;
  /// Choice: the other fields of the table depend on this one (their When() conditions read it),
  /// so a reader reads it first and names it when a key is "not used by" its value.
  bool discriminator = false;
};

/// Whether visitor V writes the fields it visits (a reader: `static constexpr bool kWrites =
/// true`). Fields kept in another form than the file's (a 3-vector given as one number) copy the
/// visited value back only for such visitors.
template <class V>
constexpr bool WritesFields() {
  if constexpr (requires { V::kWrites; }) return V::kWrites;
  return false;
}
template <class V>
inline constexpr bool kWritesFields = WritesFields<V>();

/// The message for a number that violates info's bound, or "" when it satisfies it. Formats as
/// the scenario reader always has: "must be > 0 (got -1)", "must be a finite number (got inf)".
std::string CheckNumber(const FieldInfo& info, double v);

/// Integers: the message for a value outside [lo, hi] of info (kRange, kPositive,
/// kNonNegative), or "".
std::string CheckInteger(const FieldInfo& info, long long v);

/// The enum value of `name` among info.choices, or -1.
int ChoiceIndex(const FieldInfo& info, std::string_view name);

/// "unknown controller type 'x' (expected smc, lqr, dlqr, place or pid); did you mean 'lqr'?"
std::string UnknownChoiceMessage(const FieldInfo& info, std::string_view name);

}  // namespace twip::common
