// The scenario reference (docs/scenario-reference.md), generated from the field lists.
#include <cmath>
#include <numbers>
#include <sstream>

#include "document.hpp"
#include "twip/common/field_visitors.hpp"
#include "twip/common/text.hpp"

namespace twip::scenario {
namespace {

using common::Bound;
using common::FieldInfo;
using common::ListedField;

// "pi/2" for the multiples of pi that the ranges use, else the shortest number.
std::string Num(double v) {
  const double pi = std::numbers::pi;
  if (v == pi) return "pi";
  if (v == -pi) return "-pi";
  if (v == pi / 2) return "pi/2";
  if (v == -pi / 2) return "-pi/2";
  return common::FormatShortest(v);
}

std::string Allowed(const ListedField& f) {
  const FieldInfo& i = f.info;
  std::string a;
  if (!i.choices.empty()) {
    for (std::size_t k = 0; k < i.choices.size(); ++k)
      a += (k ? " \\| " : "") + std::string("`\"") + std::string(i.choices[k]) + "\"`";
  } else {
    switch (i.bound) {
      case Bound::kAny:
        break;
      case Bound::kFinite:
        a = f.type == "number" ? "finite" : "";
        break;
      case Bound::kPositive:
        a = "> 0";
        break;
      case Bound::kNonNegative:
        a = ">= 0";
        break;
      case Bound::kRange:
        a = std::string(i.lo_open ? "(" : "[") + Num(i.lo) + ", " + Num(i.hi) +
            (i.hi_open ? ")" : "]");
        break;
    }
    if (i.infinity_is_none && !a.empty()) a += ", or none";
  }
  if (i.required) a = a.empty() ? "required" : "required; " + a;
  return a;
}

std::string Cell(std::string_view s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// One row per key: | key | type | unit | default | allowed | applies | meaning |
void Table(std::ostream& o, const std::vector<ListedField>& fields, std::string_view section,
           const std::vector<std::array<std::string, 7>>& extra = {}) {
  o << "| key | type | unit | default | allowed | applies when | meaning |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const auto& row : extra) {
    o << "|";
    for (const std::string& c : row) o << " " << c << " |";
    o << "\n";
  }
  for (const ListedField& f : fields) {
    if (f.section != section) continue;
    const std::string dflt = f.default_text.empty() ? "" : "`" + f.default_text + "`";
    o << "| `" << f.info.key << "` | " << f.type << (f.info.angle ? " (or \"pi/5\")" : "") << " | "
      << Cell(f.info.unit) << " | " << Cell(dflt) << " | " << Allowed(f) << " | "
      << Cell(f.condition) << " | " << Cell(f.info.doc) << " |\n";
  }
}

template <class P>
std::string Names(std::span<const P> presets) {
  std::string out;
  for (const P& p : presets)
    out += std::string(out.empty() ? "" : ", ") + "`" + std::string(p.name) + "`";
  return out;
}

}  // namespace

std::string ReferenceMarkdown() {
  sim::RunSpec full;
  full.plant.motor = drive::MotorParams{};
  full.loop.emplace();
  common::FieldLister lister;
  sim::VisitSections(full, lister);
  const std::vector<ListedField> fields = lister.Unique();

  std::ostringstream o;
  o << "# Scenario file reference\n\n"
    << "Every table and key of a scenario file, generated from the field lists of the specs by\n"
    << "`twip scenario --reference`; a test keeps this page equal to its output. A scenario file\n"
    << "is one reader and writer of a `twip::sim::RunSpec` (`src/sim/include/twip/sim/spec.hpp`):\n"
    << "code sets the same fields, and `--set table.key=VALUE` overrides them, by these names.\n"
    << "Units are SI. Integers are accepted for numbers; keys marked \"(or \\\"pi/5\\\")\" also\n"
    << "take strings of the form `[-][NUMBER*]pi[/NUMBER]`. A key that is not listed, or not used\n"
    << "by the table's configuration (\"applies when\"), is an error naming its line.\n\n"
    << "Rules between tables: `[robot]` and `[simulation]` are required; `[controller]` makes the\n"
    << "run a closed loop, and only then are `[sensors]`, `[estimator]`, `[disturbance]` and\n"
    << "`[reference]` allowed, while `[input]` is not; voltages (`[input] quantity` or\n"
    << "`[controller] output`) need `[motor]`; an estimator other than `true_state` needs\n"
    << "`[sensors]`; `[reference]` gives either `u` or `position`, either `theta_dot` or `theta`,\n"
    << "and none of the four with `waypoints`.\n\n";

  o << "## [scenario]\n\n"
    << "| key | type | unit | default | allowed | applies when | meaning |\n"
    << "|---|---|---|---|---|---|---|\n"
    << "| `name` | string |  | the file's stem |  |  | the run's name (its output folder) |\n"
    << "| `description` | string |  | `\"\"` |  |  | one line about the run |\n\n";

  o << "## [robot]\n\n"
    << "The robot's parameters: `preset` (required) is one of " << Names(Presets())
    << " (`twip presets NAME` prints one as a table to copy); each key below overrides the\n"
    << "preset's value. Masses, inertias and lengths must be > 0 (`g`, `b_axle`, `J_rotor` >= 0), "
    << "and each body's inertias must satisfy the triangle inequalities.\n\n"
    << "| key | unit | meaning |";
  for (const Preset& p : Presets()) o << " " << p.name << " |";
  o << "\n|---|---|---|";
  for (std::size_t k = 0; k < Presets().size(); ++k) o << "---|";
  o << "\n";
  for (const ParamField& f : ParamFields()) {
    o << "| `" << f.name << "` | " << f.unit << " | " << Cell(f.description) << " |";
    for (const Preset& p : Presets())
      o << " " << common::FormatShortest(p.params.*f.member) << " |";
    o << "\n";
  }
  o << "\n## [motor]\n\n"
    << "Optional: the DC motors of appendix A. `preset` (required in the table) is one of "
    << Names(drive::MotorPresets()) << "; each key below overrides the preset's value. "
    << "`V_max = inf` means no supply limit.\n\n"
    << "| key | unit | meaning |";
  for (const drive::MotorPreset& p : drive::MotorPresets()) o << " " << p.name << " |";
  o << "\n|---|---|---|";
  for (std::size_t k = 0; k < drive::MotorPresets().size(); ++k) o << "---|";
  o << "\n";
  for (const drive::MotorParamField& f : drive::MotorParamFields()) {
    o << "| `" << f.name << "` | " << f.unit << " | " << Cell(f.description) << " |";
    for (const drive::MotorPreset& p : drive::MotorPresets())
      o << " " << common::FormatShortest(p.params.*f.member) << " |";
    o << "\n";
  }
  o << "| `back_emf_side` |  | which side of the gear K_e is on: `\"motor_shaft\"` \\| "
       "`\"wheel_side\"` |";
  for (const drive::MotorPreset& p : drive::MotorPresets())
    o << " " << drive::BackEmfSideName(p.params.back_emf_side) << " |";
  o << "\n";

  for (std::string_view t : detail::TableNames()) {
    if (t == "scenario" || t == "robot" || t == "motor") continue;
    o << "\n## [" << t << "]\n\n";
    std::vector<std::array<std::string, 7>> extra;
    if (t == "input") {
      extra.push_back({"`file`", "string", "", "", "required", "type = series",
                       "CSV with header `t,CH1,CH2` (units in brackets allowed), relative to the "
                       "scenario file"});
    }
    Table(o, fields, t, extra);
  }
  return o.str();
}

}  // namespace twip::scenario
