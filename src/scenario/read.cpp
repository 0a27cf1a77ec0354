// Reading a scenario document into a Scenario: each table through its spec's field list
// (SectionReader below), the file format's own rules around them, then sim::Validate.
#include <cerrno>
#include <complex>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "document.hpp"
#include "series_csv.hpp"
#include "twip/common/text.hpp"

namespace twip::scenario::detail {
namespace {

using common::FieldInfo;
using common::Join;

bool Contains(std::span<const std::string_view> list, std::string_view s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

template <class P>
std::vector<std::string_view> NamesOf(std::span<const P> presets) {
  std::vector<std::string_view> n;
  for (const P& p : presets) n.push_back(p.name);
  return n;
}

// Reads one table through a field list: a visitor (twip/common/fields.hpp) that writes the
// visited members from the table's keys and throws ScenarioError at the first bad value.
class SectionReader {
 public:
  static constexpr bool kWrites = true;

  explicit SectionReader(const Section& sec) : sec_(sec) {}

  void Number(const FieldInfo& f, double& x) {
    if (const auto v = Get(f)) x = *v;
  }
  void OptionalNumber(const FieldInfo& f, std::optional<double>& x, const std::optional<double>&) {
    if (const auto v = Get(f)) x = *v;
  }
  void Integer(const FieldInfo& f, int& x) {
    if (const auto v = GetInteger(f, f.lo, f.hi)) x = static_cast<int>(*v);
  }
  void Integer(const FieldInfo& f, std::uint64_t& x) {
    if (const auto v = GetInteger(f, 0, std::numeric_limits<double>::infinity()))
      x = static_cast<std::uint64_t>(*v);
  }
  void Bool(const FieldInfo& f, bool& x) {
    const toml::node* n = Visit(f);
    if (!n) return;
    const auto* b = n->as_boolean();
    if (!b)
      sec_.Fail(f.key, "wrong type: expected a boolean (true or false), found " + Describe(*n));
    x = b->get();
  }
  template <class E>
  void Choice(const FieldInfo& f, E& x) {
    if (Visit(f)) {
      const std::string v = *sec_.String(f.key);
      const int i = common::ChoiceIndex(f, v);
      if (i < 0) sec_.Fail(f.key, common::UnknownChoiceMessage(f, v));
      x = static_cast<E>(i);
    }
    if (f.discriminator && discriminator_what_.empty()) {
      discriminator_what_ = f.choice_what;
      discriminator_value_ = f.choices[static_cast<std::size_t>(x)];
    }
  }
  void Numbers(const FieldInfo& f, std::vector<double>& x, const std::vector<double>&) {
    const toml::node* n = Visit(f);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) sec_.Fail(f.key, "wrong type: expected an array of numbers, found " + Describe(*n));
    std::vector<double> v;
    for (const toml::node& e : *a) {
      if (const auto* i = e.as_integer())
        v.push_back(static_cast<double>(i->get()));
      else if (const auto* d = e.as_floating_point())
        v.push_back(d->get());
      else
        sec_.Fail(f.key, "entry " + std::to_string(v.size()) + ": expected a number, found " +
                             Describe(e));
      if (!std::isfinite(v.back()))
        sec_.Fail(f.key, "entry " + std::to_string(v.size() - 1) + " is not finite");
    }
    x = std::move(v);
  }
  void Complexes(const FieldInfo& f, std::vector<std::complex<double>>& x) {
    const toml::node* n = Visit(f);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) sec_.Fail(f.key, "expected an array of poles [1/s], numbers or strings like \"-3+2j\"");
    std::vector<std::complex<double>> poles;
    for (const toml::node& e : *a) {
      std::optional<std::complex<double>> p;
      if (const auto* i = e.as_integer())
        p = static_cast<double>(i->get());
      else if (const auto* d = e.as_floating_point())
        p = d->get();
      else if (const auto* str = e.as_string())
        p = common::ParseComplex(str->get());
      if (!p || !std::isfinite(p->real()) || !std::isfinite(p->imag()))
        sec_.Fail(f.key, "entry " + std::to_string(poles.size()) + ": cannot read " + Describe(e) +
                             " as a pole (a number or a string like \"-3+2j\")");
      poles.push_back(*p);
    }
    x = std::move(poles);
  }
  void Points(const FieldInfo& f, std::vector<std::pair<double, double>>& x) {
    const toml::node* n = Visit(f);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) sec_.Fail(f.key, "expected an array of [x, y] points [m]");
    std::vector<std::pair<double, double>> w;
    const auto num = [](const toml::node& v) -> std::optional<double> {
      if (const auto* i = v.as_integer()) return static_cast<double>(i->get());
      if (const auto* d = v.as_floating_point()) return d->get();
      return std::nullopt;
    };
    for (const toml::node& e : *a) {
      const toml::array* xy = e.as_array();
      std::optional<double> px, py;
      if (xy && xy->size() == 2) px = num(*xy->get(0)), py = num(*xy->get(1));
      if (!px || !py || !std::isfinite(*px) || !std::isfinite(*py))
        sec_.Fail(f.key, "point " + std::to_string(w.size()) +
                             ": expected [x, y] with two finite numbers, found " + Describe(e));
      w.push_back({*px, *py});
    }
    if (w.empty()) sec_.Fail(f.key, "needs at least one point");
    x = std::move(w);
  }
  template <class Fn>
  void When(bool condition, std::string_view, Fn&& body) {
    if (condition) body();
  }
  template <class T, class Fn>
  void Group(std::string_view prefix, std::optional<T>& group, Fn&& visit) {
    if (!sec_.FirstKeyWhere([&](std::string_view k) { return k.starts_with(prefix); })) return;
    if (!group) group.emplace();
    visit(*group);
  }

