#include "twip/sweep/sweep_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "twip/common/text.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sweep/sampler.hpp"
#include "twip/sweep/statistics.hpp"

namespace twip::sweep {

namespace {

class Parser {
 public:
  Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& message) const {
    throw scenario::ScenarioError(file_, line, key, message);
  }
  [[noreturn]] void Fail(const toml::node& n, const std::string& key,
                         const std::string& message) const {
    Fail(static_cast<int>(n.source().begin.line), key, message);
  }

  static std::string Describe(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table:
        return "a table";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a float";
      case toml::node_type::boolean:
        return "a boolean";
      default:
        return "a date or time";
    }
  }

  void CheckKeys(const toml::table& t, const std::string& prefix,
                 std::initializer_list<std::string_view> valid) const {
    for (const auto& [k, v] : t) {
      if (std::find(valid.begin(), valid.end(), k.str()) == valid.end()) {
        std::string list;
        for (std::string_view s : valid) list += (list.empty() ? "" : ", ") + std::string(s);
        Fail(v, prefix + "." + std::string(k.str()),
             "unknown key '" + std::string(k.str()) + "' in [" + prefix + "] (valid keys: " + list +
                 ")");
      }
    }
  }

  double Number(const toml::node& n, const std::string& key) const {
    double v;
    if (const auto* i = n.as_integer())
      v = static_cast<double>(i->get());
    else if (const auto* f = n.as_floating_point())
      v = f->get();
    else
      Fail(n, key, "wrong type: expected a number, found " + Describe(n));
    if (!std::isfinite(v)) Fail(n, key, "must be finite");
    return v;
  }

  std::int64_t Integer(const toml::node& n, const std::string& key) const {
    if (const auto* i = n.as_integer()) return i->get();
    Fail(n, key, "wrong type: expected an integer, found " + Describe(n));
  }

  std::string String(const toml::node& n, const std::string& key) const {
    if (const auto* s = n.as_string()) return s->get();
    Fail(n, key, "wrong type: expected a string, found " + Describe(n));
  }

