// The error vocabulary of every spec: a violated requirement names its field, and a spec that
// cannot be used is one exception carrying the list. Readers of file formats map the field path
// to a file line; nothing parses a message text to find its field.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace twip {

/// A violated requirement of one field. `field` is its path in the spec's sections, the same
/// dotted key a scenario file and --set use ("controller.q", "robot.m_ch"); for a plain value
/// such as Params alone, the bare field name ("m_ch").
struct FieldError {
  std::string field;
  std::string message;  ///< what is wrong, without the field name ("must be > 0 (got -1)")
};

/// Thrown for a spec with errors; what() is "FIELD: message" of the first error, then the others
/// after "; ".
class SpecError : public std::invalid_argument {
 public:
  explicit SpecError(std::vector<FieldError> errors);
  SpecError(std::string field, std::string message);
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

/// Throws SpecError if `errors` is not empty.
void ThrowIfErrors(std::vector<FieldError> errors);

/// Each error with `prefix` put before its field ("robot." + "m_ch"), appended to `out`.
void AppendPrefixed(std::vector<FieldError>& out, std::vector<FieldError> errors,
                    const std::string& prefix);

}  // namespace twip
