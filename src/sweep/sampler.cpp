#include "twip/sweep/sampler.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "twip/scenario/scenario.hpp"

namespace twip::sweep {

// ---------------------------------------------------------------------------------------------
// Random streams

std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

namespace {
std::uint64_t Mix(std::uint64_t v) { return SplitMix64(v); }
}  // namespace

RunStream::RunStream(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) {
  // Three rounds of the SplitMix64 finaliser over the counters: nearby (seed, run, stream)
  // triples give unrelated starting points.
  std::uint64_t s = Mix(seed);
  s = Mix(s ^ (run * 0xD1B54A32D192ED03ULL + 0x632BE59BD9B4E019ULL));
  s = Mix(s ^ (stream * 0x8CB92BA72F3D8DD7ULL + 0x2545F4914F6CDD1DULL));
  state_ = s;
}

std::uint64_t RunStream::NextU64() { return SplitMix64(state_); }

double RunStream::Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double RunStream::Normal() {
  const double u1 = 1.0 - Uniform01();  // (0, 1]
  const double u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::int64_t RunStream::Integer(std::int64_t lo, std::int64_t hi) {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  if (span == std::numeric_limits<std::uint64_t>::max()) return static_cast<std::int64_t>(NextU64());
  const std::uint64_t n = span + 1;
  // Reject the top partial block so every value is equally likely.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t r;
  do r = NextU64(); while (r >= limit);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + r % n);
}

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

// ---------------------------------------------------------------------------------------------
// Values

std::string Shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace {

std::string QuoteToml(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string TomlText(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kFloat: {
      if (std::isnan(v.f)) return "nan";
      if (std::isinf(v.f)) return v.f > 0 ? "inf" : "-inf";
      return Shortest(v.f);
    }
    case Value::Kind::kInteger: return std::to_string(v.i);
    case Value::Kind::kString: return QuoteToml(v.s);
    case Value::Kind::kBool: return v.b ? "true" : "false";
  }
  return {};
}

std::string CsvText(const Value& v) {
  if (v.kind != Value::Kind::kString) return TomlText(v);
  if (v.s.find_first_of(",\"\n\r") == std::string::npos) return v.s;
  std::string out = "\"";
  for (const char c : v.s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<double> Linspace(double lo, double hi, int n) {
  std::vector<double> v;
  if (n <= 0) return v;
  if (n == 1) return {lo};
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1);
    v.push_back(k == n - 1 ? hi : lo + (hi - lo) * t);
  }
  return v;
}

Value Draw(const Parameter& p, RunStream& rng) {
  switch (*p.distribution) {
    case Distribution::kUniform: return Value::Float(p.low + (p.high - p.low) * rng.Uniform01());
    case Distribution::kNormal: {
      for (long attempt = 0; attempt < 100'000'000L; ++attempt) {
        const double v = p.mean + p.std * rng.Normal();
        if ((!p.has_low || v >= p.low) && (!p.has_high || v <= p.high)) return Value::Float(v);
      }
      throw std::runtime_error(p.key + ": no normal draw inside the truncation bounds");
    }
    case Distribution::kIntegerUniform: return Value::Integer(rng.Integer(p.int_low, p.int_high));
    case Distribution::kChoice:
      return p.values[static_cast<std::size_t>(rng.Integer(0, static_cast<std::int64_t>(p.values.size()) - 1))];
  }
  return {};
}

std::vector<Value> SampleRun(const SweepSpec& spec, std::int64_t index) {
  std::vector<Value> out(spec.parameters.size());
  if (spec.mode == Mode::kGrid) {
    // Mixed radix, last parameter fastest.
    std::int64_t rest = index;
    for (std::size_t j = spec.parameters.size(); j-- > 0;) {
      const auto n = static_cast<std::int64_t>(spec.parameters[j].values.size());
      out[j] = spec.parameters[j].values[static_cast<std::size_t>(rest % n)];
      rest /= n;
    }
    return out;
  }
  for (std::size_t j = 0; j < spec.parameters.size(); ++j) {
    RunStream rng(spec.seed, static_cast<std::uint64_t>(index), j);
    out[j] = Draw(spec.parameters[j], rng);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Parsing

namespace {

class Parser {
 public:
  Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& message) const {
    throw scenario::ScenarioError(file_, line, key, message);
  }
  [[noreturn]] void Fail(const toml::node& n, const std::string& key, const std::string& message) const {
    Fail(static_cast<int>(n.source().begin.line), key, message);
  }

  static std::string Describe(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      default: return "a date or time";
    }
  }

  void CheckKeys(const toml::table& t, const std::string& prefix, std::initializer_list<std::string_view> valid) const {
    for (const auto& [k, v] : t) {
      if (std::find(valid.begin(), valid.end(), k.str()) == valid.end()) {
        std::string list;
        for (std::string_view s : valid) list += (list.empty() ? "" : ", ") + std::string(s);
        Fail(v, prefix + "." + std::string(k.str()),
             "unknown key '" + std::string(k.str()) + "' in [" + prefix + "] (valid keys: " + list + ")");
      }
    }
  }

  double Number(const toml::node& n, const std::string& key) const {
    double v;
    if (const auto* i = n.as_integer()) v = static_cast<double>(i->get());
    else if (const auto* f = n.as_floating_point()) v = f->get();
    else Fail(n, key, "wrong type: expected a number, found " + Describe(n));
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
      if (const auto* i = e.as_integer()) out.push_back(Value::Integer(i->get()));
      else if (const auto* f = e.as_floating_point()) out.push_back(Value::Float(f->get()));
      else if (const auto* s = e.as_string()) out.push_back(Value::String(s->get()));
      else if (const auto* b = e.as_boolean()) out.push_back(Value::Bool(b->get()));
      else Fail(e, key, "wrong type: expected numbers, strings or booleans, found " + Describe(e));
    }
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

Parameter ReadParameter(const Parser& ps, const toml::table& t, const std::string& prefix, Mode mode) {
  ps.CheckKeys(t, prefix, {"key", "values", "range", "steps", "distribution", "low", "high", "mean", "std"});
  const int header_line = static_cast<int>(t.source().begin.line);
  Parameter p;
  const toml::node* key = t.get("key");
  if (!key) ps.Fail(header_line, prefix + ".key", "missing key 'key' (the scenario field, e.g. \"robot.m_ch\")");
  p.key = ps.String(*key, prefix + ".key");
  p.line = static_cast<int>(key->source().begin.line);
  if (const std::string why = scenario::CheckOverrideKey(p.key); !why.empty()) ps.Fail(*key, prefix + ".key", p.key + ": " + why);

  const auto get = [&](std::string_view k) { return t.get(k); };
  const auto forbid = [&](std::string_view k, const std::string& why) {
    if (const toml::node* n = get(k)) ps.Fail(*n, prefix + "." + std::string(k), why);
  };
  const auto need = [&](std::string_view k, const std::string& why) -> const toml::node& {
    const toml::node* n = get(k);
    if (!n) ps.Fail(header_line, prefix + "." + std::string(k), "missing key '" + std::string(k) + "': " + why);
    return *n;
  };

  if (mode == Mode::kGrid) {
    forbid("distribution", "a distribution needs mode = \"monte_carlo\"; a grid takes values or range and steps");
    for (std::string_view k : {"low", "high", "mean", "std"})
      forbid(k, "'" + std::string(k) + "' belongs to a monte_carlo distribution; a grid takes values or range and steps");
    const toml::node* values = get("values");
    const toml::node* range = get("range");
    if (values && range) ps.Fail(*range, prefix + ".range", "give either values or range, not both");
    if (values) {
      forbid("steps", "steps goes with range");
      p.values = ps.Values(*values, prefix + ".values");
      return p;
    }
    if (!range) ps.Fail(header_line, prefix + ".values", "a grid parameter needs values = [..] or range = [low, high] with steps");
    const toml::array* a = range->as_array();
    if (!a || a->size() != 2) ps.Fail(*range, prefix + ".range", "expected [low, high]");
    const double lo = ps.Number(*a->get(0), prefix + ".range");
    const double hi = ps.Number(*a->get(1), prefix + ".range");
    const toml::node& steps = need("steps", "the number of points of the range (both ends included)");
    const std::int64_t n = ps.Integer(steps, prefix + ".steps");
    if (n < 1 || n > 10'000'000) ps.Fail(steps, prefix + ".steps", "must be between 1 and 10000000");
    if (n > 1 && !(hi > lo)) ps.Fail(*range, prefix + ".range", "needs low < high");
    for (double v : Linspace(lo, hi, static_cast<int>(n))) p.values.push_back(Value::Float(v));
    return p;
  }

  forbid("range", "range and steps make a grid (mode = \"grid\"); monte_carlo takes a distribution");
  forbid("steps", "range and steps make a grid (mode = \"grid\"); monte_carlo takes a distribution");
  const toml::node& dist_node = need("distribution", "\"uniform\", \"normal\", \"integer_uniform\" or \"choice\"");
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
    if (const toml::node* n = get("high")) p.has_high = true, p.high = ps.Number(*n, prefix + ".high");
    if (p.has_low && p.has_high && !(p.low < p.high)) ps.Fail(*get("high"), prefix + ".high", "needs low < high");
    const double lo_z = p.has_low ? (p.low - p.mean) / p.std : -INFINITY;
    const double hi_z = p.has_high ? (p.high - p.mean) / p.std : INFINITY;
    const double mass = NormalCdf(hi_z) - NormalCdf(lo_z);
    if (mass < 1e-3) {
      ps.Fail(*get(p.has_high ? "high" : "low"), prefix + (p.has_high ? ".high" : ".low"),
              "the truncation bounds keep only " + Shortest(mass) +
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
    ps.Fail(dist_node, dkey,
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
      ps.Fail(v, std::string(k.str()), "unknown table or key '" + std::string(k.str()) +
                                           "' (a sweep file has one table, [sweep])");
    }
  }
  const toml::table* sw = root.get_as<toml::table>("sweep");
  if (!sw) {
    if (const toml::node* n = root.get("sweep")) ps.Fail(*n, "sweep", "wrong type: expected a table");
    ps.Fail(0, "sweep", "missing table [sweep]");
  }
  ps.CheckKeys(*sw, "sweep", {"scenario", "mode", "runs", "seed", "set", "parameter", "metrics"});
  const int sweep_line = static_cast<int>(sw->source().begin.line);

  const toml::node* scen = sw->get("scenario");
  if (!scen) ps.Fail(sweep_line, "sweep.scenario", "missing key 'scenario' (the base scenario file)");
  const std::filesystem::path scen_path = ps.String(*scen, "sweep.scenario");
  spec.scenario = scen_path.is_absolute() ? scen_path : source.parent_path() / scen_path;
  spec.scenario_line = static_cast<int>(scen->source().begin.line);

  if (const toml::node* set = sw->get("set")) {
    const toml::array* a = set->as_array();
    spec.set_line = static_cast<int>(set->source().begin.line);
    if (!a) ps.Fail(*set, "sweep.set", "wrong type: expected an array of \"table.key=VALUE\" strings");
    for (const toml::node& e : *a) {
      const std::string o = ps.String(e, "sweep.set");
      const auto eq = o.find('=');
      if (eq == std::string::npos) ps.Fail(e, "sweep.set", "'" + o + "': expected \"table.key=VALUE\"");
      const std::string k = o.substr(0, eq);
      if (const std::string why = scenario::CheckOverrideKey(k); !why.empty()) ps.Fail(e, "sweep.set", k + ": " + why);
      spec.set.push_back(o);
    }
  }

  const toml::node* mode = sw->get("mode");
  if (!mode) ps.Fail(sweep_line, "sweep.mode", "missing key 'mode' (\"grid\" or \"monte_carlo\")");
  const std::string m = ps.String(*mode, "sweep.mode");
  if (m == "grid") spec.mode = Mode::kGrid;
  else if (m == "monte_carlo") spec.mode = Mode::kMonteCarlo;
  else ps.Fail(*mode, "sweep.mode", "unknown mode '" + m + "' (valid: grid, monte_carlo)");

  const toml::node* runs = sw->get("runs");
  const toml::node* seed = sw->get("seed");
  if (spec.mode == Mode::kMonteCarlo) {
    if (!runs) ps.Fail(sweep_line, "sweep.runs", "missing key 'runs' (the number of Monte Carlo runs)");
    spec.runs = ps.Integer(*runs, "sweep.runs");
    if (spec.runs < 1) ps.Fail(*runs, "sweep.runs", "must be >= 1");
    if (seed) {
      const std::int64_t s = ps.Integer(*seed, "sweep.seed");
      if (s < 0) ps.Fail(*seed, "sweep.seed", "must be >= 0");
      spec.seed = static_cast<std::uint64_t>(s);
    }
  } else {
    if (runs) ps.Fail(*runs, "sweep.runs", "a grid runs every combination of its values; runs is for mode = \"monte_carlo\"");
    if (seed) ps.Fail(*seed, "sweep.seed", "a grid draws nothing; seed is for mode = \"monte_carlo\"");
  }

  const toml::node* params = sw->get("parameter");
  if (!params) ps.Fail(sweep_line, "sweep.parameter", "missing [[sweep.parameter]]: a sweep varies at least one field");
  const toml::array* arr = params->as_array();
  if (!arr || !arr->is_array_of_tables()) {
    ps.Fail(*params, "sweep.parameter", "wrong type: expected [[sweep.parameter]] tables");
  }
  std::set<std::string> seen;
  for (std::size_t j = 0; j < arr->size(); ++j) {
    const std::string prefix = "sweep.parameter[" + std::to_string(j + 1) + "]";
    Parameter p = ReadParameter(ps, *arr->get(j)->as_table(), prefix, spec.mode);
    if (!seen.insert(p.key).second) ps.Fail(p.line, prefix + ".key", "'" + p.key + "' is already swept by an earlier parameter");
    spec.parameters.push_back(std::move(p));
  }
  if (spec.mode == Mode::kGrid) {
    std::int64_t total = 1;
    for (const Parameter& p : spec.parameters) {
      total *= static_cast<std::int64_t>(p.values.size());
      if (total > 1'000'000'000'000LL) ps.Fail(p.line, "sweep.parameter", "the grid has more than 1e12 points");
    }
    spec.runs = total;
  }

  if (const toml::node* mt = sw->get("metrics")) {
    const toml::table* t = mt->as_table();
    if (!t) ps.Fail(*mt, "sweep.metrics", "wrong type: expected a table [sweep.metrics] with include = [..]");
    ps.CheckKeys(*t, "sweep.metrics", {"include"});
    spec.metrics_line = static_cast<int>(t->source().begin.line);
    if (const toml::node* inc = t->get("include")) {
      spec.metrics_line = static_cast<int>(inc->source().begin.line);
      const toml::array* a = inc->as_array();
      if (!a || a->empty()) ps.Fail(*inc, "sweep.metrics.include", "expected a non-empty array of metric names");
      for (const toml::node& e : *a) spec.metrics.push_back(ps.String(e, "sweep.metrics.include"));
    }
  }
  return spec;
}

SweepSpec LoadSweep(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    const std::string why = std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
    throw scenario::ScenarioError(path.string(), 0, "", "cannot read the sweep file: " + why);
  }
  std::ostringstream text;
  text << f.rdbuf();
  return ParseSweep(text.str(), path);
}

}  // namespace twip::sweep
