#include "support/files.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#ifndef TWIP_SOURCE_DIR
#error "TWIP_SOURCE_DIR must name the source tree (tests/CMakeLists.txt defines it)"
#endif

namespace twip::test {

const std::filesystem::path& SourceDir() {
  static const std::filesystem::path dir = TWIP_SOURCE_DIR;
  return dir;
}

const std::filesystem::path& ExamplesDir() {
  static const std::filesystem::path dir = SourceDir() / "examples";
  return dir;
}

const std::filesystem::path& ScenarioDataDir() {
  static const std::filesystem::path dir = SourceDir() / "tests" / "data" / "scenarios";
  return dir;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> ExampleScenarios() {
  std::vector<std::string> names;
  for (const std::filesystem::directory_entry& e :
       std::filesystem::directory_iterator(ExamplesDir())) {
    if (e.path().extension() != ".toml") continue;
    std::istringstream text(ReadFile(e.path()));
    bool sweep = false;
    for (std::string line; std::getline(text, line);) sweep = sweep || line == "[sweep]";
    if (!sweep) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace twip::test
