// Two visitors of the field lists (twip/common/fields.hpp) that every layer uses: the validator,
// which checks each field against its bound, and the lister, which collects every field of every
// configuration (for key lists, "did you mean", and the generated scenario reference).
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "twip/common/errors.hpp"
#include "twip/common/fields.hpp"

namespace twip::common {

/// Checks every visited field against its bound; errors are named prefix + key.
class FieldValidator {
 public:
  explicit FieldValidator(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  void Number(const FieldInfo& f, const double& x) { Add(f, CheckNumber(f, x)); }
  void OptionalNumber(const FieldInfo& f, const std::optional<double>& x,
                      const std::optional<double>&) {
    if (x) Add(f, CheckNumber(f, *x));
  }
  void Integer(const FieldInfo& f, const int& x) { Add(f, CheckInteger(f, x)); }
  void Integer(const FieldInfo& f, const std::uint64_t&) { (void)f; }
  void Bool(const FieldInfo&, const bool&) {}
  template <class E>
  void Choice(const FieldInfo& f, const E& x) {
    const auto i = static_cast<long long>(x);
    if (i < 0 || i >= static_cast<long long>(f.choices.size())) Add(f, "not a valid choice");
  }
  void Numbers(const FieldInfo& f, const std::vector<double>& x, const std::vector<double>&) {
    for (double v : x)
      if (!std::isfinite(v)) return Add(f, "entries must be finite numbers");
  }
  void Complexes(const FieldInfo& f, const std::vector<std::complex<double>>& x) {
    for (const auto& z : x)
      if (!std::isfinite(z.real()) || !std::isfinite(z.imag()))
        return Add(f, "entries must be finite numbers");
  }
  void Points(const FieldInfo& f, const std::vector<std::pair<double, double>>& x) {
    for (const auto& [a, b] : x)
      if (!std::isfinite(a) || !std::isfinite(b)) return Add(f, "points must be finite numbers");
  }
  template <class Fn>
  void When(bool condition, std::string_view, Fn&& body) {
    if (condition) body();
  }
  template <class T, class Fn>
  void Group(std::string_view, std::optional<T>& group, Fn&& visit) {
    if (group) visit(*group);
  }
  template <class Fn>
  void Section(std::string_view name, Fn&& visit) {
    const std::string outer = prefix_;
    prefix_ = std::string(name) + ".";
    visit(*this);
    prefix_ = outer;
  }

  std::vector<FieldError>& errors() { return errors_; }

 private:
  void Add(const FieldInfo& f, std::string message) {
    if (!message.empty()) errors_.push_back({prefix_ + std::string(f.key), std::move(message)});
  }
  std::string prefix_;
  std::vector<FieldError> errors_;
};

/// The bound violations of every field of `s` (VisitFields(s, v) must exist), named
/// prefix + key.
template <class S>
std::vector<FieldError> ValidateFields(const S& s, std::string prefix = {}) {
  FieldValidator v(std::move(prefix));
  VisitFields(const_cast<S&>(s), v);  // the validator only reads
  return std::move(v.errors());
}

/// One field as the lister saw it.
struct ListedField {
  std::string section;  ///< "" outside VisitSections
  FieldInfo info;
  std::string type;          ///< "number", "integer", "boolean", "choice", "array of numbers", ...
  std::string condition;     ///< when it applies ("type = lqr | dlqr"), "" always
  std::string default_text;  ///< the default as a file would spell it, "" for none
};

/// Collects every field of every configuration: When() is always true, Group() visits a default
/// instance. A field that applies in several configurations (q for lqr and dlqr) is listed once
/// per configuration; `Unique()` merges them.
class FieldLister {
 public:
  void Number(const FieldInfo& f, const double& x) { Add(f, "number", Num(f, x)); }
  void OptionalNumber(const FieldInfo& f, const std::optional<double>& x,
                      const std::optional<double>& effective) {
    Add(f, "number", x ? Num(f, *x) : effective ? Num(f, *effective) : std::string());
  }
  void Integer(const FieldInfo& f, const int& x) { Add(f, "integer", std::to_string(x)); }
  void Integer(const FieldInfo& f, const std::uint64_t& x) { Add(f, "integer", std::to_string(x)); }
  void Bool(const FieldInfo& f, const bool& x) { Add(f, "boolean", x ? "true" : "false"); }
  template <class E>
  void Choice(const FieldInfo& f, const E& x) {
    const auto i = static_cast<std::size_t>(x);
    Add(f, "choice", i < f.choices.size() ? "\"" + std::string(f.choices[i]) + "\"" : "");
  }
  void Numbers(const FieldInfo& f, const std::vector<double>& x,
               const std::vector<double>& effective) {
    const std::vector<double>& d = x.empty() ? effective : x;
    std::string t;
    for (std::size_t i = 0; i < d.size(); ++i) t += (i ? ", " : "") + Num(f, d[i]);
    Add(f, "array of numbers", d.empty() ? std::string() : "[" + t + "]");
  }
  void Complexes(const FieldInfo& f, const std::vector<std::complex<double>>&) {
    Add(f, "array of numbers or strings \"a+bj\"", "");
  }
  void Points(const FieldInfo& f, const std::vector<std::pair<double, double>>&) {
    Add(f, "array of [x, y]", "");
  }
  template <class Fn>
  void When(bool, std::string_view what, Fn&& body) {
    const std::string outer = condition_;
    condition_ = outer.empty() ? std::string(what) : outer + ", " + std::string(what);
    body();
    condition_ = outer;
  }
  template <class T, class Fn>
  void Group(std::string_view, std::optional<T>&, Fn&& visit) {
    T defaults{};
    visit(defaults);
  }
  template <class Fn>
  void Section(std::string_view name, Fn&& visit) {
    section_ = std::string(name);
    visit(*this);
    section_.clear();
  }

  const std::vector<ListedField>& fields() const { return fields_; }
  /// One entry per (section, key), conditions of repeated entries joined by " or ".
  std::vector<ListedField> Unique() const;
  /// The keys of one section, in first-visit order, each once.
  std::vector<std::string_view> Keys(std::string_view section) const;

 private:
  static std::string Num(const FieldInfo& f, double v);
  void Add(const FieldInfo& f, std::string type, std::string default_text) {
    if (!f.default_text.empty()) default_text = std::string(f.default_text);
    fields_.push_back({section_, f, std::move(type), condition_, std::move(default_text)});
  }
  std::string section_, condition_;
  std::vector<ListedField> fields_;
};

}  // namespace twip::common
