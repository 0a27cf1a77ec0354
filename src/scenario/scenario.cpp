#include "twip/scenario/scenario.hpp"

#include "twip/estimation/estimation.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace twip {

// ---------------------------------------------------------------------------------------------
// Small text helpers

namespace {

std::string_view Trim(std::string_view s) {
  const auto not_space = [](char c) { return c != ' ' && c != '\t' && c != '\r' && c != '\n'; };
  while (!s.empty() && !not_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && !not_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string Join(std::span<const std::string_view> items, std::string_view last_sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? last_sep : std::string_view(", ");
    out += items[i];
  }
  return out;
}

// Shortest text that reads back as the same double ("0.1", "1e-10", "100").
std::string FormatNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// As FormatNumber, but always a TOML float ("100.0").
std::string FormatTomlFloat(double v) {
  std::string s = FormatNumber(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// A TOML basic string with every character that needs it escaped.
std::string QuoteToml(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// A plain decimal number, the whole text; accepts a leading '+' that from_chars does not.
std::optional<double> ParseDouble(std::string_view s) {
  s = Trim(s);
  if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

int EditDistance(std::string_view a, std::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "; did you mean 'x'?" for the closest candidate within edit distance 2, else "".
std::string Suggest(std::string_view word, std::span<const std::string_view> candidates) {
  int best = 3;
  std::string_view pick;
  for (std::string_view c : candidates) {
    const int d = EditDistance(word, c);
    if (d < best) best = d, pick = c;
  }
  return pick.empty() ? std::string() : "; did you mean '" + std::string(pick) + "'?";
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

// "string \"abc\"", "integer 3", "table": the found side of a type error.
std::string Describe(const toml::node& n) {
  std::string out = TypeName(n);
  if (const auto* s = n.as_string()) {
    std::string v = s->get();
    if (v.size() > 40) v = v.substr(0, 37) + "...";
    out += " " + QuoteToml(v);
  } else if (const auto* i = n.as_integer()) {
    out += " " + std::to_string(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    out += " " + FormatNumber(f->get());
  } else if (const auto* b = n.as_boolean()) {
    out += b->get() ? " true" : " false";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The schema: every accepted table and key

constexpr std::string_view kScenarioKeys[] = {"name", "description"};
constexpr std::string_view kModelKeys[] = {"variant"};
constexpr std::string_view kSimulationKeys[] = {"duration", "output_step", "integrator", "step",
                                                "rtol",     "atol",        "max_step"};
// The union over input types and quantities; ReadInput checks which of them a type uses.
constexpr std::string_view kInputKeys[] = {
    "type",        "quantity",    "tau1",      "tau2",      "V1",   "V2",           "t_step",
    "tau1_before", "tau2_before", "V1_before", "V2_before", "file", "interpolation"};
constexpr std::string_view kEventsKeys[] = {"pitch_limit", "floor_contact"};
constexpr std::string_view kChecksKeys[] = {"friction_coefficient"};
constexpr std::string_view kTableNames[] = {
    "scenario", "robot",  "motor",      "model",   "initial",   "simulation",  "input",
    "events",   "checks", "controller", "sensors", "estimator", "disturbance", "reference"};
constexpr std::string_view kVariantNames[] = {"modified", "conventional"};
constexpr std::string_view kIntegratorNames[] = {"rk4", "dopri5"};
constexpr std::string_view kInputTypes[] = {"constant", "step", "series"};
constexpr std::string_view kInterpolations[] = {"linear", "hold"};
constexpr std::string_view kInputQuantities[] = {"torque", "voltage"};
constexpr std::string_view kBackEmfSides[] = {"motor_shaft", "wheel_side"};

// The closed-loop tables. [controller] lists the union over controller types; ReadController
// checks which of them a type uses.
constexpr std::string_view kControllerCommonKeys[] = {"type", "rate", "delay", "output", "torque_limit"};
constexpr std::string_view kSmcKeys[] = {"model", "c1", "c2", "c3", "k1", "k2", "k3", "k4",
                                         "k5", "k6", "boundary_layer", "speed_kp", "max_pitch_ref"};
constexpr std::string_view kLqrKeys[] = {"q", "r", "integral"};
constexpr std::string_view kPlaceKeys[] = {"poles", "integral"};
constexpr std::string_view kPidKeys[] = {"balance_kp",  "balance_ki",  "balance_kd", "velocity_kp",
                                         "velocity_ki", "position_kp", "steering_kp", "steering_ki",
                                         "heading_kp",  "max_pitch_ref"};
constexpr std::string_view kSensorsKeys[] = {
    "enabled",     "seed",         "imu_rate",     "imu_height",   "gyro_noise",    "gyro_bias",
    "gyro_bias_drift", "accel_noise", "accel_bias", "encoder_rate", "encoder_counts"};
constexpr std::string_view kEstimatorKeys[] = {"type", "time_constant", "heading_rate", "rate_window",
                                               "accel_pitch_std", "initial_bias_std", "accel_inflation"};
constexpr std::string_view kDisturbanceKeys[] = {
    "push_time",    "push_duration", "push_force_x",   "push_force_y", "push_height",
    "payload_time", "payload_mass",  "payload_height", "slope",        "slope_direction"};
constexpr std::string_view kReferenceKeys[] = {"t_step", "gamma", "u", "position", "theta_dot", "theta",
                                               "waypoints", "speed", "lookahead", "arrive_radius"};
constexpr std::string_view kControllerTypes[] = {"smc", "lqr", "dlqr", "place", "pid"};
constexpr std::string_view kEstimatorTypes[] = {"true_state", "complementary", "kalman"};
constexpr std::string_view kIntegralActions[] = {"none", "position", "speed"};
constexpr std::string_view kHeadingRateSources[] = {"encoders", "gyro"};
constexpr std::string_view kLoopTables[] = {"sensors", "estimator", "disturbance", "reference"};

std::span<const std::string_view> ControllerKeys() {
  static const std::vector<std::string_view> keys = [] {
    std::vector<std::string_view> k(std::begin(kControllerCommonKeys), std::end(kControllerCommonKeys));
    for (auto list : {std::span<const std::string_view>(kSmcKeys), std::span<const std::string_view>(kLqrKeys),
                      std::span<const std::string_view>(kPlaceKeys), std::span<const std::string_view>(kPidKeys)}) {
      for (std::string_view n : list)
        if (std::find(k.begin(), k.end(), n) == k.end()) k.push_back(n);
    }
    return k;
  }();
  return keys;
}

// "preset", every numeric field of the parameter table, then `extra`: the keys of [robot] and
// [motor].
template <class Field>
std::vector<std::string_view> PresetTableKeys(std::span<const Field> fields,
                                              std::span<const std::string_view> extra = {}) {
  std::vector<std::string_view> k{"preset"};
  for (const Field& f : fields) k.push_back(f.name);
  k.insert(k.end(), extra.begin(), extra.end());
  return k;
}

template <class P>
std::vector<std::string_view> NamesOf(std::span<const P> presets) {
  std::vector<std::string_view> n;
  for (const P& p : presets) n.push_back(p.name);
  return n;
}

std::span<const std::string_view> RobotKeys() {
  static const std::vector<std::string_view> keys = PresetTableKeys(ParamFields());
  return keys;
}

std::span<const std::string_view> MotorKeys() {
  static constexpr std::string_view kExtra[] = {"back_emf_side"};
  static const std::vector<std::string_view> keys =
      PresetTableKeys(drive::MotorParamFields(), kExtra);
  return keys;
}

std::span<const std::string_view> PresetNames() {
  static const std::vector<std::string_view> names = NamesOf(Presets());
  return names;
}

std::span<const std::string_view> MotorPresetNames() {
  static const std::vector<std::string_view> names = NamesOf(drive::MotorPresets());
  return names;
}

// Keys of a table; empty for an unknown table. [input] lists the union over all input types.
std::span<const std::string_view> KeysOf(std::string_view table) {
  if (table == "scenario") return kScenarioKeys;
  if (table == "robot") return RobotKeys();
  if (table == "motor") return MotorKeys();
  if (table == "model") return kModelKeys;
  if (table == "initial") return kStateNames;
  if (table == "simulation") return kSimulationKeys;
  if (table == "input") return kInputKeys;
  if (table == "events") return kEventsKeys;
  if (table == "checks") return kChecksKeys;
  if (table == "controller") return ControllerKeys();
  if (table == "sensors") return kSensorsKeys;
  if (table == "estimator") return kEstimatorKeys;
  if (table == "disturbance") return kDisturbanceKeys;
  if (table == "reference") return kReferenceKeys;
  return {};
}

bool Contains(std::span<const std::string_view> list, std::string_view s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

std::string UnknownTableMessage(std::string_view name) {
  return "unknown table [" + std::string(name) + "]" + Suggest(name, kTableNames) +
         " (valid tables: " + Join(kTableNames) + ")";
}

std::string UnknownKeyMessage(std::string_view table, std::string_view key) {
  const auto keys = KeysOf(table);
  return "unknown key '" + std::string(key) + "' in [" + std::string(table) + "]" +
         Suggest(key, keys) + " (valid keys: " + Join(keys) + ")";
}

// ---------------------------------------------------------------------------------------------
// Where errors point

// Which keys came from --set, so their errors name the override instead of a file line.
class Context {
 public:
  explicit Context(std::string_view source) : source_(source) {}

  const std::string& source() const { return source_; }

  void MarkOverride(const std::string& dotted, const std::string& text) {
    overridden_[dotted] = text;
  }
  void MarkCreatedTable(const std::string& table, const std::string& text) {
    created_tables_.emplace(table, text);
  }
  bool IsOverride(std::string_view dotted) const { return overridden_.count(dotted) > 0; }

  /// Throws for `key`, located at `located_at` (a dotted key; its override, else `node`'s line).
  [[noreturn]] void Fail(std::string_view key, std::string_view located_at, const toml::node* node,
                         const std::string& message) const {
    if (const auto it = overridden_.find(located_at); it != overridden_.end()) {
      throw ScenarioError("--set", 0, std::string(key), message, it->second);
    }
    throw ScenarioError(source_, node ? static_cast<int>(node->source().begin.line) : 0,
                        std::string(key), message);
  }
  [[noreturn]] void Fail(std::string_view key, const toml::node* node,
                         const std::string& message) const {
    Fail(key, key, node, message);
  }

  /// Throws for a key that is absent: at its table's header, or at the override that created the
  /// table, or with no line when the table is absent too.
  [[noreturn]] void FailMissing(std::string_view table, std::string_view key,
                                const toml::table* tbl, const std::string& message) const {
    const std::string dotted = std::string(table) + "." + std::string(key);
    if (const auto it = created_tables_.find(table); it != created_tables_.end()) {
      throw ScenarioError("--set", 0, dotted, message, it->second);
    }
    throw ScenarioError(source_, tbl ? static_cast<int>(tbl->source().begin.line) : 0, dotted,
                        message);
  }

 private:
  std::string source_;
  std::map<std::string, std::string, std::less<>> overridden_;      // "t.k" -> "t.k=VALUE"
  std::map<std::string, std::string, std::less<>> created_tables_;  // "t" -> first "t.k=VALUE"
};

// One table of the document, with typed getters that throw precise errors.
class Section {
 public:
  Section(const Context& ctx, const toml::table& root, std::string_view name)
      : ctx_(ctx), name_(name), table_(root.get_as<toml::table>(name)) {}

  const toml::table* table() const { return table_; }
  const std::string& name() const { return name_; }
  const toml::node* Node(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }
  std::string Dotted(std::string_view key) const { return name_ + "." + std::string(key); }

  [[noreturn]] void Fail(std::string_view key, const std::string& message) const {
    ctx_.Fail(Dotted(key), Node(key), message);
  }
  [[noreturn]] void FailMissing(std::string_view key, const std::string& message) const {
    ctx_.FailMissing(name_, key, table_, message);
  }

  /// A number (integer or float); with `angle`, also a "pi/5"-style string.
  std::optional<double> Number(std::string_view key, bool angle = false) const {
    const toml::node* n = Node(key);
    if (!n) return std::nullopt;
    if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
    if (const auto* f = n->as_floating_point()) return f->get();
    if (const auto* s = n->as_string(); s && angle) {
      if (const auto v = ParsePiExpression(s->get())) return v;
      Fail(key, "cannot read " + QuoteToml(s->get()) +
                    " as an angle: expected a number or a string of the form "
                    "[-][NUMBER*]pi[/NUMBER], e.g. \"pi/5\" or \"-3*pi/4\"");
    }
    Fail(key, std::string("wrong type: expected ") +
                  (angle ? "a number or a string such as \"pi/5\"" : "a number") + ", found " +
                  Describe(*n));
  }

  /// A finite number, or `fallback` if absent.
  double Finite(std::string_view key, double fallback, bool angle = false) const {
    const std::optional<double> v = Number(key, angle);
    if (v && !std::isfinite(*v)) Fail(key, "must be a finite number (got " + FormatNumber(*v) + ")");
    return v.value_or(fallback);
  }

  /// A finite number > 0, or `fallback` if absent.
  double Positive(std::string_view key, double fallback) const {
    const double v = Finite(key, fallback);
    if (Node(key) && !(v > 0)) Fail(key, "must be > 0 (got " + FormatNumber(v) + ")");
    return v;
  }

  std::optional<std::string> String(std::string_view key) const {
    const toml::node* n = Node(key);
    if (!n) return std::nullopt;
    if (const auto* s = n->as_string()) return s->get();
    Fail(key, "wrong type: expected a string, found " + Describe(*n));
  }

  std::optional<bool> Bool(std::string_view key) const {
    const toml::node* n = Node(key);
    if (!n) return std::nullopt;
    if (const auto* b = n->as_boolean()) return b->get();
    Fail(key, "wrong type: expected a boolean (true or false), found " + Describe(*n));
  }

  /// One of `choices`; the message says what the value names, e.g. "variant".
  std::string Choice(std::string_view key, std::string_view fallback, std::string_view what,
                     std::span<const std::string_view> choices) const {
    const std::string v = String(key).value_or(std::string(fallback));
    if (!Contains(choices, v)) {
      Fail(key, "unknown " + std::string(what) + " '" + v + "' (expected " + Join(choices, " or ") +
                    ")" + Suggest(v, choices));
    }
    return v;
  }

  /// The first key in document order (overrides first) that `keep` rejects, or nullptr.
  template <class Pred>
  const toml::key* FirstKeyWhere(Pred pred) const {
    const toml::key* best = nullptr;
    int best_line = 0;
    if (!table_) return nullptr;
    for (auto&& [k, v] : *table_) {
      if (!pred(k.str())) continue;
      const int line = ctx_.IsOverride(Dotted(k.str())) ? 0 : static_cast<int>(v.source().begin.line);
      if (!best || line < best_line) best = &k, best_line = line;
    }
    return best;
  }

 private:
  const Context& ctx_;
  std::string name_;
  const toml::table* table_;
};

// ---------------------------------------------------------------------------------------------
// Overrides

// Why `key` ("table.key") cannot be overridden, or "" when it can.
std::string OverrideKeyProblem(std::string_view key) {
  const std::size_t dot = key.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == key.size() ||
      key.find('.', dot + 1) != std::string_view::npos) {
    return "KEY must be of the form table.key, e.g. robot.m_ch";
  }
  const std::string_view table_name = key.substr(0, dot);
  const std::string_view leaf = key.substr(dot + 1);
  if (KeysOf(table_name).empty()) return UnknownTableMessage(table_name);
  if (!Contains(KeysOf(table_name), leaf)) return UnknownKeyMessage(table_name, leaf);
  return {};
}

void ApplyOverride(toml::table& root, Context& ctx, const std::string& text) {
  const auto fail = [&](std::string_view key, const std::string& message) {
    throw ScenarioError("--set", 0, std::string(key), message, text);
  };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    fail(Trim(text), "expected KEY=VALUE with KEY of the form table.key, e.g. "
                     "model.variant=conventional");
  }
  const std::string key(Trim(std::string_view(text).substr(0, eq)));
  const std::string value(Trim(std::string_view(text).substr(eq + 1)));
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size() ||
      key.find('.', dot + 1) != std::string::npos) {
    fail(key, "KEY must be of the form table.key, e.g. robot.m_ch");
  }
  const std::string table_name = key.substr(0, dot);
  const std::string leaf = key.substr(dot + 1);
  if (const std::string why = OverrideKeyProblem(key); !why.empty()) fail(key, why);

  toml::table* table = nullptr;
  if (toml::node* existing = root.get(table_name)) {
    table = existing->as_table();
    if (!table) {
      ctx.Fail(table_name, existing, "wrong type: expected a table, found " + Describe(*existing));
    }
  } else {
    table = root.insert(table_name, toml::table{}).first->second.as_table();
    ctx.MarkCreatedTable(table_name, text);
  }

  // A TOML value if it reads as exactly one, else the text itself (pi/4, conventional).
  bool inserted = false;
  try {
    const std::string doc_text = "v = " + value;
    toml::table doc = toml::parse(std::string_view(doc_text), std::string_view("--set"));
    if (toml::node* n = doc.get("v"); n && doc.size() == 1) {
      table->insert_or_assign(leaf, std::move(*n));
      inserted = true;
    }
  } catch (const toml::parse_error&) {
    // not a TOML value: a bare string
  }
  if (!inserted) table->insert_or_assign(leaf, value);
  ctx.MarkOverride(key, text);
}

// ---------------------------------------------------------------------------------------------
// Validation passes

// Unknown tables and keys anywhere, reporting the first one in the file.
void CheckKeys(const toml::table& root, const Context& ctx) {
  struct Issue {
    int line;
    std::string key;
    const toml::node* node;
    std::string message;
  };
  std::optional<Issue> first;
  const auto note = [&](Issue issue) {
    if (!first || issue.line < first->line) first = std::move(issue);
  };
  for (auto&& [k, v] : root) {
    const int line = static_cast<int>(v.source().begin.line);
    const std::string name(k.str());
    if (KeysOf(name).empty()) {
      note({line, name, &v,
            v.is_table() ? UnknownTableMessage(name)
                         : "unknown top-level key '" + name + "'; keys belong in a table" +
                               Suggest(name, kTableNames) + " (valid tables: " +
                               Join(kTableNames) + ")"});
      continue;
    }
    const toml::table* table = v.as_table();
    if (!table) {
      note({line, name, &v, "wrong type: expected a table [" + name + "], found " + Describe(v)});
      continue;
    }
    for (auto&& [k2, v2] : *table) {
      if (!Contains(KeysOf(name), k2.str())) {
        note({static_cast<int>(v2.source().begin.line), name + "." + std::string(k2.str()), &v2,
              UnknownKeyMessage(name, k2.str())});
      }
    }
  }
  if (first) ctx.Fail(first->key, first->node, first->message);
}

std::string DefaultName(std::string_view source) {
  if (source.empty() || source.front() == '<') return "scenario";
  const std::string stem = std::filesystem::path(source).stem().string();
  return stem.empty() ? "scenario" : stem;
}

void ReadScenarioTable(const Section& sec, Scenario& s) {
  s.name = sec.String("name").value_or(DefaultName(s.source));
  if (s.name.empty()) sec.Fail("name", "must not be empty");
  s.description = sec.String("description").value_or("");
}

// The inertias that Validate() compares with `field`, so a triangle violation caused by an
// override of one of them can point at that override.
std::vector<std::string_view> RelatedFields(std::string_view field) {
  if (field == "I_xx" || field == "I_yy" || field == "I_zz") return {"I_xx", "I_yy", "I_zz"};
  if (field == "I1w" || field == "I2w") return {"I1w", "I2w"};
  return {field};
}

// The required preset name of [robot] or [motor], one of `names`.
std::string ReadPresetName(const Section& sec, std::span<const std::string_view> names) {
  const std::string list = Join(names);
  const std::optional<std::string> name = sec.String("preset");
  if (!name) sec.FailMissing("preset", "missing required key (available presets: " + list + ")");
  if (!Contains(names, *name)) {
    sec.Fail("preset", "unknown preset '" + *name + "'" + Suggest(*name, names) +
                           " (available: " + list + ")");
  }
  return *name;
}

// The table's numeric keys (ParamFields() or drive::MotorParamFields()) over the preset's values.
template <class P, class Field>
void ApplyFieldOverrides(const Section& sec, std::span<const Field> fields, P& params) {
  for (const Field& f : fields) {
    if (const auto v = sec.Number(f.name)) params.*f.member = *v;
  }
}

// Throws for the first of `errors` (a Validate() result for `params`, from preset `preset` with
// the table's overrides): at that key when the table sets it; else at the override that broke an
// inequality with it (the one applied last); else at the preset line.
template <class P, class Field>
void FailOnParamErrors(const Section& sec, const Context& ctx, const std::vector<ParamError>& errors,
                       std::span<const Field> fields, const P& params, const std::string& preset) {
  if (errors.empty()) return;
  const ParamError& e = errors.front();
  const Field* field = nullptr;
  for (const Field& f : fields) {
    if (f.name == e.field) field = &f;
  }
  const double value = field ? params.*field->member : 0.0;
  const auto is_set = [&](std::string_view f) { return sec.Node(f) != nullptr; };
  const std::string from_preset =
      e.field + " = " + FormatNumber(value) + " is the value of preset '" + preset + "'";
  if (is_set(e.field)) {
    const bool has_values = e.message.find('(') != std::string::npos;
    sec.Fail(e.field, e.message + (has_values ? "" : " (got " + FormatNumber(value) + ")"));
  }
  const std::string_view* culprit = nullptr;
  int culprit_line = -1;
  const std::vector<std::string_view> related = RelatedFields(e.field);
  for (const std::string_view& f : related) {
    if (!is_set(f)) continue;
    const int line = ctx.IsOverride(sec.Dotted(f)) ? std::numeric_limits<int>::max()
                                                   : static_cast<int>(sec.Node(f)->source().begin.line);
    if (line > culprit_line) culprit = &f, culprit_line = line;
  }
  if (culprit) sec.Fail(*culprit, e.field + " " + e.message + "; " + from_preset);
  ctx.Fail(sec.Dotted(e.field), sec.Dotted("preset"), sec.Node("preset"),
           e.message + "; " + from_preset);
}

void ReadRobot(const Section& sec, const Context& ctx, Scenario& s) {
  if (!sec.table()) {
    sec.FailMissing("preset", "missing required table [robot] with preset = one of: " +
                                  Join(PresetNames()));
  }
  s.preset = ReadPresetName(sec, PresetNames());
  s.params = FindPreset(s.preset)->params;
  ApplyFieldOverrides(sec, ParamFields(), s.params);
  FailOnParamErrors(sec, ctx, Validate(s.params), ParamFields(), s.params, s.preset);
}

void ReadMotor(const Section& sec, const Context& ctx, Scenario& s) {
  s.motor_preset.clear();
  s.motor.reset();
  if (!sec.table()) return;  // optional: torque inputs need no motors
  s.motor_preset = ReadPresetName(sec, MotorPresetNames());
  drive::MotorParams m = drive::FindMotorPreset(s.motor_preset)->params;
  ApplyFieldOverrides(sec, drive::MotorParamFields(), m);
  m.back_emf_side = *drive::ParseBackEmfSide(sec.Choice(
      "back_emf_side", drive::BackEmfSideName(m.back_emf_side), "back-EMF side", kBackEmfSides));
  FailOnParamErrors(sec, ctx, drive::Validate(m), drive::MotorParamFields(), m, s.motor_preset);
  s.motor = m;
}

void ReadModel(const Section& sec, Scenario& s) {
  s.variant = *ParseVariant(sec.Choice("variant", "modified", "variant", kVariantNames));
}

void ReadInitial(const Section& sec, Scenario& s) {
  for (int i = 0; i < kStateSize; ++i) {
    const std::string_view name = kStateNames[i];
    const bool angle = name != "x" && name != "y" && name != "u";  // angles and their rates
    s.initial[i] = sec.Finite(name, 0.0, angle);
  }
}

void ReadSimulation(const Section& sec, Scenario& s) {
  if (!sec.table()) {
    sec.FailMissing("duration",
                    "missing required table [simulation] with duration and output_step [s]");
  }
  if (!sec.Node("duration")) sec.FailMissing("duration", "missing required key: simulated time [s]");
  s.duration = sec.Positive("duration", 0);
  if (!sec.Node("output_step")) {
    sec.FailMissing("output_step", "missing required key: time between output samples [s]");
  }
  s.output_step = sec.Positive("output_step", 0);
  if (s.output_step > s.duration) {
    sec.Fail("output_step", "must be <= duration (" + FormatNumber(s.duration) + " s), got " +
                                FormatNumber(s.output_step));
  }
  // Guards against a typo (output_step = 1e-9) that would write gigabytes of output.
  constexpr double kMaxSamples = 1e8;
  if (s.duration / s.output_step > kMaxSamples) {
    sec.Fail("output_step", "gives " + FormatNumber(std::floor(s.duration / s.output_step)) +
                                " output samples; at most 1e8 are supported");
  }
  s.integrator = *ParseIntegrator(sec.Choice("integrator", "dopri5", "integrator", kIntegratorNames));
  s.rtol = sec.Positive("rtol", 1e-10);
  s.atol = sec.Positive("atol", 1e-12);
  s.max_step = sec.Positive("max_step", s.output_step);
  // The documented default is 1e-3; it shrinks with a finer output step so that RK4 stays valid.
  s.step = sec.Finite("step", std::min(1e-3, s.output_step));
  if (s.integrator == IntegratorKind::kRk4) {
    if (!(s.step > 0)) sec.Fail("step", "must be > 0 for rk4 (got " + FormatNumber(s.step) + ")");
    if (s.step > s.output_step) {
      sec.Fail("step", "must be <= output_step (" + FormatNumber(s.output_step) +
                           " s) for the fixed-step rk4 integrator, got " + FormatNumber(s.step));
    }
  } else if (s.step < 0) {
    sec.Fail("step", "must be >= 0 for dopri5 (0 = automatic initial step), got " +
                         FormatNumber(s.step));
  }
}

// The t,CH1,CH2 CSV of a series input (tau1, tau2 or V1, V2). Errors name the CSV file and line.
void LoadSeries(const std::filesystem::path& path, const std::string& display,
                InputQuantity quantity, InputSignal& in) {
  const auto fail = [&](int line, const std::string& message) {
    throw ScenarioError(display, line, "input.file", message);
  };
  const std::string what = std::string(InputQuantityName(quantity)) + " series";
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(0, "cannot read the " + what + ": " + std::string(std::strerror(errno)));
  const InputChannelNames ch = InputChannels(quantity);
  const std::string_view columns[] = {"t", ch.ch1, ch.ch2};
  const std::string header_text = "t," + std::string(ch.ch1) + "," + std::string(ch.ch2);
  const std::string unit = "[" + std::string(ch.unit) + "]";
  std::string raw;
  int line = 0;
  bool header = false;
  while (std::getline(f, raw)) {
    ++line;
    const std::string_view text = Trim(raw);
    if (text.empty() || text.front() == '#') continue;
    std::vector<std::string_view> cells;
    for (std::size_t start = 0;;) {
      const std::size_t comma = text.find(',', start);
      cells.push_back(Trim(text.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (!header) {
      bool ok = cells.size() == 3;
      for (std::size_t i = 0; ok && i < 3; ++i) {
        std::string_view name = cells[i];
        if (const std::size_t b = name.find('['); b != std::string_view::npos) {
          if (name.back() != ']') ok = false;
          name = Trim(name.substr(0, b));
        }
        ok = ok && name == columns[i];
      }
      if (!ok) {
        fail(line, "header must be '" + header_text + "' (units in brackets allowed, e.g. 't[s]," +
                       std::string(ch.ch1) + unit + "," + std::string(ch.ch2) + unit +
                       "'), found '" + std::string(text) + "'");
      }
      header = true;
      continue;
    }
    if (cells.size() != 3) {
      fail(line, "expected 3 values (" + header_text + "), found " + std::to_string(cells.size()));
    }
    double v[3];
    for (int i = 0; i < 3; ++i) {
      const std::optional<double> d = ParseDouble(cells[i]);
      if (!d) {
        fail(line, std::string(columns[i]) + ": not a number: '" + std::string(cells[i]) + "'");
      }
      if (!std::isfinite(*d)) {
        fail(line, std::string(columns[i]) + ": must be finite, got " + std::string(cells[i]));
      }
      v[i] = *d;
    }
    if (!in.times.empty() && !(v[0] > in.times.back())) {
      fail(line, "t must be strictly increasing: " + FormatNumber(v[0]) + " after " +
                     FormatNumber(in.times.back()));
    }
    in.times.push_back(v[0]);
    in.series1.push_back(v[1]);
    in.series2.push_back(v[2]);
  }
  if (!header) {
    fail(0, "empty file: expected a header '" + header_text + "' and at least one row");
  }
  if (in.times.empty()) fail(line, "no data rows after the header");
}

void ReadInput(const Section& sec, const Context& ctx, const std::filesystem::path& base_dir,
               Scenario& s) {
  const std::string type = sec.Choice("type", "constant", "input type", kInputTypes);
  const std::string quantity =
      sec.Choice("quantity", "torque", "input quantity", kInputQuantities);
  s.input_quantity = *ParseInputQuantity(quantity);
  if (s.input_quantity == InputQuantity::kVoltage && !s.motor) {
    sec.Fail("quantity", "input quantity 'voltage' needs a [motor] table (preset = one of: " +
                             Join(MotorPresetNames()) + ")");
  }
  // The keys of this type for this quantity's channels, e.g. V1_before for a voltage step.
  const InputChannelNames ch = InputChannels(s.input_quantity);
  const std::string c1(ch.ch1), c2(ch.ch2), b1 = c1 + "_before", b2 = c2 + "_before";
  std::vector<std::string_view> keys{"type", "quantity"};
  if (type == "constant") keys.insert(keys.end(), {c1, c2});
  if (type == "step") keys.insert(keys.end(), {"t_step", b1, b2, c1, c2});
  if (type == "series") keys.insert(keys.end(), {"file", "interpolation"});
  if (const toml::key* k = sec.FirstKeyWhere([&](std::string_view n) { return !Contains(keys, n); })) {
    const InputQuantity other_q = s.input_quantity == InputQuantity::kTorque
                                      ? InputQuantity::kVoltage
                                      : InputQuantity::kTorque;
    const InputChannelNames other = InputChannels(other_q);
    const std::string_view n = k->str();
    if (n.starts_with(other.ch1) || n.starts_with(other.ch2)) {
      sec.Fail(n, "is a channel of input quantity '" + std::string(InputQuantityName(other_q)) +
                      "', but the quantity is '" + quantity + "'" +
                      (sec.Node("quantity") ? "" : " (the default)") + ": its channels are " + c1 +
                      ", " + c2);
    }
    sec.Fail(n, "not used by input type '" + type + "' (its keys: " + Join(keys) + ")");
  }
  // A key that the type requires is reported at the type's line.
  const auto require = [&](std::string_view key, const std::string& what) {
    if (!sec.Node(key)) {
      ctx.Fail(sec.Dotted(key), sec.Dotted("type"), sec.Node("type"),
               "missing: input type '" + type + "' needs " + std::string(key) + " (" + what + ")");
    }
  };
  InputSignal& in = s.input;
  in = InputSignal{};
  s.input_file.clear();
  if (type == "constant") {
    in.kind = InputSignal::Kind::kConstant;
    in.value1 = sec.Finite(c1, 0);
    in.value2 = sec.Finite(c2, 0);
  } else if (type == "step") {
    in.kind = InputSignal::Kind::kStep;
    require("t_step", "the time of the step [s]");
    in.t_step = sec.Finite("t_step", 0);
    if (in.t_step < 0) sec.Fail("t_step", "must be >= 0 (got " + FormatNumber(in.t_step) + ")");
    in.before1 = sec.Finite(b1, 0);
    in.before2 = sec.Finite(b2, 0);
    in.value1 = sec.Finite(c1, 0);
    in.value2 = sec.Finite(c2, 0);
  } else {
    in.kind = InputSignal::Kind::kSeries;
    require("file", "a CSV with columns t," + c1 + "," + c2);
    in.hold = sec.Choice("interpolation", "linear", "interpolation", kInterpolations) == "hold";
    const std::string file = *sec.String("file");
    if (file.empty()) sec.Fail("file", "must not be empty");
    // A path typed on the command line is relative to where the command runs.
    std::filesystem::path path(file);
    if (path.is_relative() && !ctx.IsOverride(sec.Dotted("file"))) path = base_dir / path;
    path = path.lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      sec.Fail("file", "cannot open " + quantity + " series '" + file + "' (looked for '" +
                           path.string() + "')");
    }
    LoadSeries(path, path.string(), s.input_quantity, in);
    s.input_file = std::filesystem::absolute(path, ec).lexically_normal();
    if (ec) s.input_file = path;
  }
}

void ReadEvents(const Section& sec, Scenario& s) {
  s.pitch_limit.reset();
  if (sec.Node("pitch_limit")) {
    const double v = sec.Finite("pitch_limit", 0, /*angle=*/true);
    if (!(v > 0 && v <= std::numbers::pi)) {
      sec.Fail("pitch_limit", "must be in (0, pi] rad, got " + FormatNumber(v));
    }
    s.pitch_limit = v;
  }
  s.floor_contact = sec.Bool("floor_contact").value_or(true);
}

void ReadChecks(const Section& sec, Scenario& s) {
  s.friction_coefficient = sec.Positive("friction_coefficient", 1.0);
}

// ---------------------------------------------------------------------------------------------
// The closed-loop tables

// An array of numbers (integers or floats), each finite.
std::optional<std::vector<double>> Numbers(const Section& sec, std::string_view key) {
  const toml::node* n = sec.Node(key);
  if (!n) return std::nullopt;
  const toml::array* a = n->as_array();
  if (!a) sec.Fail(key, "wrong type: expected an array of numbers, found " + Describe(*n));
  std::vector<double> v;
  for (const toml::node& e : *a) {
    if (const auto* i = e.as_integer()) v.push_back(static_cast<double>(i->get()));
    else if (const auto* f = e.as_floating_point()) v.push_back(f->get());
    else sec.Fail(key, "entry " + std::to_string(v.size()) + ": expected a number, found " + Describe(e));
    if (!std::isfinite(v.back())) sec.Fail(key, "entry " + std::to_string(v.size() - 1) + " is not finite");
  }
  return v;
}

// "a", "a+bj", "a-bj", "bj" (also with i) -> complex; nullopt for other text.
std::optional<std::complex<double>> ParseComplex(std::string_view text) {
  std::string t;
  for (char c : text) if (c != ' ') t += c;
  if (t.empty()) return std::nullopt;
  if (t.back() != 'j' && t.back() != 'i') {
    const auto v = ParseDouble(t);
    return v ? std::optional<std::complex<double>>(*v) : std::nullopt;
  }
  t.pop_back();
  std::size_t split = std::string::npos;
  for (std::size_t k = t.size(); k-- > 1;) {
    if ((t[k] == '+' || t[k] == '-') && t[k - 1] != 'e' && t[k - 1] != 'E') { split = k; break; }
  }
  const std::string re = split == std::string::npos ? "0" : t.substr(0, split);
  std::string im = split == std::string::npos ? t : t.substr(split);
  if (im == "+" || im == "-" || im.empty()) im += "1";
  const auto r = ParseDouble(re), i = ParseDouble(im);
  if (!r || !i) return std::nullopt;
  return std::complex<double>(*r, *i);
}

std::vector<std::complex<double>> Poles(const Section& sec) {
  const toml::node* n = sec.Node("poles");
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) sec.Fail("poles", "expected an array of poles [1/s], numbers or strings like \"-3+2j\"");
  std::vector<std::complex<double>> poles;
  for (const toml::node& e : *a) {
    std::optional<std::complex<double>> p;
    if (const auto* i = e.as_integer()) p = static_cast<double>(i->get());
    else if (const auto* f = e.as_floating_point()) p = f->get();
    else if (const auto* str = e.as_string()) p = ParseComplex(str->get());
    if (!p || !std::isfinite(p->real()) || !std::isfinite(p->imag()))
      sec.Fail("poles", "entry " + std::to_string(poles.size()) + ": cannot read " + Describe(e) +
                            " as a pole (a number or a string like \"-3+2j\")");
    poles.push_back(*p);
  }
  return poles;
}

std::vector<std::pair<double, double>> Waypoints(const Section& sec) {
  const toml::node* n = sec.Node("waypoints");
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) sec.Fail("waypoints", "expected an array of [x, y] points [m]");
  std::vector<std::pair<double, double>> w;
  for (const toml::node& e : *a) {
    const toml::array* xy = e.as_array();
    std::optional<double> x, y;
    const auto num = [](const toml::node& v) -> std::optional<double> {
      if (const auto* i = v.as_integer()) return static_cast<double>(i->get());
      if (const auto* f = v.as_floating_point()) return f->get();
      return std::nullopt;
    };
    if (xy && xy->size() == 2) x = num(*xy->get(0)), y = num(*xy->get(1));
    if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y))
      sec.Fail("waypoints", "point " + std::to_string(w.size()) + ": expected [x, y] with two finite numbers, found " +
                                Describe(e));
    w.push_back({*x, *y});
  }
  if (w.empty()) sec.Fail("waypoints", "needs at least one point");
  return w;
}

double NonNegative(const Section& sec, std::string_view key, double fallback) {
  const double v = sec.Finite(key, fallback);
  if (v < 0) sec.Fail(key, "must be >= 0 (got " + FormatNumber(v) + ")");
  return v;
}

// An exception from a library constructor ("c2 must be > 0: ...") at the key its message starts
// with when that is a key of the table, else at the table's `fallback` key.
[[noreturn]] void FailAtMessageKey(const Section& sec, std::string_view fallback, const std::string& what,
                                   std::span<const std::pair<std::string_view, std::string_view>> aliases = {}) {
  std::string first = what.substr(0, what.find_first_of(" [:"));
  for (const auto& [lib, key] : aliases) {
    if (first == lib) first = std::string(key);
  }
  const std::string_view key = sec.Node(first) ? std::string_view(first) : fallback;
  if (sec.Node(key)) sec.Fail(key, what);
  sec.FailMissing(key, what);
}

void ReadController(const Section& sec, const Context& ctx, Scenario& s, control::ClosedLoopSpec& cl) {
  if (!sec.Node("type"))
    sec.FailMissing("type", "missing: the controller type (" + Join(kControllerTypes, " or ") + ")");
  const std::string type = sec.Choice("type", "", "controller type", kControllerTypes);
  control::ControllerSpec& c = cl.controller;
  c = control::ControllerSpec{};
  c.kind = *control::ParseControllerKind(type);
  std::vector<std::string_view> keys(std::begin(kControllerCommonKeys), std::end(kControllerCommonKeys));
  std::span<const std::string_view> own;
  if (type == "smc") own = kSmcKeys;
  if (type == "lqr" || type == "dlqr") own = kLqrKeys;
  if (type == "place") own = kPlaceKeys;
  if (type == "pid") own = kPidKeys;
  keys.insert(keys.end(), own.begin(), own.end());
  if (const toml::key* k = sec.FirstKeyWhere([&](std::string_view n) { return !Contains(keys, n); }))
    sec.Fail(k->str(), "not used by controller type '" + type + "' (its keys: " + Join(keys) + ")");
  (void)ctx;

  c.rate = sec.Positive("rate", c.rate);
  c.delay = NonNegative(sec, "delay", 0);
  if (c.delay > 10) sec.Fail("delay", "must be at most 10 s (got " + FormatNumber(c.delay) + ")");
  c.output = *ParseInputQuantity(sec.Choice("output", "torque", "controller output", kInputQuantities));
  if (c.output == InputQuantity::kVoltage && !s.motor)
    sec.Fail("output", "output 'voltage' needs a [motor] table (preset = one of: " + Join(MotorPresetNames()) + ")");
  if (sec.Node("torque_limit")) {
    if (c.output == InputQuantity::kVoltage)
      sec.Fail("torque_limit", "applies to output 'torque'; a voltage command is limited by [motor] V_max");
    c.torque_limit = sec.Positive("torque_limit", c.torque_limit);
  }
  if (type == "smc") {
    control::SlidingModeSpec& g = c.smc;
    g.model = *ParseVariant(sec.Choice("model", "modified", "model variant", kVariantNames));
    const std::pair<std::string_view, double*> gains[] = {
        {"c1", &g.c1}, {"c2", &g.c2}, {"c3", &g.c3}, {"k1", &g.k1}, {"k2", &g.k2}, {"k3", &g.k3},
        {"k4", &g.k4}, {"k5", &g.k5}, {"k6", &g.k6}, {"boundary_layer", &g.boundary_layer},
        {"speed_kp", &g.speed_kp}, {"max_pitch_ref", &g.max_pitch_ref}};
    for (const auto& [k, v] : gains) *v = NonNegative(sec, k, *v);
  } else if (type == "lqr" || type == "dlqr" || type == "place") {
    control::LinearFeedbackSpec& l = c.linear;
    l.integral = *control::ParseIntegralAction(sec.Choice("integral", "none", "integral action", kIntegralActions));
    if (type == "place") {
      if (!sec.Node("poles")) sec.FailMissing("poles", "missing: pole placement needs the closed-loop poles [1/s]");
      l.poles = Poles(sec);
    } else {
      if (auto q = Numbers(sec, "q")) l.q = *q;
      else if (l.integral != control::IntegralAction::kNone) l.q.push_back(1.0);
      if (auto r = Numbers(sec, "r")) l.r = *r;
    }
  } else {
    control::CascadePidSpec& g = c.pid;
    const std::pair<std::string_view, double*> gains[] = {
        {"balance_kp", &g.balance_kp},   {"balance_ki", &g.balance_ki},   {"balance_kd", &g.balance_kd},
        {"velocity_kp", &g.velocity_kp}, {"velocity_ki", &g.velocity_ki}, {"position_kp", &g.position_kp},
        {"steering_kp", &g.steering_kp}, {"steering_ki", &g.steering_ki}, {"heading_kp", &g.heading_kp},
        {"max_pitch_ref", &g.max_pitch_ref}};
    for (const auto& [k, v] : gains) *v = NonNegative(sec, k, *v);
  }
  // The design itself (Riccati, placement, gain checks, rate against bandwidth) validates the rest.
  try {
    (void)control::MakeController(c, s.params, c.output == InputQuantity::kVoltage ? s.motor : std::nullopt);
  } catch (const std::invalid_argument& e) {
    static constexpr std::pair<std::string_view, std::string_view> kAliases[] = {
        {"PlacePoles", "poles"}, {"Lqr", "q"}, {"Dlqr", "q"}, {"AugmentWithIntegrators", "integral"}};
    FailAtMessageKey(sec, "type", e.what(), kAliases);
  }
}

void ReadSensors(const Section& sec, estimation::SensorSpec& ss) {
  ss = estimation::SensorSpec{};
  ss.enabled = sec.table() != nullptr && sec.Bool("enabled").value_or(true);
  if (const toml::node* n = sec.Node("seed")) {
    const auto* i = n->as_integer();
    if (!i || i->get() < 0) sec.Fail("seed", "must be an integer >= 0, found " + Describe(*n));
    ss.seed = static_cast<std::uint64_t>(i->get());
  }
  estimation::ImuParams& imu = ss.imu;
  imu.rate = sec.Positive("imu_rate", 500);
  imu.height = sec.Finite("imu_height", 0.1);
  imu.gyro_noise = NonNegative(sec, "gyro_noise", 0);
  imu.gyro_bias = Eigen::Vector3d::Constant(sec.Finite("gyro_bias", 0));
  imu.gyro_bias_drift = NonNegative(sec, "gyro_bias_drift", 0);
  imu.accel_noise = NonNegative(sec, "accel_noise", 0);
  imu.accel_bias = Eigen::Vector3d::Constant(sec.Finite("accel_bias", 0));
  ss.encoders.rate = sec.Positive("encoder_rate", 500);
  if (const toml::node* n = sec.Node("encoder_counts")) {
    const auto* i = n->as_integer();
    if (!i || i->get() <= 0 || i->get() > (1 << 30))
      sec.Fail("encoder_counts", "must be a positive integer (counts per wheel revolution), found " + Describe(*n));
    ss.encoders.counts_per_rev = static_cast<int>(i->get());
  }
}

void ReadEstimator(const Section& sec, const estimation::SensorSpec& sensors, estimation::EstimatorSpec& es) {
  es = estimation::EstimatorSpec{};
  es.kind = *estimation::ParseEstimatorKind(sec.Choice("type", "true_state", "estimator type", kEstimatorTypes));
  if (es.kind != estimation::EstimatorKind::kTrueState && !sensors.enabled)
    sec.Fail("type", "estimator '" + std::string(estimation::EstimatorKindName(es.kind)) +
                         "' needs sensors: add a [sensors] table (or enabled = true)");
  es.params.time_constant = sec.Positive("time_constant", es.params.time_constant);
  es.accel_pitch_std = sec.Positive("accel_pitch_std", es.accel_pitch_std);
  es.initial_bias_std = sec.Positive("initial_bias_std", es.initial_bias_std);
  es.accel_inflation = NonNegative(sec, "accel_inflation", es.accel_inflation);
  es.params.heading_rate = sec.Choice("heading_rate", "encoders", "heading-rate source", kHeadingRateSources) == "gyro"
                               ? estimation::HeadingRateSource::kGyro
                               : estimation::HeadingRateSource::kEncoders;
  if (const toml::node* n = sec.Node("rate_window")) {
    const auto* i = n->as_integer();
    if (!i || i->get() < 1 || i->get() > 1000)
      sec.Fail("rate_window", "must be an integer in [1, 1000] (encoder periods), found " + Describe(*n));
    es.params.rate_window = static_cast<int>(i->get());
  }
}

void ReadDisturbance(const Section& sec, const Scenario& s, control::DisturbanceSpec& d) {
  d = control::DisturbanceSpec{};
  const auto any = [&](std::initializer_list<std::string_view> keys) {
    for (std::string_view k : keys) if (sec.Node(k)) return true;
    return false;
  };
  if (any({"push_time", "push_duration", "push_force_x", "push_force_y", "push_height"})) {
    control::PushSpec p;
    if (!sec.Node("push_time")) sec.FailMissing("push_time", "missing: a push needs its start time [s]");
    p.t = NonNegative(sec, "push_time", 0);
    p.duration = sec.Positive("push_duration", p.duration);
    p.force_x = sec.Finite("push_force_x", 0);
    p.force_y = sec.Finite("push_force_y", 0);
    p.height = sec.Finite("push_height", s.params.h);
    d.push = p;
  }
  if (any({"payload_time", "payload_mass", "payload_height"})) {
    control::PayloadSpec p;
    if (!sec.Node("payload_mass")) sec.FailMissing("payload_mass", "missing: the payload's mass [kg]");
    p.t = NonNegative(sec, "payload_time", 0);
    p.mass = sec.Finite("payload_mass", 0);
    p.height = sec.Finite("payload_height", s.params.h);
    try {
      (void)WithPayload(s.params, p.mass, p.height);
    } catch (const std::invalid_argument& e) {
      sec.Fail("payload_mass", e.what());
    }
    d.payload = p;
  }
  d.slope = sec.Finite("slope", 0, /*angle=*/true);
  if (!(std::abs(d.slope) < std::numbers::pi / 2)) sec.Fail("slope", "must be in (-pi/2, pi/2) rad");
  d.slope_direction = sec.Finite("slope_direction", 0, /*angle=*/true);
}

void ReadReference(const Section& sec, control::ReferenceSpec& r) {
  r = control::ReferenceSpec{};
  r.t_step = NonNegative(sec, "t_step", 0);
  r.gamma = sec.Finite("gamma", 0, /*angle=*/true);
  r.u = sec.Finite("u", 0);
  if (sec.Node("position")) {
    if (sec.Node("u")) sec.Fail("position", "give either position or u, not both");
    r.position = sec.Finite("position", 0);
  }
  r.theta_dot = sec.Finite("theta_dot", 0, /*angle=*/true);
  if (sec.Node("theta")) {
    if (sec.Node("theta_dot")) sec.Fail("theta", "give either theta or theta_dot, not both");
    r.theta = sec.Finite("theta", 0, /*angle=*/true);
  }
  if (sec.Node("waypoints")) {
    for (std::string_view k : {"u", "position", "theta", "theta_dot"})
      if (sec.Node(k)) sec.Fail(k, "a waypoint path sets the speed and heading itself (use speed)");
    r.waypoints = Waypoints(sec);
  }
  r.speed = sec.Finite("speed", r.speed);
  r.lookahead = sec.Positive("lookahead", r.lookahead);
  r.arrive_radius = sec.Positive("arrive_radius", r.arrive_radius);
}

void ReadClosedLoop(const toml::table& root, const Context& ctx, Scenario& s) {
  const Section controller(ctx, root, "controller");
  if (!controller.table()) {
    for (std::string_view t : kLoopTables) {
      const Section sec(ctx, root, t);
      if (sec.table())
        ctx.Fail(std::string(t), sec.table(), "[" + std::string(t) + "] needs a [controller] table (the closed loop)");
    }
    s.closed_loop.reset();
    return;
  }
  if (const Section in(ctx, root, "input"); in.table())
    ctx.Fail("input", in.table(), "[input] cannot be combined with [controller]: the controller drives the wheels");
  control::ClosedLoopSpec cl;
  ReadController(controller, ctx, s, cl);
  const Section sensors(ctx, root, "sensors");
  ReadSensors(sensors, cl.sensors);
  ReadEstimator(Section(ctx, root, "estimator"), cl.sensors, cl.estimator);
  ReadDisturbance(Section(ctx, root, "disturbance"), s, cl.disturbance);
  ReadReference(Section(ctx, root, "reference"), cl.reference);
  if (cl.sensors.enabled) {
    static constexpr std::pair<std::string_view, std::string_view> kAliases[] = {
        {"imu.rate", "imu_rate"},           {"imu.height", "imu_height"},
        {"imu.gyro_noise", "gyro_noise"},   {"imu.gyro_bias", "gyro_bias"},
        {"imu.gyro_bias_drift", "gyro_bias_drift"}, {"imu.accel_noise", "accel_noise"},
        {"imu.accel_bias", "accel_bias"},   {"encoders.rate", "encoder_rate"},
        {"encoders.counts_per_rev", "encoder_counts"}};
    try {
      estimation::Estimation check(cl.sensors, cl.estimator, s.params, s.initial);
    } catch (const std::invalid_argument& e) {
      FailAtMessageKey(sensors, "enabled", e.what(), kAliases);
    }
  }
  s.input_quantity = cl.controller.output;
  s.input = InputSignal{};
  s.input_file.clear();
  s.closed_loop = std::move(cl);
}

// The table and key a TOML syntax error is on, read from the text (best effort; "" if unclear).
std::string KeyAtLine(std::string_view text, int line) {
  const auto bare = [](std::string_view k) {
    return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    });
  };
  std::string table;
  int n = 0;
  for (std::size_t start = 0; start <= text.size(); ++n) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view l = Trim(text.substr(start, end - start));
    start = end + 1;
    if (n + 1 == line) {
      if (!l.empty() && l.front() == '[') {
        std::string_view h = l;
        while (!h.empty() && (h.front() == '[' || h.front() == ' ')) h.remove_prefix(1);
        h = h.substr(0, h.find(']'));
        return bare(Trim(h)) ? std::string(Trim(h)) : std::string();
      }
      const std::string_view k = Trim(l.substr(0, l.find('=')));
      if (l.find('=') == std::string_view::npos || !bare(k)) return "";
      return table.empty() ? std::string(k) : table + "." + std::string(k);
    }
    if (!l.empty() && l.front() == '[') {
      std::string_view h = l;
      while (!h.empty() && h.front() == '[') h.remove_prefix(1);
      h = h.substr(0, h.find(']'));
      table = std::string(Trim(h));
    }
    if (end == text.size()) break;
  }
  return "";
}

// Kept identical to examples/ghaffari2015_table6.toml (a test compares them), so the default run
// and the documented example cannot drift apart.
constexpr std::string_view kDefaultScenario = R"toml(# Ghaffari, Shariati, Shamekhi (2015), Nonlinear Dynamics: the open-loop case of Table 6.
# No motor torque; the robot starts with its chassis horizontal, rolling forward and turning.
# This file is also the built-in default scenario (twip::DefaultScenarioText()).

[scenario]
name = "table6-open-loop"
description = "Ghaffari et al. (2015), Table 6: free response"

[robot]
preset = "ghaffari2015"        # Table 5

[model]
variant = "modified"           # the paper's MM; "conventional" drops m_ch*h*theta_dot*u*sin(gamma)

[initial]                      # the others (x, y, theta, phi1, phi2) are 0
gamma = "pi/2"                 # chassis pitch [rad]: horizontal
u = 4.0                        # forward speed [m/s]
theta_dot = "pi/5"             # heading rate [rad/s]
gamma_dot = "pi/10"            # pitch rate [rad/s]

[simulation]
duration = 100.0               # [s]
output_step = 0.01             # [s]
integrator = "dopri5"
rtol = 1e-10
atol = 1e-12
step = 1e-3                    # initial step [s]
max_step = 0.01                # [s]

[input]
type = "constant"
tau1 = 0.0                     # [N m]
tau2 = 0.0                     # [N m]

[events]
# No pitch limit: the free chassis is meant to swing through large angles.
floor_contact = true           # never fires for this robot: h + h' = 0.25 m < r_w = 0.3 m

[checks]
friction_coefficient = 1.0
)toml";

// "name = value  # unit" for every numeric field of [robot] or [motor].
template <class P, class Field>
void WriteFields(std::ostream& o, std::span<const Field> fields, const P& params) {
  for (const Field& f : fields) {
    o << f.name << " = " << FormatTomlFloat(params.*f.member) << "  # " << f.unit << "\n";
  }
}

std::string FormatWhat(const std::string& file, int line, const std::string& key,
                       const std::string& message, const std::string& override_text) {
  std::string out = file == "--set" ? "--set " + override_text : file;
  if (file != "--set" && line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

ScenarioError::ScenarioError(std::string file_, int line_, std::string key_, std::string message_,
                             std::string override_text_)
    : std::runtime_error(FormatWhat(file_, line_, key_, message_, override_text_)),
      file(std::move(file_)),
      line(line_),
      key(std::move(key_)),
      message(std::move(message_)),
      override_text(std::move(override_text_)) {}

std::string_view DefaultScenarioText() { return kDefaultScenario; }

std::string_view IntegratorName(IntegratorKind k) {
  return k == IntegratorKind::kRk4 ? "rk4" : "dopri5";
}

std::optional<IntegratorKind> ParseIntegrator(std::string_view name) {
  if (name == "rk4") return IntegratorKind::kRk4;
  if (name == "dopri5") return IntegratorKind::kDormandPrince54;
  return std::nullopt;
}

std::optional<double> ParsePiExpression(std::string_view text) {
  std::string_view s = Trim(text);
  double sign = 1;
  if (!s.empty() && s.front() == '-') sign = -1, s = Trim(s.substr(1));
  double factor = 1;
  if (const std::size_t star = s.find('*'); star != std::string_view::npos) {
    const std::string_view ft = Trim(s.substr(0, star));
    const std::optional<double> f = ParseDouble(ft);
    if (!f || ft.front() == '+' || ft.front() == '-') return std::nullopt;
    factor = *f;
    s = Trim(s.substr(star + 1));
  }
  if (s.substr(0, 2) != "pi") return std::nullopt;
  s = Trim(s.substr(2));
  double divisor = 1;
  if (!s.empty()) {
    if (s.front() != '/') return std::nullopt;
    const std::string_view d = Trim(s.substr(1));
    const std::optional<double> v = ParseDouble(d);
    if (!v || d.front() == '+' || d.front() == '-' || *v == 0) return std::nullopt;
    divisor = *v;
  }
  // (k*pi)/d in this order: "pi/5" gives exactly M_PI/5 and "-3*pi/4" exactly -3*M_PI/4.
  const double value = sign * (factor * std::numbers::pi) / divisor;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

namespace {

toml::table ParseText(std::string_view toml_text, std::string_view source_name) {
  try {
    return toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    const int line = static_cast<int>(e.source().begin.line);
    throw ScenarioError(std::string(source_name), line, KeyAtLine(toml_text, line),
                        "TOML syntax error at column " + std::to_string(e.source().begin.column) +
                            ": " + std::string(e.description()));
  }
}

// ParseScenario after the text is parsed: the overrides, the key check, the tables.
Scenario BuildScenario(toml::table& root, Context& ctx, std::span<const std::string> overrides,
                       const std::filesystem::path& base_dir) {
  for (const std::string& o : overrides) ApplyOverride(root, ctx, o);
  CheckKeys(root, ctx);

  Scenario s;
  s.source = ctx.source();
  ReadScenarioTable(Section(ctx, root, "scenario"), s);
  ReadRobot(Section(ctx, root, "robot"), ctx, s);
  ReadMotor(Section(ctx, root, "motor"), ctx, s);
  ReadModel(Section(ctx, root, "model"), s);
  ReadInitial(Section(ctx, root, "initial"), s);
  ReadSimulation(Section(ctx, root, "simulation"), s);
  ReadInput(Section(ctx, root, "input"), ctx, base_dir, s);
  ReadEvents(Section(ctx, root, "events"), s);
  ReadChecks(Section(ctx, root, "checks"), s);
  ReadClosedLoop(root, ctx, s);
  return s;
}

}  // namespace

Scenario ParseScenario(std::string_view toml_text, std::string_view source_name,
                       std::span<const std::string> overrides,
                       const std::filesystem::path& base_dir) {
  Context ctx(source_name);
  toml::table root = ParseText(toml_text, source_name);
  return BuildScenario(root, ctx, overrides, base_dir);
}

// The parsed text with the fixed overrides applied, or what that threw (rethrown by With, so
// that every scenario made from the template fails as ParseScenario would). The text and the
// fixed overrides are kept for the errors of With (see there).
struct ScenarioTemplate::Parsed {
  explicit Parsed(std::string_view source_name) : ctx(source_name) {}
  std::string text, source_name;
  std::vector<std::string> fixed;
  toml::table root;
  Context ctx;
  std::filesystem::path base_dir;
  std::exception_ptr error;
};

ScenarioTemplate::ScenarioTemplate(std::string_view toml_text, std::string_view source_name,
                                   std::span<const std::string> fixed_overrides,
                                   const std::filesystem::path& base_dir) {
  auto p = std::make_shared<Parsed>(source_name);
  p->text = std::string(toml_text);
  p->source_name = std::string(source_name);
  p->fixed.assign(fixed_overrides.begin(), fixed_overrides.end());
  p->base_dir = base_dir;
  try {
    p->root = ParseText(toml_text, source_name);
    for (const std::string& o : fixed_overrides) ApplyOverride(p->root, p->ctx, o);
  } catch (...) {
    p->error = std::current_exception();
  }
  parsed_ = std::move(p);
}

Scenario ScenarioTemplate::With(std::span<const std::string> overrides) const {
  const Parsed& p = *parsed_;
  if (p.error) std::rethrow_exception(p.error);
  try {
    toml::table root = p.root;  // a copy: ~30 k instructions against ~400 k for a parse
    Context ctx = p.ctx;
    return BuildScenario(root, ctx, overrides, p.base_dir);
  } catch (...) {
    // toml++ does not copy a node's source region, so an error found in the copy has lost its
    // line (and, where several keys are wrong, which comes first). Line numbers only matter for
    // errors, so the text is parsed afresh to throw exactly ParseScenario's error.
    std::vector<std::string> all = p.fixed;
    all.insert(all.end(), overrides.begin(), overrides.end());
    return ParseScenario(p.text, p.source_name, all, p.base_dir);
  }
}

std::string CheckOverrideKey(std::string_view key) { return OverrideKeyProblem(key); }

Scenario LoadScenario(const std::filesystem::path& path, std::span<const std::string> overrides) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    const std::string why =
        std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
    throw ScenarioError(path.string(), 0, "", "cannot read the scenario file: " + why);
  }
  std::ostringstream text;
  text << f.rdbuf();
  return ParseScenario(text.str(), path.string(), overrides, path.parent_path());
}

namespace {
void WriteInput(std::ostream& o, const Scenario& s) {
  o << "[input]\n";
  const InputSignal& in = s.input;
  const InputChannelNames ch = InputChannels(s.input_quantity);
  const std::string quantity = "quantity = " + QuoteToml(InputQuantityName(s.input_quantity)) + "\n";
  switch (in.kind) {
    case InputSignal::Kind::kConstant:
      o << "type = \"constant\"\n"
        << quantity
        << ch.ch1 << " = " << FormatTomlFloat(in.value1) << "\n"
        << ch.ch2 << " = " << FormatTomlFloat(in.value2) << "\n";
      break;
    case InputSignal::Kind::kStep:
      o << "type = \"step\"\n"
        << quantity
        << "t_step = " << FormatTomlFloat(in.t_step) << "\n"
        << ch.ch1 << "_before = " << FormatTomlFloat(in.before1) << "\n"
        << ch.ch2 << "_before = " << FormatTomlFloat(in.before2) << "\n"
        << ch.ch1 << " = " << FormatTomlFloat(in.value1) << "\n"
        << ch.ch2 << " = " << FormatTomlFloat(in.value2) << "\n";
      break;
    case InputSignal::Kind::kSeries:
      o << "type = \"series\"\n"
        << quantity
        << "file = " << QuoteToml(s.input_file.string()) << "\n"
        << "interpolation = " << (in.hold ? "\"hold\"" : "\"linear\"") << "\n";
      break;
  }
}

std::string TomlArray(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + FormatTomlFloat(v[i]);
  return out + "]";
}

void WriteClosedLoop(std::ostream& o, const control::ClosedLoopSpec& cl) {
  const control::ControllerSpec& c = cl.controller;
  o << "\n[controller]\n"
    << "type = " << QuoteToml(control::ControllerKindName(c.kind)) << "\n"
    << "rate = " << FormatTomlFloat(c.rate) << "\n"
    << "delay = " << FormatTomlFloat(c.delay) << "\n"
    << "output = " << QuoteToml(InputQuantityName(c.output)) << "\n";
  if (c.output == InputQuantity::kTorque && std::isfinite(c.torque_limit))
    o << "torque_limit = " << FormatTomlFloat(c.torque_limit) << "\n";
  switch (c.kind) {
    case control::ControllerKind::kSlidingMode: {
      const control::SlidingModeSpec& g = c.smc;
      o << "model = " << QuoteToml(VariantName(g.model)) << "\n";
      const std::pair<const char*, double> v[] = {
          {"c1", g.c1}, {"c2", g.c2}, {"c3", g.c3}, {"k1", g.k1}, {"k2", g.k2}, {"k3", g.k3},
          {"k4", g.k4}, {"k5", g.k5}, {"k6", g.k6}, {"boundary_layer", g.boundary_layer},
          {"speed_kp", g.speed_kp}, {"max_pitch_ref", g.max_pitch_ref}};
      for (const auto& [k, x] : v) o << k << " = " << FormatTomlFloat(x) << "\n";
      break;
    }
    case control::ControllerKind::kLqr:
    case control::ControllerKind::kDiscreteLqr:
      o << "q = " << TomlArray(c.linear.q) << "\n"
        << "r = " << TomlArray(c.linear.r) << "\n"
        << "integral = " << QuoteToml(control::IntegralActionName(c.linear.integral)) << "\n";
      break;
    case control::ControllerKind::kPolePlacement: {
      o << "poles = [";
      for (std::size_t i = 0; i < c.linear.poles.size(); ++i) {
        const auto& p = c.linear.poles[i];
        std::string t = FormatNumber(p.real());
        if (p.imag() != 0) t += (p.imag() > 0 ? "+" : "") + FormatNumber(p.imag()) + "j";
        o << (i ? ", " : "") << QuoteToml(t);
      }
      o << "]\n"
        << "integral = " << QuoteToml(control::IntegralActionName(c.linear.integral)) << "\n";
      break;
    }
    case control::ControllerKind::kCascadePid: {
      const control::CascadePidSpec& g = c.pid;
      const std::pair<const char*, double> v[] = {
          {"balance_kp", g.balance_kp},   {"balance_ki", g.balance_ki},   {"balance_kd", g.balance_kd},
          {"velocity_kp", g.velocity_kp}, {"velocity_ki", g.velocity_ki}, {"position_kp", g.position_kp},
          {"steering_kp", g.steering_kp}, {"steering_ki", g.steering_ki}, {"heading_kp", g.heading_kp},
          {"max_pitch_ref", g.max_pitch_ref}};
      for (const auto& [k, x] : v) o << k << " = " << FormatTomlFloat(x) << "\n";
      break;
    }
  }
  if (cl.sensors.enabled) {
    const estimation::SensorSpec& ss = cl.sensors;
    o << "\n[sensors]\n"
      << "seed = " << ss.seed << "\n"
      << "imu_rate = " << FormatTomlFloat(ss.imu.rate) << "\n"
      << "imu_height = " << FormatTomlFloat(ss.imu.height) << "\n"
      << "gyro_noise = " << FormatTomlFloat(ss.imu.gyro_noise) << "\n"
      << "gyro_bias = " << FormatTomlFloat(ss.imu.gyro_bias.x()) << "\n"
      << "gyro_bias_drift = " << FormatTomlFloat(ss.imu.gyro_bias_drift) << "\n"
      << "accel_noise = " << FormatTomlFloat(ss.imu.accel_noise) << "\n"
      << "accel_bias = " << FormatTomlFloat(ss.imu.accel_bias.x()) << "\n"
      << "encoder_rate = " << FormatTomlFloat(ss.encoders.rate) << "\n"
      << "encoder_counts = " << ss.encoders.counts_per_rev << "\n";
  }
  o << "\n[estimator]\n"
    << "type = " << QuoteToml(estimation::EstimatorKindName(cl.estimator.kind)) << "\n"
    << "time_constant = " << FormatTomlFloat(cl.estimator.params.time_constant) << "\n"
    << "heading_rate = "
    << (cl.estimator.params.heading_rate == estimation::HeadingRateSource::kGyro ? "\"gyro\"" : "\"encoders\"")
    << "\n"
    << "rate_window = " << cl.estimator.params.rate_window << "\n"
    << "accel_pitch_std = " << FormatTomlFloat(cl.estimator.accel_pitch_std) << "\n"
    << "initial_bias_std = " << FormatTomlFloat(cl.estimator.initial_bias_std) << "\n"
    << "accel_inflation = " << FormatTomlFloat(cl.estimator.accel_inflation) << "\n";
  const control::DisturbanceSpec& d = cl.disturbance;
  o << "\n[disturbance]\n";
  if (d.push) {
    o << "push_time = " << FormatTomlFloat(d.push->t) << "\n"
      << "push_duration = " << FormatTomlFloat(d.push->duration) << "\n"
      << "push_force_x = " << FormatTomlFloat(d.push->force_x) << "\n"
      << "push_force_y = " << FormatTomlFloat(d.push->force_y) << "\n"
      << "push_height = " << FormatTomlFloat(d.push->height) << "\n";
  }
  if (d.payload) {
    o << "payload_time = " << FormatTomlFloat(d.payload->t) << "\n"
      << "payload_mass = " << FormatTomlFloat(d.payload->mass) << "\n"
      << "payload_height = " << FormatTomlFloat(d.payload->height) << "\n";
  }
  o << "slope = " << FormatTomlFloat(d.slope) << "\n"
    << "slope_direction = " << FormatTomlFloat(d.slope_direction) << "\n";
  const control::ReferenceSpec& r = cl.reference;
  o << "\n[reference]\n"
    << "t_step = " << FormatTomlFloat(r.t_step) << "\n"
    << "gamma = " << FormatTomlFloat(r.gamma) << "\n";
  if (!r.waypoints.empty()) {
    o << "waypoints = [";
    for (std::size_t i = 0; i < r.waypoints.size(); ++i)
      o << (i ? ", " : "") << "[" << FormatTomlFloat(r.waypoints[i].first) << ", "
        << FormatTomlFloat(r.waypoints[i].second) << "]";
    o << "]\n";
  } else {
    if (r.position) o << "position = " << FormatTomlFloat(*r.position) << "\n";
    else o << "u = " << FormatTomlFloat(r.u) << "\n";
    if (r.theta) o << "theta = " << FormatTomlFloat(*r.theta) << "\n";
    else o << "theta_dot = " << FormatTomlFloat(r.theta_dot) << "\n";
  }
  o << "speed = " << FormatTomlFloat(r.speed) << "\n"
    << "lookahead = " << FormatTomlFloat(r.lookahead) << "\n"
    << "arrive_radius = " << FormatTomlFloat(r.arrive_radius) << "\n";
}

}  // namespace

std::string ToToml(const Scenario& s) {
  std::ostringstream o;
  std::string source = s.source;
  std::replace(source.begin(), source.end(), '\n', ' ');
  o << "# Resolved scenario" << (source.empty() ? "" : " from " + source)
    << ": every field, parameters spelled out.\n";
  o << "[scenario]\n"
    << "name = " << QuoteToml(s.name) << "\n"
    << "description = " << QuoteToml(s.description) << "\n\n";
  o << "[robot]\n"
    << "preset = " << QuoteToml(s.preset) << "\n";
  WriteFields(o, ParamFields(), s.params);
  if (s.motor) {
    o << "\n[motor]\n"
      << "preset = " << QuoteToml(s.motor_preset) << "\n";
    WriteFields(o, drive::MotorParamFields(), *s.motor);
    o << "back_emf_side = " << QuoteToml(drive::BackEmfSideName(s.motor->back_emf_side)) << "\n";
  }
  o << "\n[model]\n"
    << "variant = " << QuoteToml(VariantName(s.variant)) << "\n\n";
  o << "[initial]\n";
  for (int i = 0; i < kStateSize; ++i) {
    o << kStateNames[i] << " = " << FormatTomlFloat(s.initial[i]) << "  # " << kStateUnits[i]
      << "\n";
  }
  o << "\n[simulation]\n"
    << "duration = " << FormatTomlFloat(s.duration) << "\n"
    << "output_step = " << FormatTomlFloat(s.output_step) << "\n"
    << "integrator = " << QuoteToml(IntegratorName(s.integrator)) << "\n"
    << "step = " << FormatTomlFloat(s.step) << "\n"
    << "rtol = " << FormatTomlFloat(s.rtol) << "\n"
    << "atol = " << FormatTomlFloat(s.atol) << "\n"
    << "max_step = " << FormatTomlFloat(s.max_step) << "\n\n";
  if (!s.closed_loop) WriteInput(o, s);
  o << "\n[events]\n";
  if (s.pitch_limit) o << "pitch_limit = " << FormatTomlFloat(*s.pitch_limit) << "\n";
  o << "floor_contact = " << (s.floor_contact ? "true" : "false") << "\n\n";
  o << "[checks]\n"
    << "friction_coefficient = " << FormatTomlFloat(s.friction_coefficient) << "\n";
  if (s.closed_loop) WriteClosedLoop(o, *s.closed_loop);
  return o.str();
}

}  // namespace twip
