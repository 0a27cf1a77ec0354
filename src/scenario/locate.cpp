// Where a field error of a scenario's run points: the line of its key, of its table, of the
// override that set it, or, for a robot or motor parameter the file does not set, of the preset
// it came from.
#include <limits>

#include "document.hpp"
#include "twip/common/text.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::scenario {
namespace {

std::string FormatWhat(const std::string& file, int line, const std::string& key,
                       const std::string& message, const std::string& override_text) {
  std::string out = file == "--set" ? "--set " + override_text : file;
  if (file != "--set" && line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

// The inertias that Validate(Params) relates to `field`, so that a violated triangle inequality
// caused by an override of one of them can point at that override.
std::vector<std::string_view> RelatedFields(std::string_view field) {
  if (field == "I_xx" || field == "I_yy" || field == "I_zz") return {"I_xx", "I_yy", "I_zz"};
  if (field == "I1w" || field == "I2w") return {"I1w", "I2w"};
  return {field};
}

// A robot or motor parameter's error: at that key when the table sets it; else at the override
// that broke an inequality with it (the one applied last); else at the preset line.
ScenarioError LocateParam(const detail::Section& sec, const std::string& key, double value,
                          const std::string& preset, const std::string& message) {
  const auto is_set = [&](std::string_view f) { return sec.Node(f) != nullptr; };
  const std::string from_preset =
      key + " = " + common::FormatShortest(value) + " is the value of preset '" + preset + "'";
  const detail::Context& ctx = sec.ctx();
  if (is_set(key)) {
    const bool has_values = message.find('(') != std::string::npos;
    return ctx.Error(sec.Dotted(key), sec.Dotted(key), sec.Node(key),
                     message + (has_values ? "" : " (got " + common::FormatShortest(value) + ")"));
  }
  std::string_view culprit;
  int culprit_line = -1;
  for (std::string_view f : RelatedFields(key)) {
    if (!is_set(f)) continue;
    const int line = ctx.IsOverride(sec.Dotted(f))
                         ? std::numeric_limits<int>::max()
                         : static_cast<int>(sec.Node(f)->source().begin.line);
    if (line > culprit_line) culprit = f, culprit_line = line;
  }
  if (!culprit.empty()) {
    return ctx.Error(sec.Dotted(culprit), sec.Dotted(culprit), sec.Node(culprit),
                     key + " " + message + "; " + from_preset);
  }
  return ctx.Error(sec.Dotted(key), sec.Dotted("preset"), sec.Node("preset"),
                   message + "; " + from_preset);
}

template <class Field, class P>
std::optional<double> ValueOf(std::span<const Field> fields, const P& params,
                              std::string_view key) {
  for (const Field& f : fields)
    if (f.name == key) return params.*f.member;
  return std::nullopt;
}

}  // namespace

ScenarioError::ScenarioError(std::string file_, int line_, std::string key_, std::string message_,
                             std::string override_text_)
    : std::runtime_error(FormatWhat(file_, line_, key_, message_, override_text_)),
      file(std::move(file_)),
      line(line_),
      key(std::move(key_)),
      message(std::move(message_)),
      override_text(std::move(override_text_)) {}

namespace detail {

ScenarioError LocateIn(const toml::table& root, const Context& ctx, const Scenario& s,
                       const FieldError& error) {
  const std::size_t dot = error.field.find('.');
  if (dot == std::string::npos) {
    const toml::node* n = root.get(error.field);
    return ctx.Error(error.field, error.field, n, error.message);
  }
  const std::string table = error.field.substr(0, dot), key = error.field.substr(dot + 1);
  const Section sec(ctx, root, table);
  if (table == "robot") {
    if (const auto v = ValueOf(ParamFields(), s.run.plant.robot, key))
      return LocateParam(sec, key, *v, s.preset, error.message);
  }
  if (table == "motor" && s.run.plant.motor) {
    if (const auto v = ValueOf(drive::MotorParamFields(), *s.run.plant.motor, key))
      return LocateParam(sec, key, *v, s.motor_preset, error.message);
  }
  if (sec.Node(key)) return ctx.Error(error.field, error.field, sec.Node(key), error.message);
  return ctx.MissingError(table, key, sec.table(), error.message);
}

}  // namespace detail

ScenarioError Locate(const Scenario& s, const FieldError& error) {
  if (!s.origin) return ScenarioError(s.source, 0, error.field, error.message);
  const Origin& o = *s.origin;
  detail::Context ctx(o.source_name);
  toml::table root = detail::ParseText(*o.text, o.source_name);
  for (const std::string& x : o.overrides) detail::ApplyOverride(root, ctx, x);
  return detail::LocateIn(root, ctx, s, error);
}

sim::SimulationResult Simulate(const Scenario& s) {
  try {
    return sim::Simulate(s.run);
  } catch (const SpecError& e) {
    if (e.errors().empty()) throw;
    throw Locate(s, e.errors().front());
  }
}

void CheckDesign(const Scenario& s) {
  if (!s.run.loop) return;
  try {
    (void)sim::MakeLoopController(s.run);
  } catch (const SpecError& e) {
    if (e.errors().empty()) throw;
    throw Locate(s, e.errors().front());
  }
}

}  // namespace twip::scenario
