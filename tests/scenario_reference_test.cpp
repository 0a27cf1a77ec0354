// docs/scenario-reference.md is the generated reference of the scenario format: it must be current,
// and every key it lists must be one the reader accepts (and a key it does not list must not be).
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>

#include "support/files.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip {
namespace {

TEST(ScenarioReference, DocumentIsCurrent) {
  EXPECT_EQ(test::ReadFile(test::SourceDir() / "docs" / "scenario-reference.md"),
            scenario::ReferenceMarkdown())
      << "regenerate it: build/twip scenario --reference > docs/scenario-reference.md";
}

TEST(ScenarioReference, EveryListedKeyIsAccepted) {
  std::istringstream doc(scenario::ReferenceMarkdown());
  const std::regex section(R"(^## \[(\w+)\]$)");
  const std::regex row(R"(^\| `(\w+)` \|)");
  std::string line, table;
  int keys = 0;
  for (std::smatch m; std::getline(doc, line);) {
    if (std::regex_match(line, m, section))
      table = m[1];
    else if (std::regex_search(line, m, row)) {
      const std::string key = table + "." + m[1].str();
      EXPECT_EQ(scenario::CheckOverrideKey(key), "") << key;
      ++keys;
    }
  }
  // [scenario] 2, [robot] 14, [motor] 7, [model] 1, [initial] 9, [simulation] 7, [input] 13,
  // [events] 2, [checks] 1, [controller] 31, [sensors] 11, [estimator] 7, [disturbance] 10,
  // [reference] 10: the tables of spec.hpp and the parameter lists, counted by hand.
  EXPECT_EQ(keys, 125);
  EXPECT_NE(scenario::CheckOverrideKey("controller.balance_kq"), "");
}

}  // namespace
}  // namespace twip
