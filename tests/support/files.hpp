// Where the tests find the source tree's files (the examples, the test data), and reading them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace twip::test {

/// The source tree's root (the build compiles it in).
const std::filesystem::path& SourceDir();

/// examples/ in the source tree: the scenarios and sweeps that ship with twip.
const std::filesystem::path& ExamplesDir();

/// tests/data/scenarios: the scenarios and series CSV files made for the tests.
const std::filesystem::path& ScenarioDataDir();

/// The whole file, byte for byte; "" if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

/// The file names of every example scenario (examples/*.toml that is not a sweep, i.e. has no
/// [sweep] table), sorted.
std::vector<std::string> ExampleScenarios();

}  // namespace twip::test