  /// The keys this configuration uses, in visiting order.
  std::vector<std::string_view>& visited() { return visited_; }
  /// Throws for the first key of the table that the configuration does not use.
  void CheckUnused() const {
    const toml::key* k =
        sec_.FirstKeyWhere([&](std::string_view n) { return !Contains(visited_, n); });
    if (!k) return;
    sec_.Fail(k->str(), "not used by " + std::string(discriminator_what_) + " '" +
                            std::string(discriminator_value_) + "' (its keys: " + Join(visited_) +
                            ")");
  }

 private:
  // The key's node, noting the key as used; a missing required key throws.
  const toml::node* Visit(const FieldInfo& f) {
    visited_.push_back(f.key);
    const toml::node* n = sec_.Node(f.key);
    if (!n && f.required) sec_.FailMissing(f.key, std::string(f.required_text));
    return n;
  }
  std::optional<double> Get(const FieldInfo& f) {
    if (!Visit(f)) return std::nullopt;
    return sec_.Number(f.key, f.angle);
  }
  // An integer in [lo, hi]; another type or value throws the field's range text.
  std::optional<long long> GetInteger(const FieldInfo& f, double lo, double hi) {
    const toml::node* n = Visit(f);
    if (!n) return std::nullopt;
    const auto* i = n->as_integer();
    if (!i || static_cast<double>(i->get()) < lo || static_cast<double>(i->get()) > hi)
      sec_.Fail(f.key, std::string(f.range_text) + ", found " + Describe(*n));
    return i->get();
  }

  const Section& sec_;
  std::vector<std::string_view> visited_;
  std::string_view discriminator_what_, discriminator_value_;
};