  std::vector<Value> Values(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (!a) Fail(n, key, "wrong type: expected an array of values, found " + Describe(n));
    if (a->empty()) Fail(n, key, "must not be empty");
    std::vector<Value> out;
    for (const toml::node& e : *a) {
      if (const auto* i = e.as_integer())
        out.push_back(Value::Integer(i->get()));
      else if (const auto* f = e.as_floating_point())
        out.push_back(Value::Float(f->get()));
      else if (const auto* s = e.as_string())
        out.push_back(Value::String(s->get()));
      else if (const auto* b = e.as_boolean())
        out.push_back(Value::Bool(b->get()));
      else
        Fail(e, key, "wrong type: expected numbers, strings or booleans, found " + Describe(e));
    }
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

Parameter ReadParameter(const Parser& ps, const toml::table& t, const std::string& prefix,
                        Mode mode) {
  ps.CheckKeys(t, prefix,
               {"key", "values", "range", "steps", "distribution", "low", "high", "mean", "std"});
  const int header_line = static_cast<int>(t.source().begin.line);
  Parameter p;
  const toml::node* key = t.get("key");
  if (!key)
    ps.Fail(header_line, prefix + ".key",
            "missing key 'key' (the scenario field, e.g. \"robot.m_ch\")");
  p.key = ps.String(*key, prefix + ".key");
  p.line = static_cast<int>(key->source().begin.line);
  if (const std::string why = scenario::CheckOverrideKey(p.key); !why.empty())
    ps.Fail(*key, prefix + ".key", p.key + ": " + why);

  const auto get = [&](std::string_view k) { return t.get(k); };
  const auto forbid = [&](std::string_view k, const std::string& why) {
    if (const toml::node* n = get(k)) ps.Fail(*n, prefix + "." + std::string(k), why);
  };
  const auto need = [&](std::string_view k, const std::string& why) -> const toml::node& {
    const toml::node* n = get(k);
    if (!n)
      ps.Fail(header_line, prefix + "." + std::string(k),
              "missing key '" + std::string(k) + "': " + why);
    return *n;
  };

  if (mode == Mode::kGrid) {
    forbid("distribution",
           "a distribution needs mode = \"monte_carlo\"; a grid takes values or range and steps");
    for (std::string_view k : {"low", "high", "mean", "std"})
      forbid(k, "'" + std::string(k) + "' belongs to a monte_carlo distribution; a grid takes " +
                    "values or range and steps");
    const toml::node* values = get("values");
    const toml::node* range = get("range");
    if (values && range)
      ps.Fail(*range, prefix + ".range", "give either values or range, not both");
    if (values) {
      forbid("steps", "steps goes with range");
      p.values = ps.Values(*values, prefix + ".values");
      return p;
    }
    if (!range)
      ps.Fail(header_line, prefix + ".values",
              "a grid parameter needs values = [..] or range = [low, high] with steps");
    const toml::array* a = range->as_array();
    if (!a || a->size() != 2) ps.Fail(*range, prefix + ".range", "expected [low, high]");
    const double lo = ps.Number(*a->get(0), prefix + ".range");
    const double hi = ps.Number(*a->get(1), prefix + ".range");
    const toml::node& steps =
        need("steps", "the number of points of the range (both ends included)");
    const std::int64_t n = ps.Integer(steps, prefix + ".steps");
    if (n < 1 || n > 10'000'000)
      ps.Fail(steps, prefix + ".steps", "must be between 1 and 10000000");
    if (n > 1 && !(hi > lo)) ps.Fail(*range, prefix + ".range", "needs low < high");
    if (!std::isfinite(hi - lo))  // the points would be inf and NaN
      ps.Fail(*range, prefix + ".range",
              "spans more than the largest number (high - low overflows)");
    for (double v : Linspace(lo, hi, static_cast<int>(n))) p.values.push_back(Value::Float(v));
    return p;
  }

  forbid("range",
         "range and steps make a grid (mode = \"grid\"); monte_carlo takes a distribution");
  forbid("steps",
         "range and steps make a grid (mode = \"grid\"); monte_carlo takes a distribution");
  const toml::node& dist_node =
      need("distribution", "\"uniform\", \"normal\", \"integer_uniform\" or \"choice\"");
  const std::string dist = ps.String(dist_node, prefix + ".distribution");
  const std::string dkey = prefix + ".distribution";
  const auto only = [&](std::initializer_list<std::string_view> allowed) {
    for (std::string_view k : {"values", "low", "high", "mean", "std"}) {
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        forbid(k, "'" + std::string(k) + "' does not apply to distribution \"" + dist + "\"");
    }
  };
  if (dist == "uniform") {
    only({"low", "high"});
    p.distribution = Distribution::kUniform;
    p.low = ps.Number(need("low", "the lower end"), prefix + ".low");
    p.high = ps.Number(need("high", "the upper end"), prefix + ".high");
    if (!(p.low < p.high)) ps.Fail(*get("high"), prefix + ".high", "needs low < high");
  } else if (dist == "normal") {
    only({"mean", "std", "low", "high"});
    p.distribution = Distribution::kNormal;
    p.mean = ps.Number(need("mean", "the mean"), prefix + ".mean");
    p.std = ps.Number(need("std", "the standard deviation"), prefix + ".std");
    if (!(p.std > 0)) ps.Fail(*get("std"), prefix + ".std", "must be > 0");
    if (const toml::node* n = get("low")) p.has_low = true, p.low = ps.Number(*n, prefix + ".low");
    if (const toml::node* n = get("high"))
      p.has_high = true, p.high = ps.Number(*n, prefix + ".high");
    if (p.has_low && p.has_high && !(p.low < p.high))
      ps.Fail(*get("high"), prefix + ".high", "needs low < high");
    const double lo_z = p.has_low ? (p.low - p.mean) / p.std : -INFINITY;
    const double hi_z = p.has_high ? (p.high - p.mean) / p.std : INFINITY;
    const double mass = NormalCdf(hi_z) - NormalCdf(lo_z);
    if (mass < 1e-3) {
      ps.Fail(*get(p.has_high ? "high" : "low"), prefix + (p.has_high ? ".high" : ".low"),
              "the truncation bounds keep only " + common::FormatShortest(mass) +
                  " of the normal distribution (at least 0.001 needed)");
    }
  } else if (dist == "integer_uniform") {
    only({"low", "high"});
    p.distribution = Distribution::kIntegerUniform;
    p.int_low = ps.Integer(need("low", "the smallest integer"), prefix + ".low");
    p.int_high = ps.Integer(need("high", "the largest integer"), prefix + ".high");
    if (p.int_low > p.int_high) ps.Fail(*get("high"), prefix + ".high", "needs low <= high");
  } else if (dist == "choice") {
    only({"values"});
    p.distribution = Distribution::kChoice;
    p.values = ps.Values(need("values", "the values to choose from"), prefix + ".values");
  } else {
    ps.Fail(
        dist_node, dkey,
        "unknown distribution '" + dist + "' (valid: uniform, normal, integer_uniform, choice)");
  }
  return p;
}

}  // namespace

SweepSpec ParseSweep(std::string_view text, const std::filesystem::path& source) {
  const std::string file = source.string();
  Parser ps(file);
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    ps.Fail(static_cast<int>(e.source().begin.line), "",
            "TOML syntax error at column " + std::to_string(e.source().begin.column) + ": " +
                std::string(e.description()));
  }
  SweepSpec spec;
  spec.file = source;
  spec.text = std::string(text);
  for (const auto& [k, v] : root) {
    if (k.str() != "sweep") {
      ps.Fail(v, std::string(k.str()),
              "unknown table or key '" + std::string(k.str()) +
                  "' (a sweep file has one table, [sweep])");
    }
  }
  const toml::table* sw = root.get_as<toml::table>("sweep");
  if (!sw) {
    if (const toml::node* n = root.get("sweep"))
      ps.Fail(*n, "sweep", "wrong type: expected a table");
    ps.Fail(0, "sweep", "missing table [sweep]");
  }
  ps.CheckKeys(*sw, "sweep", {"scenario", "mode", "runs", "seed", "set", "parameter", "metrics"});
  const int sweep_line = static_cast<int>(sw->source().begin.line);

