#include "document.hpp"

#include <algorithm>
#include <cctype>
#include <memory>

#include "twip/common/field_visitors.hpp"
#include "twip/common/text.hpp"

namespace twip::scenario::detail {
namespace {

using common::FormatShortest;
using common::Join;
using common::QuoteToml;
using common::Suggest;
using common::Trim;

bool Contains(std::span<const std::string_view> list, std::string_view s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

// Every table with its keys: the spec's field lists (every configuration) and the file format's
// own keys.
struct Schema {
  std::vector<std::string_view> tables;
  std::map<std::string_view, std::vector<std::string_view>, std::less<>> keys;

  Schema() {
    sim::RunSpec full;
    full.plant.motor = drive::MotorParams{};
    full.loop.emplace();
    common::FieldLister lister;
    sim::VisitSections(full, lister);
    tables.push_back("scenario");
    keys["scenario"] = {"name", "description"};
    for (const common::ListedField& f : lister.fields()) {
      if (!keys.count(f.section)) {
        tables.push_back(Intern(f.section));
        keys[tables.back()] = {};
      }
    }
    for (std::string_view t : tables) {
      if (t == "scenario") continue;
      std::vector<std::string_view>& k = keys[t];
      if (t == "robot" || t == "motor") k.push_back("preset");
      for (std::string_view key : lister.Keys(t)) k.push_back(key);
      if (t == "input") k.insert(k.end() - 1, "file");  // before interpolation
    }
  }

  std::string_view Intern(const std::string& s) {
    names.push_back(std::make_unique<std::string>(s));
    return *names.back();
  }
  std::vector<std::unique_ptr<std::string>> names;
};

const Schema& TheSchema() {
  static const Schema schema;
  return schema;
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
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

}  // namespace

std::span<const std::string_view> TableNames() { return TheSchema().tables; }

std::span<const std::string_view> KeysOf(std::string_view table) {
  const auto& keys = TheSchema().keys;
  const auto it = keys.find(table);
  return it == keys.end() ? std::span<const std::string_view>() : it->second;
}

std::string UnknownTableMessage(std::string_view name) {
  return "unknown table [" + std::string(name) + "]" + Suggest(name, TableNames()) +
         " (valid tables: " + Join(TableNames()) + ")";
}

std::string UnknownKeyMessage(std::string_view table, std::string_view key) {
  const auto keys = KeysOf(table);
  return "unknown key '" + std::string(key) + "' in [" + std::string(table) + "]" +
         Suggest(key, keys) + " (valid keys: " + Join(keys) + ")";
}

std::string Describe(const toml::node& n) {
  std::string out = TypeName(n);
  if (const auto* s = n.as_string()) {
    std::string v = s->get();
    if (v.size() > 40) v = v.substr(0, 37) + "...";
    out += " " + QuoteToml(v);
  } else if (const auto* i = n.as_integer()) {
    out += " " + std::to_string(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    out += " " + FormatShortest(f->get());
  } else if (const auto* b = n.as_boolean()) {
    out += b->get() ? " true" : " false";
  }
  return out;
}

ScenarioError Context::Error(std::string_view key, std::string_view located_at,
                             const toml::node* node, const std::string& message) const {
  if (const auto it = overridden_.find(located_at); it != overridden_.end())
    return ScenarioError("--set", 0, std::string(key), message, it->second);
  return ScenarioError(source_, node ? static_cast<int>(node->source().begin.line) : 0,
                       std::string(key), message);
}

ScenarioError Context::MissingError(std::string_view table, std::string_view key,
                                    const toml::table* tbl, const std::string& message) const {
  const std::string dotted = std::string(table) + "." + std::string(key);
  if (const auto it = created_tables_.find(table); it != created_tables_.end())
    return ScenarioError("--set", 0, dotted, message, it->second);
  return ScenarioError(source_, tbl ? static_cast<int>(tbl->source().begin.line) : 0, dotted,
                       message);
}

int Section::Line(std::string_view key) const {
  const toml::node* n = Node(key);
  if (!n || ctx_.IsOverride(Dotted(key))) return 0;
  return static_cast<int>(n->source().begin.line);
}

std::optional<double> Section::Number(std::string_view key, bool angle) const {
  const toml::node* n = Node(key);
  if (!n) return std::nullopt;
  if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n->as_floating_point()) return f->get();
  if (const auto* s = n->as_string(); s && angle) {
    if (const auto v = common::ParsePiExpression(s->get())) return v;
    Fail(key, "cannot read " + QuoteToml(s->get()) +
                  " as an angle: expected a number or a string of the form "
                  "[-][NUMBER*]pi[/NUMBER], e.g. \"pi/5\" or \"-3*pi/4\"");
  }
  Fail(key, std::string("wrong type: expected ") +
                (angle ? "a number or a string such as \"pi/5\"" : "a number") + ", found " +
                Describe(*n));
}

std::optional<std::string> Section::String(std::string_view key) const {
  const toml::node* n = Node(key);
  if (!n) return std::nullopt;
  if (const auto* s = n->as_string()) return s->get();
  Fail(key, "wrong type: expected a string, found " + Describe(*n));
}

const toml::key* Section::FirstKeyWhere(const std::function<bool(std::string_view)>& pred) const {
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

void ApplyOverride(toml::table& root, Context& ctx, const std::string& text) {
  const auto fail = [&](std::string_view key, const std::string& message) {
    throw ScenarioError("--set", 0, std::string(key), message, text);
  };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    fail(Trim(text),
         "expected KEY=VALUE with KEY of the form table.key, e.g. "
         "model.variant=conventional");
  }
  const std::string key(Trim(std::string_view(text).substr(0, eq)));
  const std::string value(Trim(std::string_view(text).substr(eq + 1)));
  if (const std::string why = OverrideKeyProblem(key); !why.empty()) fail(key, why);
  const std::size_t dot = key.find('.');
  const std::string table_name = key.substr(0, dot);
  const std::string leaf = key.substr(dot + 1);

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
            v.is_table()
                ? UnknownTableMessage(name)
                : "unknown top-level key '" + name + "'; keys belong in a table" +
                      Suggest(name, TableNames()) + " (valid tables: " + Join(TableNames()) + ")"});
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

}  // namespace twip::scenario::detail

namespace twip::scenario {

std::string CheckOverrideKey(std::string_view key) { return detail::OverrideKeyProblem(key); }

}  // namespace twip::scenario