// Reads `part` through its field list and rejects keys its configuration does not use.
template <class T>
void ReadTable(const Section& sec, T& part) {
  SectionReader r(sec);
  VisitFields(part, r);
  r.CheckUnused();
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

// The required preset name of [robot] or [motor], one of `names`.
std::string ReadPresetName(const Section& sec, std::span<const std::string_view> names) {
  const std::string list = Join(names);
  const std::optional<std::string> name = sec.String("preset");
  if (!name) sec.FailMissing("preset", "missing required key (available presets: " + list + ")");
  if (!Contains(names, *name)) {
    sec.Fail("preset", "unknown preset '" + *name + "'" + common::Suggest(*name, names) +
                           " (available: " + list + ")");
  }
  return *name;
}

void ReadRobot(const Section& sec, Scenario& s) {
  const std::vector<std::string_view> names = NamesOf(Presets());
  if (!sec.table()) {
    sec.FailMissing("preset",
                    "missing required table [robot] with preset = one of: " + Join(names));
  }
  s.preset = ReadPresetName(sec, names);
  s.run.plant.robot = FindPreset(s.preset)->params;
  SectionReader r(sec);
  VisitFields(s.run.plant.robot, r);
}

void ReadMotor(const Section& sec, Scenario& s) {
  s.motor_preset.clear();
  s.run.plant.motor.reset();
  if (!sec.table()) return;  // optional: torque inputs need no motors
  s.motor_preset = ReadPresetName(sec, NamesOf(drive::MotorPresets()));
  drive::MotorParams m = drive::FindMotorPreset(s.motor_preset)->params;
  SectionReader r(sec);
  VisitFields(m, r);
  s.run.plant.motor = m;
}

void ReadSimulation(const Section& sec, sim::SolverSpec& solver) {
  if (!sec.table()) {
    sec.FailMissing("duration",
                    "missing required table [simulation] with duration and output_step [s]");
  }
  ReadTable(sec, solver);
}

void ReadInput(const Section& sec, const std::filesystem::path& base_dir, Scenario& s) {
  sim::InputSpec& in = s.run.input;
  in = sim::InputSpec{};
  s.input_file.clear();
  SectionReader r(sec);
  VisitFields(in, r);
  const InputChannelNames ch = InputChannels(in.quantity);
  const std::string type(sim::fields::kInputTypes[static_cast<int>(in.signal.kind)]);
  const std::string quantity(InputQuantityName(in.quantity));
  const bool series = in.signal.kind == sim::InputSignal::Kind::kSeries;
  // Voltages without motors are the first thing to say about such a table: its channel keys are
  // then likely the torque ones.
  for (const FieldError& e : sim::Validate(s.run))
    if (e.field == "input.quantity") sec.Fail("quantity", e.message);
  std::vector<std::string_view>& keys = r.visited();
  if (series) keys.insert(keys.begin() + 2, "file");
  if (const toml::key* k =
          sec.FirstKeyWhere([&](std::string_view n) { return !Contains(keys, n); })) {
    const InputQuantity other_q =
        in.quantity == InputQuantity::kTorque ? InputQuantity::kVoltage : InputQuantity::kTorque;
    const InputChannelNames other = InputChannels(other_q);
    const std::string_view n = k->str();
    if (n.starts_with(other.ch1) || n.starts_with(other.ch2)) {
      sec.Fail(n, "is a channel of input quantity '" + std::string(InputQuantityName(other_q)) +
                      "', but the quantity is '" + quantity + "'" +
                      (sec.Node("quantity") ? "" : " (the default)") + ": its channels are " +
                      std::string(ch.ch1) + ", " + std::string(ch.ch2));
    }
    sec.Fail(n, "not used by input type '" + type + "' (its keys: " + Join(keys) + ")");
  }
  // A key that the type requires is reported at the type's line.
  const auto require = [&](std::string_view key, const std::string& what) {
    if (!sec.Node(key)) {
      sec.ctx().Fail(
          sec.Dotted(key), sec.Dotted("type"), sec.Node("type"),
          "missing: input type '" + type + "' needs " + std::string(key) + " (" + what + ")");
    }
  };
  if (in.signal.kind == sim::InputSignal::Kind::kStep)
    require("t_step", "the time of the step [s]");
  if (!series) return;
  require("file", "a CSV with columns t," + std::string(ch.ch1) + "," + std::string(ch.ch2));
  const std::string file = *sec.String("file");
  if (file.empty()) sec.Fail("file", "must not be empty");
  // A path typed on the command line is relative to where the command runs.
  std::filesystem::path path(file);
  if (path.is_relative() && !sec.ctx().IsOverride(sec.Dotted("file"))) path = base_dir / path;
  path = path.lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    sec.Fail("file", "cannot open " + quantity + " series '" + file + "' (looked for '" +
                         path.string() + "')");
  }
  LoadSeries(path, path.string(), in.quantity, in.signal);
  s.input_file = std::filesystem::absolute(path, ec).lexically_normal();
  if (ec) s.input_file = path;
}

// [reference] gives one of u and position, one of theta_dot and theta, and none of them with a
// path of waypoints.
void CheckReferenceKeys(const Section& sec) {
  if (sec.Node("position") && sec.Node("u"))
    sec.Fail("position", "give either position or u, not both");
  if (sec.Node("theta") && sec.Node("theta_dot"))
    sec.Fail("theta", "give either theta or theta_dot, not both");
  if (sec.Node("waypoints")) {
    for (std::string_view k : {"u", "position", "theta", "theta_dot"})
      if (sec.Node(k)) sec.Fail(k, "a waypoint path sets the speed and heading itself (use speed)");
  }
}

void ReadClosedLoop(const toml::table& root, const Context& ctx, Scenario& s) {
  constexpr std::string_view kLoopTables[] = {"sensors", "estimator", "disturbance", "reference"};
  const Section controller(ctx, root, "controller");
  if (!controller.table()) {
    for (std::string_view t : kLoopTables) {
      const Section sec(ctx, root, t);
      if (sec.table())
        ctx.Fail(std::string(t), sec.table(),
                 "[" + std::string(t) + "] needs a [controller] table (the closed loop)");
    }
    s.run.loop.reset();
    return;
  }
  sim::ClosedLoopSpec& l = s.run.loop.emplace();
  ReadTable(controller, l.controller);
  const Section sensors(ctx, root, "sensors");
  l.sensors.enabled = sensors.table() != nullptr;
  ReadTable(sensors, l.sensors);
  ReadTable(Section(ctx, root, "estimator"), l.estimator);
  const Section disturbance(ctx, root, "disturbance");
  SectionReader dr(disturbance);
  VisitFields(l.disturbance, s.run.plant.robot, dr);
  const Section reference(ctx, root, "reference");
  CheckReferenceKeys(reference);
  ReadTable(reference, l.reference);
}

}  // namespace

