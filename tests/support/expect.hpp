// Expectations shared by the test files: text that must occur in another, and exceptions that
// must be thrown (with their type and message).
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

/// Expects `part` to occur in `text` (anything a std::string can be made of).
#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find [" << (part) << "] in [" << (text) << "]"

namespace twip::test {

/// The exception of type E that f() throws. If f returns normally: a failed expectation that
/// names `what` (what f runs, for the message) and std::nullopt. Exceptions of other types
/// propagate, failing the test.
template <class E, class F>
std::optional<E> ErrorOf(F&& f, std::string_view what = {}) {
  try {
    f();
  } catch (const E& e) {
    return e;
  }
  ADD_FAILURE() << "no exception of the expected type from:\n" << what;
  return std::nullopt;
}

/// Expects f() to throw E (std::invalid_argument unless given) whose what() contains `text`.
template <class E = std::invalid_argument, class F>
void ExpectThrowWith(F&& f, const std::string& text) {
  try {
    f();
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
        << "message: " << e.what() << "\nexpected substring: " << text;
    return;
  }
  ADD_FAILURE() << "no exception; expected one containing '" << text << "'";
}

}  // namespace twip::test