  const toml::node* scen = sw->get("scenario");
  if (!scen)
    ps.Fail(sweep_line, "sweep.scenario", "missing key 'scenario' (the base scenario file)");
  const std::filesystem::path scen_path = ps.String(*scen, "sweep.scenario");
  spec.scenario = scen_path.is_absolute() ? scen_path : source.parent_path() / scen_path;
  spec.scenario_line = static_cast<int>(scen->source().begin.line);

  if (const toml::node* set = sw->get("set")) {
    const toml::array* a = set->as_array();
    spec.set_line = static_cast<int>(set->source().begin.line);
    if (!a)
      ps.Fail(*set, "sweep.set", "wrong type: expected an array of \"table.key=VALUE\" strings");
    for (const toml::node& e : *a) {
      const std::string o = ps.String(e, "sweep.set");
      const auto eq = o.find('=');
      if (eq == std::string::npos)
        ps.Fail(e, "sweep.set", "'" + o + "': expected \"table.key=VALUE\"");
      const std::string k = o.substr(0, eq);
      if (const std::string why = scenario::CheckOverrideKey(k); !why.empty())
        ps.Fail(e, "sweep.set", k + ": " + why);
      spec.set.push_back(o);
    }
  }

  const toml::node* mode = sw->get("mode");
  if (!mode) ps.Fail(sweep_line, "sweep.mode", "missing key 'mode' (\"grid\" or \"monte_carlo\")");
  const std::string m = ps.String(*mode, "sweep.mode");
  if (m == "grid")
    spec.mode = Mode::kGrid;
  else if (m == "monte_carlo")
    spec.mode = Mode::kMonteCarlo;
  else
    ps.Fail(*mode, "sweep.mode", "unknown mode '" + m + "' (valid: grid, monte_carlo)");

