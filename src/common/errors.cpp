#include "twip/common/errors.hpp"

#include <utility>

namespace twip {
namespace {

std::string Describe(const std::vector<FieldError>& errors) {
  std::string out;
  for (const FieldError& e : errors) {
    if (!out.empty()) out += "; ";
    out += e.field.empty() ? e.message : e.field + ": " + e.message;
  }
  return out;
}

}  // namespace

SpecError::SpecError(std::vector<FieldError> errors)
    : std::invalid_argument(Describe(errors)), errors_(std::move(errors)) {}

SpecError::SpecError(std::string field, std::string message)
    : SpecError(std::vector<FieldError>{{std::move(field), std::move(message)}}) {}

void ThrowIfErrors(std::vector<FieldError> errors) {
  if (!errors.empty()) throw SpecError(std::move(errors));
}

void AppendPrefixed(std::vector<FieldError>& out, std::vector<FieldError> errors,
                    const std::string& prefix) {
  for (FieldError& e : errors) out.push_back({prefix + e.field, std::move(e.message)});
}

}  // namespace twip
