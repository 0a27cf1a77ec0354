// Reading scenarios in the tests: a minimal scenario text to append tables to, the errors that
// reading (or designing) throws and where they point, and the comparison of two scenarios.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "twip/scenario/scenario.hpp"

namespace twip::test {

/// A scenario of lines 1-5 ([robot] preset ghaffari2015, [simulation] of 2 s every 0.01 s);
/// tests append tables from line 6 on.
extern const std::string kBase;

/// scenario::Parse of `text` as file "t.toml" with the overrides `sets`.
scenario::Scenario ParseText(const std::string& text, std::vector<std::string> sets = {});

/// The error that scenario::Parse(text, source, sets, base_dir) throws (a failed expectation if
/// it throws none).
scenario::ScenarioError ParseErrorOf(const std::string& text, std::vector<std::string> sets = {},
                                     std::string_view source = "t.toml",
                                     const std::filesystem::path& base_dir = {});

/// The error that a run of `text` (as file `source`) reports before it starts: reading it, or
/// designing its controller (scenario::CheckDesign); a failed expectation if there is none.
scenario::ScenarioError RunErrorOf(const std::string& text, std::string_view source = "bad.toml");

/// Expects e's location fields, and that what() leads with them and names the key.
void ExpectAt(const scenario::ScenarioError& e, std::string_view file, int line,
              std::string_view key);

/// Expects every field that a scenario file sets to be equal in a and b (not the source).
void ExpectSame(const scenario::Scenario& a, const scenario::Scenario& b);

}  // namespace twip::test