  const toml::node* runs = sw->get("runs");
  const toml::node* seed = sw->get("seed");
  if (spec.mode == Mode::kMonteCarlo) {
    if (!runs)
      ps.Fail(sweep_line, "sweep.runs", "missing key 'runs' (the number of Monte Carlo runs)");
    spec.runs = ps.Integer(*runs, "sweep.runs");
    if (spec.runs < 1) ps.Fail(*runs, "sweep.runs", "must be >= 1");
    if (seed) {
      const std::int64_t s = ps.Integer(*seed, "sweep.seed");
      if (s < 0) ps.Fail(*seed, "sweep.seed", "must be >= 0");
      spec.seed = static_cast<std::uint64_t>(s);
    }
  } else {
    if (runs)
      ps.Fail(*runs, "sweep.runs",
              "a grid runs every combination of its values; runs is for mode = \"monte_carlo\"");
    if (seed)
      ps.Fail(*seed, "sweep.seed", "a grid draws nothing; seed is for mode = \"monte_carlo\"");
  }

  const toml::node* params = sw->get("parameter");
  if (!params)
    ps.Fail(sweep_line, "sweep.parameter",
            "missing [[sweep.parameter]]: a sweep varies at least one field");
  const toml::array* arr = params->as_array();
  if (!arr || !arr->is_array_of_tables()) {
    ps.Fail(*params, "sweep.parameter", "wrong type: expected [[sweep.parameter]] tables");
  }
  std::set<std::string> seen;
  for (std::size_t j = 0; j < arr->size(); ++j) {
    const std::string prefix = "sweep.parameter[" + std::to_string(j + 1) + "]";
    Parameter p = ReadParameter(ps, *arr->get(j)->as_table(), prefix, spec.mode);
    if (!seen.insert(p.key).second)
      ps.Fail(p.line, prefix + ".key", "'" + p.key + "' is already swept by an earlier parameter");
    spec.parameters.push_back(std::move(p));
  }
  if (spec.mode == Mode::kGrid) {
    std::int64_t total = 1;
    for (const Parameter& p : spec.parameters) {
      total *= static_cast<std::int64_t>(p.values.size());
      if (total > 1'000'000'000'000LL)
        ps.Fail(p.line, "sweep.parameter", "the grid has more than 1e12 points");
    }
    spec.runs = total;
  }

  if (const toml::node* mt = sw->get("metrics")) {
    const toml::table* t = mt->as_table();
    if (!t)
      ps.Fail(*mt, "sweep.metrics",
              "wrong type: expected a table [sweep.metrics] with include = [..]");
    ps.CheckKeys(*t, "sweep.metrics", {"include"});
    spec.metrics_line = static_cast<int>(t->source().begin.line);
    if (const toml::node* inc = t->get("include")) {
      spec.metrics_line = static_cast<int>(inc->source().begin.line);
      const toml::array* a = inc->as_array();
      if (!a || a->empty())
        ps.Fail(*inc, "sweep.metrics.include", "expected a non-empty array of metric names");
      for (const toml::node& e : *a) spec.metrics.push_back(ps.String(e, "sweep.metrics.include"));
    }
  }
  return spec;
}

SweepSpec LoadSweep(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    const std::string why =
        std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
    throw scenario::ScenarioError(path.string(), 0, "", "cannot read the sweep file: " + why);
  }
  std::ostringstream text;
  text << f.rdbuf();
  return ParseSweep(text.str(), path);
}

}  // namespace twip::sweep
