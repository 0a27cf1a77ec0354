// Scenario files (TOML): one reader and one writer of a sim::RunSpec, with --set overrides and
// errors that name the file, line and key. The tables and keys are the sections and fields of
// the spec (twip/sim/spec.hpp: VisitSections; docs/scenario-reference.md lists them all with
// type, unit, default and meaning). On top of the spec a file has:
//   [scenario]  name (default: the file's stem), description (default "")
//   [robot]     preset = one of Presets() (required), then any parameter as an override
//   [motor]     optional; preset = one of drive::MotorPresets() (required in the table), then any
//               motor parameter as an override
//   [input]     type = "series": file = a CSV with header t,CH1,CH2 (units in brackets allowed),
//               relative to the scenario file
// and these rules: [robot] and [simulation] (with duration and output_step) are required; the
// closed-loop tables ([sensors], [estimator], [disturbance], [reference]) need [controller], and
// [input] cannot be combined with it; a [sensors] table enables the sensors unless it says
// enabled = false; [reference] gives either u or position, either theta_dot or theta, and none of
// them with waypoints. Integers are accepted for floats; angles and their rates also accept
// strings "[-][NUMBER*]pi[/NUMBER]".
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "twip/common/errors.hpp"
#include "twip/sim/simulate.hpp"
#include "twip/sim/spec.hpp"

namespace twip::scenario {

struct Origin;  // the text and overrides a scenario was read from, to locate later errors

/// A scenario as read from a file: the run it describes and where it came from.
struct Scenario {
  std::string source;        ///< file path, or "<built-in>" / "<string>"
  std::string name;          ///< [scenario] name, default: the source's file stem
  std::string description;   ///< [scenario] description, default ""
  std::string preset;        ///< [robot] preset name
  std::string motor_preset;  ///< [motor] preset name; empty without [motor]
  /// [input] file of a series, resolved and made absolute (empty for other input kinds).
  std::filesystem::path input_file;
  sim::RunSpec run;                      ///< what to simulate, validated
  std::shared_ptr<const Origin> origin;  ///< for Locate; empty for a scenario built in code
};

/// A scenario that cannot be used: one message naming where and what.
///
/// what() is "FILE:LINE: KEY: message". For a --set override it is
/// "--set KEY=VALUE: KEY: message" (file "--set", line 0). Line 0 in a file means the key has
/// no line (its table is absent) and is left out of what(); an empty key is left out too.
struct ScenarioError : std::runtime_error {
  ScenarioError(std::string file, int line, std::string key, std::string message,
                std::string override_text = {});
  std::string file;           ///< scenario or CSV path, or "--set"
  int line;                   ///< 1-based line of the offending value, or 0
  std::string key;            ///< dotted key, e.g. "initial.gamma" (may be empty for syntax errors)
  std::string message;        ///< the message alone, without location and key
  std::string override_text;  ///< the offending "KEY=VALUE" when file == "--set"
};

/// Reads and validates a scenario file. Relative [input] file paths are resolved against the
/// file's directory. `overrides` are "table.key=VALUE" strings applied before validation.
/// Throws ScenarioError (also when the file cannot be read).
Scenario Load(const std::filesystem::path& path, std::span<const std::string> overrides = {});

/// As Load, from text. `source_name` is used in errors and as Scenario::source; the default name
/// is its stem (or "scenario" for names like "<string>"). Relative [input] file paths in the
/// text are resolved against `base_dir` (empty: the current directory); those given by a --set
/// override against the current directory.
///
/// Each override is "KEY=VALUE", KEY a dotted "table.key". VALUE is read as a TOML value (number,
/// boolean, "quoted string") or, when that fails, taken as a bare string (model.variant=
/// conventional, initial.gamma=pi/4). A valid key that is missing is created.
Scenario Parse(std::string_view toml_text, std::string_view source_name,
               std::span<const std::string> overrides = {},
               const std::filesystem::path& base_dir = {});

/// A scenario text parsed once, for many scenarios that differ in overrides (a sweep's runs, a
/// region of attraction's cells): With(o) gives what Parse(toml_text, source_name,
/// fixed_overrides followed by o, base_dir) gives, the same Scenario or the same ScenarioError,
/// without parsing the text again. Thread-safe With.
class Template {
 public:
  Template(std::string_view toml_text, std::string_view source_name,
           std::span<const std::string> fixed_overrides = {},
           const std::filesystem::path& base_dir = {});
  Scenario With(std::span<const std::string> overrides) const;

 private:
  struct Parsed;
  std::shared_ptr<const Parsed> parsed_;
};

/// Why the dotted KEY ("table.key") cannot be given as an override (`--set KEY=VALUE`, a sweep
/// parameter): the same message Parse's error would carry; "" when the key is valid.
std::string CheckOverrideKey(std::string_view key);

/// The built-in default: the Table 6 open-loop case, identical to
/// examples/ghaffari2015_table6.toml.
std::string_view DefaultText();

/// Canonical TOML of a scenario: every field, all parameters spelled out, the series file as an
/// absolute path, numbers in shortest round-trip form. Parse of the result gives back the same
/// Scenario (except `source` and `origin`).
std::string ToToml(const Scenario& s);

/// The scenario file reference in Markdown (docs/scenario-reference.md): every table and key with
/// its type, unit, default, allowed values, configuration and meaning, from the field lists.
std::string ReferenceMarkdown();

/// The ScenarioError of a FieldError of s.run ("controller.q": the line of that key, or of its
/// table, or of the override that set it), as Parse would report it.
ScenarioError Locate(const Scenario& s, const FieldError& error);

/// sim::Simulate(s.run), a SpecError (a controller that cannot be designed) thrown as the
/// ScenarioError that Locate makes of its first field.
sim::SimulationResult Simulate(const Scenario& s);

/// The design check of Simulate without the run: throws the ScenarioError of a controller that
/// cannot be designed (nothing for an open loop).
void CheckDesign(const Scenario& s);

}  // namespace twip::scenario
