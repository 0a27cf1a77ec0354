// Writing a Scenario as canonical TOML: each table through its spec's field list (TomlWriter
// below), every field spelled out with its resolved default.
#include <algorithm>
#include <sstream>

#include "document.hpp"
#include "twip/common/text.hpp"

namespace twip::scenario {
namespace {

using common::FieldInfo;
using common::FormatTomlFloat;
using common::QuoteToml;

// Kept identical to examples/ghaffari2015_table6.toml (a test compares them), so the default run
// and the documented example cannot drift apart.
constexpr std::string_view kDefaultScenario =
    R"toml(# Ghaffari, Shariati, Shamekhi (2015), Nonlinear Dynamics: the open-loop case of Table 6.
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

// Writes "key = value" lines of the visited fields (a visitor, twip/common/fields.hpp);
// `with_units` appends "  # unit" to number lines.
class TomlWriter {
 public:
  TomlWriter(std::ostream& o, bool with_units) : o_(o), with_units_(with_units) {}

  void Number(const FieldInfo& f, const double& x) {
    if (f.infinity_is_none && x == std::numeric_limits<double>::infinity()) return;
    Line(f, FormatTomlFloat(x), true);
  }
  void OptionalNumber(const FieldInfo& f, const std::optional<double>& x,
                      const std::optional<double>& effective) {
    if (x)
      Line(f, FormatTomlFloat(*x), true);
    else if (effective)
      Line(f, FormatTomlFloat(*effective), true);
  }
  void Integer(const FieldInfo& f, const int& x) { Line(f, std::to_string(x), false); }
  void Integer(const FieldInfo& f, const std::uint64_t& x) { Line(f, std::to_string(x), false); }
  void Bool(const FieldInfo& f, const bool& x) { Line(f, x ? "true" : "false", false); }
  template <class E>
  void Choice(const FieldInfo& f, const E& x) {
    Line(f, QuoteToml(f.choices[static_cast<std::size_t>(x)]), false);
  }
  void Numbers(const FieldInfo& f, const std::vector<double>& x,
               const std::vector<double>& effective) {
    const std::vector<double>& v = x.empty() ? effective : x;
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + FormatTomlFloat(v[i]);
    Line(f, t + "]", false);
  }
  void Complexes(const FieldInfo& f, const std::vector<std::complex<double>>& x) {
    std::string t = "[";
    for (std::size_t i = 0; i < x.size(); ++i)
      t += (i ? ", " : "") + QuoteToml(common::FormatComplex(x[i]));
    Line(f, t + "]", false);
  }
  void Points(const FieldInfo& f, const std::vector<std::pair<double, double>>& x) {
    if (x.empty()) return;
    std::string t = "[";
    for (std::size_t i = 0; i < x.size(); ++i)
      t += std::string(i ? ", " : "") + "[" + FormatTomlFloat(x[i].first) + ", " +
           FormatTomlFloat(x[i].second) + "]";
    Line(f, t + "]", false);
  }
  template <class Fn>
  void When(bool condition, std::string_view, Fn&& body) {
    if (condition) body();
  }
  template <class T, class Fn>
  void Group(std::string_view, const std::optional<T>& group, Fn&& visit) {
    if (group) visit(const_cast<T&>(*group));
  }

  /// Lines to write after the line of `key` (the series file after the input quantity).
  void After(std::string_view key, std::string text) { after_key_ = key, after_ = std::move(text); }
  /// A key not to write (a file's [sensors] table is itself "enabled").
  void Skip(std::string_view key) { skip_ = key; }

 private:
  void Line(const FieldInfo& f, const std::string& value, bool number) {
    if (f.key == skip_) return;
    o_ << f.key << " = " << value;
    if (with_units_ && number) o_ << "  # " << f.unit;
    o_ << "\n";
    if (f.key == after_key_) o_ << after_;
  }
  std::ostream& o_;
  bool with_units_;
  std::string_view after_key_, skip_;
  std::string after_;
};

template <class T>
void WriteTable(std::ostream& o, std::string_view name, const T& part, bool with_units = false) {
  o << "[" << name << "]\n";
  TomlWriter w(o, with_units);
  VisitFields(const_cast<T&>(part), w);  // the writer only reads
}

}  // namespace

std::string_view DefaultText() { return kDefaultScenario; }

std::string ToToml(const Scenario& s) {
  const sim::RunSpec& run = s.run;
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
  {
    TomlWriter w(o, true);
    VisitFields(const_cast<Params&>(run.plant.robot), w);
  }
  if (run.plant.motor) {
    o << "\n[motor]\n"
      << "preset = " << QuoteToml(s.motor_preset) << "\n";
    TomlWriter w(o, true);
    VisitFields(const_cast<drive::MotorParams&>(*run.plant.motor), w);
  }
  o << "\n";
  WriteTable(o, "model", run.plant.variant);
  o << "\n";
  WriteTable(o, "initial", run.initial, true);
  o << "\n";
  WriteTable(o, "simulation", run.solver);
  o << "\n";
  if (!run.loop) {
    o << "[input]\n";
    TomlWriter w(o, false);
    if (run.input.signal.kind == sim::InputSignal::Kind::kSeries)
      w.After("quantity", "file = " + QuoteToml(s.input_file.string()) + "\n");
    VisitFields(const_cast<sim::InputSpec&>(run.input), w);
  }
  o << "\n";
  WriteTable(o, "events", run.events);
  o << "\n";
  WriteTable(o, "checks", run.checks);
  if (!run.loop) return o.str();
  const sim::ClosedLoopSpec& l = *run.loop;
  o << "\n";
  WriteTable(o, "controller", l.controller);
  if (l.sensors.enabled) {
    o << "\n[sensors]\n";
    TomlWriter w(o, false);
    w.Skip("enabled");
    VisitFields(const_cast<estimation::SensorSpec&>(l.sensors), w);
  }
  o << "\n";
  WriteTable(o, "estimator", l.estimator);
  o << "\n[disturbance]\n";
  {
    TomlWriter w(o, false);
    VisitFields(const_cast<sim::DisturbanceSpec&>(l.disturbance), run.plant.robot, w);
  }
  o << "\n";
  WriteTable(o, "reference", l.reference);
  return o.str();
}

}  // namespace twip::scenario