Scenario ReadScenario(const toml::table& root, const Context& ctx,
                      const std::filesystem::path& base_dir, std::shared_ptr<const Origin> origin) {
  Scenario s;
  s.source = ctx.source();
  s.origin = std::move(origin);
  ReadScenarioTable(Section(ctx, root, "scenario"), s);
  ReadRobot(Section(ctx, root, "robot"), s);
  ReadMotor(Section(ctx, root, "motor"), s);
  ReadTable(Section(ctx, root, "model"), s.run.plant.variant);
  ReadTable(Section(ctx, root, "initial"), s.run.initial);
  ReadSimulation(Section(ctx, root, "simulation"), s.run.solver);
  if (const Section in(ctx, root, "input"); in.table() && root.get_as<toml::table>("controller"))
    ctx.Fail("input", in.table(),
             "[input] cannot be combined with [controller]: the controller drives the wheels");
  ReadInput(Section(ctx, root, "input"), base_dir, s);
  ReadTable(Section(ctx, root, "events"), s.run.events);
  ReadTable(Section(ctx, root, "checks"), s.run.checks);
  ReadClosedLoop(root, ctx, s);
  if (const std::vector<FieldError> errors = sim::Validate(s.run); !errors.empty())
    throw LocateIn(root, ctx, s, errors.front());
  return s;
}

}  // namespace twip::scenario::detail

namespace twip::scenario {
namespace {

using detail::Context;

Scenario ParseWithOrigin(std::shared_ptr<const std::string> text, std::string_view source_name,
                         std::span<const std::string> overrides,
                         const std::filesystem::path& base_dir) {
  Context ctx(source_name);
  toml::table root = detail::ParseText(*text, source_name);
  for (const std::string& o : overrides) detail::ApplyOverride(root, ctx, o);
  detail::CheckKeys(root, ctx);
  auto origin = std::make_shared<Origin>(Origin{
      std::move(text), std::string(source_name), {overrides.begin(), overrides.end()}, base_dir});
  return detail::ReadScenario(root, ctx, base_dir, std::move(origin));
}

}  // namespace

Scenario Parse(std::string_view toml_text, std::string_view source_name,
               std::span<const std::string> overrides, const std::filesystem::path& base_dir) {
  return ParseWithOrigin(std::make_shared<const std::string>(toml_text), source_name, overrides,
                         base_dir);
}

// The parsed text with the fixed overrides applied, or what that threw (rethrown by With, so
// that every scenario made from the template fails as Parse would).
struct Template::Parsed {
  explicit Parsed(std::string_view source_name) : ctx(source_name) {}
  std::shared_ptr<const std::string> text;
  std::string source_name;
  std::vector<std::string> fixed;
  toml::table root;
  Context ctx;
  std::filesystem::path base_dir;
  std::exception_ptr error;
};

Template::Template(std::string_view toml_text, std::string_view source_name,
                   std::span<const std::string> fixed_overrides,
                   const std::filesystem::path& base_dir) {
  auto p = std::make_shared<Parsed>(source_name);
  p->text = std::make_shared<const std::string>(toml_text);
  p->source_name = std::string(source_name);
  p->fixed.assign(fixed_overrides.begin(), fixed_overrides.end());
  p->base_dir = base_dir;
  try {
    p->root = detail::ParseText(toml_text, source_name);
    for (const std::string& o : fixed_overrides) detail::ApplyOverride(p->root, p->ctx, o);
  } catch (...) {
    p->error = std::current_exception();
  }
  parsed_ = std::move(p);
}

Scenario Template::With(std::span<const std::string> overrides) const {
  const Parsed& p = *parsed_;
  if (p.error) std::rethrow_exception(p.error);
  std::vector<std::string> all = p.fixed;
  all.insert(all.end(), overrides.begin(), overrides.end());
  try {
    toml::table root = p.root;  // a copy is much cheaper than a parse
    Context ctx = p.ctx;
    for (const std::string& o : overrides) detail::ApplyOverride(root, ctx, o);
    detail::CheckKeys(root, ctx);
    auto origin = std::make_shared<Origin>(Origin{p.text, p.source_name, all, p.base_dir});
    return detail::ReadScenario(root, ctx, p.base_dir, std::move(origin));
  } catch (...) {
    // toml++ does not copy a node's source region, so an error found in the copy has lost its
    // line (and, where several keys are wrong, which comes first). Line numbers only matter for
    // errors, so the text is parsed afresh to throw exactly Parse's error.
    return ParseWithOrigin(p.text, p.source_name, all, p.base_dir);
  }
}

Scenario Load(const std::filesystem::path& path, std::span<const std::string> overrides) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    const std::string why =
        std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
    throw ScenarioError(path.string(), 0, "", "cannot read the scenario file: " + why);
  }
  std::ostringstream text;
  text << f.rdbuf();
  return Parse(text.str(), path.string(), overrides, path.parent_path());
}

}  // namespace twip::scenario
