// The parsed TOML document of a scenario and where its errors point: which keys came from --set
// (their errors name the override, not a line), which tables an override created, and the typed
// getters of one table. Internal to src/scenario.
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twip/scenario/scenario.hpp"

namespace twip::scenario {

/// What a scenario was read from: enough to read it again and find the line of a field.
struct Origin {
  std::shared_ptr<const std::string> text;
  std::string source_name;
  std::vector<std::string> overrides;  ///< all of them, in order
  std::filesystem::path base_dir;
};

namespace detail {

/// The table names of a scenario file, in order.
std::span<const std::string_view> TableNames();
/// Keys of a table (every configuration); empty for an unknown table.
std::span<const std::string_view> KeysOf(std::string_view table);
std::string UnknownTableMessage(std::string_view name);
std::string UnknownKeyMessage(std::string_view table, std::string_view key);

/// "string \"abc\"", "integer 3", "table": the found side of a type error.
std::string Describe(const toml::node& n);

/// Which keys came from --set, so their errors name the override instead of a file line.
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

  /// The error for `key`, located at `located_at` (a dotted key; its override, else `node`'s
  /// line).
  ScenarioError Error(std::string_view key, std::string_view located_at, const toml::node* node,
                      const std::string& message) const;
  /// The error for a key that is absent: at its table's header, or at the override that created
  /// the table, or with no line when the table is absent too.
  ScenarioError MissingError(std::string_view table, std::string_view key, const toml::table* tbl,
                             const std::string& message) const;

  [[noreturn]] void Fail(std::string_view key, std::string_view located_at, const toml::node* node,
                         const std::string& message) const {
    throw Error(key, located_at, node, message);
  }
  [[noreturn]] void Fail(std::string_view key, const toml::node* node,
                         const std::string& message) const {
    throw Error(key, key, node, message);
  }
  [[noreturn]] void FailMissing(std::string_view table, std::string_view key,
                                const toml::table* tbl, const std::string& message) const {
    throw MissingError(table, key, tbl, message);
  }

 private:
  std::string source_;
  std::map<std::string, std::string, std::less<>> overridden_;      // "t.k" -> "t.k=VALUE"
  std::map<std::string, std::string, std::less<>> created_tables_;  // "t" -> first "t.k=VALUE"
};

/// One table of the document, with typed getters that throw precise errors.
class Section {
 public:
  Section(const Context& ctx, const toml::table& root, std::string_view name)
      : ctx_(ctx), name_(name), table_(root.get_as<toml::table>(name)) {}

  const Context& ctx() const { return ctx_; }
  const toml::table* table() const { return table_; }
  const std::string& name() const { return name_; }
  const toml::node* Node(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }
  std::string Dotted(std::string_view key) const { return name_ + "." + std::string(key); }
  /// The line of `key` (0 for an override or an absent key).
  int Line(std::string_view key) const;

  [[noreturn]] void Fail(std::string_view key, const std::string& message) const {
    ctx_.Fail(Dotted(key), Node(key), message);
  }
  [[noreturn]] void FailMissing(std::string_view key, const std::string& message) const {
    ctx_.FailMissing(name_, key, table_, message);
  }

  /// A number (integer or float); with `angle`, also a "pi/5"-style string.
  std::optional<double> Number(std::string_view key, bool angle = false) const;
  std::optional<std::string> String(std::string_view key) const;

  /// The first key in document order (overrides first) that `pred` accepts, or nullptr.
  const toml::key* FirstKeyWhere(const std::function<bool(std::string_view)>& pred) const;

 private:
  const Context& ctx_;
  std::string name_;
  const toml::table* table_;
};

/// Parses TOML text; a syntax error is a ScenarioError at its line and key.
toml::table ParseText(std::string_view toml_text, std::string_view source_name);

/// Applies one "table.key=VALUE" override to the document.
void ApplyOverride(toml::table& root, Context& ctx, const std::string& text);

/// Unknown tables and keys anywhere, reporting the first one in the file.
void CheckKeys(const toml::table& root, const Context& ctx);

/// Reads the scenario of the document (overrides applied, keys checked) and validates it;
/// `origin` is kept in the result for Locate.
Scenario ReadScenario(const toml::table& root, const Context& ctx,
                      const std::filesystem::path& base_dir, std::shared_ptr<const Origin> origin);

/// The ScenarioError of `error` in the document `root` read as `s`.
ScenarioError LocateIn(const toml::table& root, const Context& ctx, const Scenario& s,
                       const FieldError& error);

}  // namespace detail
}  // namespace twip::scenario
