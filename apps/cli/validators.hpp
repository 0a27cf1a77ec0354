// Command-line checks with messages a user reads: CLI11's own number checks name a range up to
// the largest double, digit by digit.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <string>

namespace twip::cli {

/// A whole number >= min (for counts: --runs, --threads).
inline CLI::Validator WholeNumberAtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec == std::errc() && end == text.data() + text.size() && v >= min) return {};
        return "expected a whole number >= " + std::to_string(min) + ", got '" + text + "'";
      },
      "INT>=" + std::to_string(min));
}

}  // namespace twip::cli
