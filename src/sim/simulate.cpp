#include "twip/sim/simulate.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "run_common.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::sim {
namespace {

// Motor columns of a sample without motors read 0 (only torque-driven samples lack them).
const drive::MotorOutputs& MotorOf(const Sample& s) {
  static const drive::MotorOutputs kNone{};
  return s.motor ? *s.motor : kNone;
}

const LoopSample& LoopOf(const Sample& s) {
  static const LoopSample kNone{};
  return s.loop ? *s.loop : kNone;
}

const std::array<Signal, 39> kSignals{{
    {"t", "s", "time", [](const Sample& s) { return s.t; }},
    {"x", "m", "axle midpoint, inertial X0", [](const Sample& s) { return s.x.x(); }},
    {"y", "m", "axle midpoint, inertial Y0", [](const Sample& s) { return s.x.y(); }},
    {"theta", "rad", "heading", [](const Sample& s) { return s.x.theta(); }},
    {"gamma", "rad", "pitch from upright", [](const Sample& s) { return s.x.gamma(); }},
    {"u", "m/s", "forward speed", [](const Sample& s) { return s.x.u(); }},
    {"theta_dot", "rad/s", "heading rate", [](const Sample& s) { return s.x.theta_dot(); }},
    {"gamma_dot", "rad/s", "pitch rate", [](const Sample& s) { return s.x.gamma_dot(); }},
    {"phi1", "rad", "wheel 1 (left) angle", [](const Sample& s) { return s.x.phi1(); }},
    {"phi2", "rad", "wheel 2 (right) angle", [](const Sample& s) { return s.x.phi2(); }},
    {"phi1_dot", "rad/s", "wheel 1 rate", [](const Sample& s) { return s.wheel_rates.phi1_dot; }},
    {"phi2_dot", "rad/s", "wheel 2 rate", [](const Sample& s) { return s.wheel_rates.phi2_dot; }},
    {"x_dot", "m/s", "velocity along X0",
     [](const Sample& s) { return s.x.u() * std::cos(s.x.theta()); }},
    {"y_dot", "m/s", "velocity along Y0",
     [](const Sample& s) { return s.x.u() * std::sin(s.x.theta()); }},
    {"tau1", "N*m", "motor torque on wheel 1", [](const Sample& s) { return s.input.tau1; }},
    {"tau2", "N*m", "motor torque on wheel 2", [](const Sample& s) { return s.input.tau2; }},
    {"x_c1", "m", "wheel 1 floor contact, X0", [](const Sample& s) { return s.contacts.x1; }},
    {"y_c1", "m", "wheel 1 floor contact, Y0", [](const Sample& s) { return s.contacts.y1; }},
    {"x_c2", "m", "wheel 2 floor contact, X0", [](const Sample& s) { return s.contacts.x2; }},
    {"y_c2", "m", "wheel 2 floor contact, Y0", [](const Sample& s) { return s.contacts.y2; }},
    {"E_kin", "J", "kinetic energy (11)", [](const Sample& s) { return s.energy.kinetic; }},
    {"E_pot", "J", "potential energy (12)", [](const Sample& s) { return s.energy.potential; }},
    {"E_total", "J", "total mechanical energy", [](const Sample& s) { return s.energy.total(); }},
    {"N1", "N", "normal force, wheel 1", [](const Sample& s) { return s.forces.N1; }},
    {"N2", "N", "normal force, wheel 2", [](const Sample& s) { return s.forces.N2; }},
    {"F_x1", "N", "traction along X1, wheel 1", [](const Sample& s) { return s.forces.Fx1; }},
    {"F_x2", "N", "traction along X1, wheel 2", [](const Sample& s) { return s.forces.Fx2; }},
    {"F_y1", "N", "lateral force along Y1, wheel 1", [](const Sample& s) { return s.forces.Fy1; }},
    {"F_y2", "N", "lateral force along Y1, wheel 2", [](const Sample& s) { return s.forces.Fy2; }},
    {"mu1", "1", "friction needed by wheel 1", [](const Sample& s) { return s.forces.mu1; }, true},
    {"mu2", "1", "friction needed by wheel 2", [](const Sample& s) { return s.forces.mu2; }, true},
    {"gamma_wrapped", "rad", "pitch wrapped to (-pi, pi]",
     [](const Sample& s) { return WrapAngle(s.x.gamma()); }},
    // Voltage-driven runs only, after the mechanical columns.
    {"V1", "V", "applied voltage, motor 1 (after clamping)",
     [](const Sample& s) { return MotorOf(s).V1; }},
    {"V2", "V", "applied voltage, motor 2 (after clamping)",
     [](const Sample& s) { return MotorOf(s).V2; }},
    {"i1", "A", "armature current, motor 1", [](const Sample& s) { return MotorOf(s).i1; }},
    {"i2", "A", "armature current, motor 2", [](const Sample& s) { return MotorOf(s).i2; }},
    {"omega_m1", "rad/s", "motor 1 shaft speed n1 (phi1_dot - gamma_dot)",
     [](const Sample& s) { return MotorOf(s).omega1; }},
    {"omega_m2", "rad/s", "motor 2 shaft speed n1 (phi2_dot - gamma_dot)",
     [](const Sample& s) { return MotorOf(s).omega2; }},
    {"P_el", "W", "electrical input power V1 i1 + V2 i2",
     [](const Sample& s) { return MotorOf(s).P1 + MotorOf(s).P2; }},
}};
constexpr std::size_t kMechanicalSignals = 32;

// Closed-loop runs only, after the mechanical (and motor) columns.
const std::array<Signal, 25> kLoopSignals{{
    {"xi", "m", "travelled distance r_w (phi1 + phi2)/2",
     [](const Sample& s) { return LoopOf(s).xi; }},
    {"gamma_ref", "rad", "pitch reference", [](const Sample& s) { return LoopOf(s).ref.gamma; }},
    {"xi_ref", "m", "travelled-distance reference",
     [](const Sample& s) { return LoopOf(s).ref.xi; }},
    {"u_ref", "m/s", "speed reference", [](const Sample& s) { return LoopOf(s).ref.u; }},
    {"theta_ref", "rad", "heading reference", [](const Sample& s) { return LoopOf(s).ref.theta; }},
    {"theta_dot_ref", "rad/s", "heading-rate reference",
     [](const Sample& s) { return LoopOf(s).ref.theta_dot; }},
    {"cross_track", "m", "distance from the reference path",
     [](const Sample& s) { return LoopOf(s).ref.cross_track; }},
    {"x_est", "m", "estimated x", [](const Sample& s) { return LoopOf(s).estimate.x(); }},
    {"y_est", "m", "estimated y", [](const Sample& s) { return LoopOf(s).estimate.y(); }},
    {"theta_est", "rad", "estimated heading",
     [](const Sample& s) { return LoopOf(s).estimate.theta(); }},
    {"gamma_est", "rad", "estimated pitch",
     [](const Sample& s) { return LoopOf(s).estimate.gamma(); }},
    {"u_est", "m/s", "estimated speed", [](const Sample& s) { return LoopOf(s).estimate.u(); }},
    {"theta_dot_est", "rad/s", "estimated heading rate",
     [](const Sample& s) { return LoopOf(s).estimate.theta_dot(); }},
    {"gamma_dot_est", "rad/s", "estimated pitch rate",
     [](const Sample& s) { return LoopOf(s).estimate.gamma_dot(); }},
    {"cmd1", "N*m|V", "command to wheel 1 before limits",
     [](const Sample& s) { return LoopOf(s).command.ch1; }},
    {"cmd2", "N*m|V", "command to wheel 2 before limits",
     [](const Sample& s) { return LoopOf(s).command.ch2; }},
    {"applied1", "N*m|V", "command held on wheel 1 after limits",
     [](const Sample& s) { return LoopOf(s).applied.ch1; }},
    {"applied2", "N*m|V", "command held on wheel 2 after limits",
     [](const Sample& s) { return LoopOf(s).applied.ch2; }},
    {"gyro_y_meas", "rad/s", "last gyro reading, chassis y axis",
     [](const Sample& s) { return LoopOf(s).gyro_pitch_rate; }},
    {"accel_pitch_meas", "rad", "pitch from the last accelerometer reading",
     [](const Sample& s) { return LoopOf(s).accel_pitch; }},
    {"enc1_meas", "rad", "last encoder angle, wheel 1 relative to the chassis",
     [](const Sample& s) { return LoopOf(s).encoder1; }},
    {"enc2_meas", "rad", "last encoder angle, wheel 2 relative to the chassis",
     [](const Sample& s) { return LoopOf(s).encoder2; }},
    {"gamma_err", "rad", "pitch error gamma - gamma_ref",
     [](const Sample& s) { return s.x.gamma() - LoopOf(s).ref.gamma; }},
    {"theta_dot_err", "rad/s", "heading-rate error",
     [](const Sample& s) { return s.x.theta_dot() - LoopOf(s).ref.theta_dot; }},
    {"E_drawn", "J", "actuator energy drawn so far",
     [](const Sample& s) { return LoopOf(s).energy_drawn; }},
}};

// What the one integration loop (Run) needs of a plant: its state size N, the initial state, the
// right-hand side and the sample at an output time.

// Torque inputs: the mechanics alone.
struct TorquePlant {
  static constexpr int N = kStateSize;
  const RunSpec& spec;
  ModelConstants k{spec.plant.robot};  // the constant mass-matrix terms, computed once

  Input Torques(double t) const {
    const InputValues v = spec.input.signal.At(t);
    return {v.ch1, v.ch2};
  }
  numerics::Vec<N> Initial() const { return spec.initial; }
  void Rhs(double t, const numerics::Vec<N>& x, numerics::Vec<N>& dx) const {
    dx = CalcTimeDerivatives(k, spec.plant.variant, State(x), Torques(t));
  }
  Sample At(double t, const numerics::Vec<N>& x) const {
    return MakeSample(spec.plant.robot, spec.plant.variant, t, State(x), Torques(t));
  }
};

// Voltage inputs: the driven plant, N = 11 (currents, starting at 0 A) or 9 (L = 0).
template <int Size>
struct VoltagePlant {
  static constexpr int N = Size;
  const RunSpec& spec;
  const drive::MotorParams& m;

  drive::VoltageInput Voltages(double t) const {
    const InputValues v = spec.input.signal.At(t);
    return {v.ch1, v.ch2};
  }
  numerics::Vec<N> Initial() const {
    numerics::Vec<N> x = numerics::Vec<N>::Zero();
    x.template head<kStateSize>() = spec.initial;
    return x;
  }
  void Rhs(double t, const numerics::Vec<N>& x, numerics::Vec<N>& dx) const {
    dx = drive::CalcDrivenTimeDerivatives<double, N>(spec.plant.robot, m, spec.plant.variant, x,
                                                     Voltages(t));
  }
  Sample At(double t, const numerics::Vec<N>& x) const {
    return MakeDrivenSample<N>(spec.plant.robot, m, spec.plant.variant, t, x, Voltages(t));
  }
};

template <class Plant>
SimulationResult Run(const RunSpec& spec, const Plant& plant) {
  constexpr int N = Plant::N;
  using V = numerics::Vec<N>;
  const auto wall_start = std::chrono::steady_clock::now();
  const SolverSpec& sol = spec.solver;

  auto rhs = [&plant](double t, const V& x, V& dx) { plant.Rhs(t, x, dx); };
  const numerics::OdeOptions opt = detail::ToOdeOptions(sol);
  const std::vector<numerics::OdeEvent<N>> events =
      detail::TerminalEvents<N>(spec.events, spec.plant.robot);

  SimulationResult res;
  const std::vector<double> grid = detail::OutputGrid(sol.duration, sol.output_step);
  res.samples.reserve(grid.size());
  auto observer = [&](double t, const V& x) { res.samples.push_back(plant.At(t, x)); };
  const std::vector<double> breaks = spec.input.signal.Breakpoints(0.0, sol.duration);
  const numerics::OdeResult<N> ode =
      numerics::SolveOde<N>(rhs, 0.0, sol.duration, plant.Initial(), opt, grid, observer,
                            std::span<const numerics::OdeEvent<N>>(events), breaks);
  res.status = ode.status;
  res.message = ode.message;
  res.stats = ode.stats;
  for (const auto& e : ode.events)
    res.events.push_back(detail::DescribeEvent(spec.events, e.name, e.t));
  // The event time itself is the run's last sample, so its final state is recorded.
  if (ode.status == numerics::OdeStatus::kTerminalEvent &&
      (res.samples.empty() || res.samples.back().t < ode.t_final)) {
    res.samples.push_back(plant.At(ode.t_final, ode.x_final));
  }

  detail::CheckSamples(spec.checks, res);
  detail::CheckFinite(res);
  res.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

MotorSummary SummariseMotors(const RunSpec& spec, const SimulationResult& r) {
  MotorSummary m;
  for (const Sample& s : r.samples) {
    const drive::MotorOutputs& o = *s.motor;
    m.peak_current = std::max(m.peak_current, drive::PeakCurrent(o));
    m.peak_voltage = std::max(m.peak_voltage, drive::PeakVoltage(o));
    m.peak_power = std::max(m.peak_power, std::abs(o.P1 + o.P2));
  }
  const double t_end = r.samples.empty() ? 0.0 : r.samples.back().t;
  m.saturation_time = spec.input.signal.TimeBeyond(spec.plant.motor->V_max, 0.0, t_end);
  return m;
}

}  // namespace

namespace detail {

numerics::OdeOptions ToOdeOptions(const SolverSpec& s) {
  numerics::OdeOptions opt;
  opt.method = s.method;
  opt.step = s.Step();
  opt.rtol = s.rtol;
  opt.atol = s.atol;
  opt.max_step = s.MaxStep();
  return opt;
}

std::vector<double> OutputGrid(double duration, double step) {
  std::vector<double> grid;
  const auto n = static_cast<long>(std::floor(duration / step * (1 + 1e-12)));
  grid.reserve(static_cast<std::size_t>(n) + 2);
  for (long k = 0; k <= n; ++k) grid.push_back(std::min(duration, static_cast<double>(k) * step));
  if (duration - grid.back() > 1e-9 * step) grid.push_back(duration);
  return grid;
}

std::string FormatTime(double t) {
  std::ostringstream os;
  os.precision(6);
  os << t << " s";
  return os.str();
}

SimulationEvent DescribeEvent(const EventSpec& ev, const std::string& name, double t) {
  if (name == "pitch_limit") {
    return {name, t,
            "the chassis fell past the pitch limit of " + std::to_string(*ev.pitch_limit) +
                " rad at t = " + FormatTime(t)};
  }
  return {name, t, "the chassis touched the floor at t = " + FormatTime(t)};
}

void CheckFinite(SimulationResult& res) {
  if (!res.ok()) return;  // it has its reason
  const std::span<const Signal> signals = Signals(res);
  for (const Sample& sample : res.samples) {
    for (const Signal& s : signals) {
      const double v = s.get(sample);
      if (std::isfinite(v) || (s.may_be_infinite && !std::isnan(v))) continue;
      res.status = numerics::OdeStatus::kNonFinite;
      res.message = "the signal " + std::string(s.name) + " is " + (std::isnan(v) ? "NaN" : "inf") +
                    " at t = " + FormatTime(sample.t) +
                    " (a value beyond double range: check the magnitudes of the inputs)";
      return;
    }
  }
}

void CheckSamples(const CheckSpec& checks, SimulationResult& res) {
  res.min_normal_force = std::numeric_limits<double>::infinity();
  double first_slip = -1, first_lift = -1;
  if (!res.samples.empty()) {
    const double e0 = res.samples.front().energy.total();
    // Relative to |E(0)|; a run that starts with E(0) = 0 (hanging at rest) is measured against
    // the largest |E| it reaches instead, so the figure stays finite.
    double scale = std::abs(e0);
    if (scale == 0) {
      for (const Sample& s : res.samples) scale = std::max(scale, std::abs(s.energy.total()));
    }
    for (const Sample& s : res.samples) {
      if (scale > 0) {
        res.max_energy_drift =
            std::max(res.max_energy_drift, std::abs(s.energy.total() - e0) / scale);
      }
      const double n = std::min(s.forces.N1, s.forces.N2);
      res.min_normal_force = std::min(res.min_normal_force, n);
      if (n <= 0) {
        if (first_lift < 0) first_lift = s.t;
        continue;  // mu is infinite there; reported as lift-off instead
      }
      const double mu = std::max(s.forces.mu1, s.forces.mu2);
      res.max_mu_required = std::max(res.max_mu_required, mu);
      if (mu > checks.friction_coefficient && first_slip < 0) first_slip = s.t;
    }
  }
  if (first_slip >= 0) {
    std::ostringstream os;
    os << "rolling without slip needs a friction coefficient up to " << res.max_mu_required
       << ", above mu = " << checks.friction_coefficient
       << " (first at t = " << FormatTime(first_slip) << "): the no-slip model is not valid there";
    res.warnings.push_back(os.str());
  }
  if (first_lift >= 0) {
    std::ostringstream os;
    os << "a wheel would leave the floor (normal force down to " << res.min_normal_force
       << " N, first at t = " << FormatTime(first_lift) << "): the model keeps it on the floor";
    res.warnings.push_back(os.str());
  }
}

}  // namespace detail

std::span<const Signal> Signals(bool with_motor, bool with_loop) {
  static const std::array<std::vector<Signal>, 4> lists = [] {
    std::array<std::vector<Signal>, 4> l;
    for (int k = 0; k < 4; ++k) {
      const bool motor = k & 1, loop = k & 2;
      l[k].assign(kSignals.begin(),
                  kSignals.begin() + (motor ? kSignals.size() : kMechanicalSignals));
      if (loop) l[k].insert(l[k].end(), kLoopSignals.begin(), kLoopSignals.end());
    }
    return l;
  }();
  return lists[(with_motor ? 1 : 0) + (with_loop ? 2 : 0)];
}

namespace {
bool HasMotorOutputs(const SimulationResult& run) {
  return !run.samples.empty() && run.samples.front().motor.has_value();
}
}  // namespace

std::span<const Signal> Signals(const SimulationResult& run) {
  return Signals(HasMotorOutputs(run), run.closed_loop.has_value());
}

std::string_view SignalUnit(const Signal& s, const SimulationResult& run) {
  if (s.unit != "N*m|V") return s.unit;
  return HasMotorOutputs(run) ? "V" : "N*m";
}

Sample MakeSample(const Params& p, Variant variant, double t, const State& x, const Input& in,
                  std::span<const AppliedForce> loads) {
  Sample s;
  s.t = t;
  s.x = x;
  s.input = in;
  s.wheel_rates = CalcWheelRates(p, x);
  s.energy = CalcEnergy(p, x);
  s.forces = CalcContactForces(p, variant, x, in, loads);
  s.contacts = CalcContactPoints(p, x);
  return s;
}

template <int N>
Sample MakeDrivenSample(const Params& p, const drive::MotorParams& m, Variant variant, double t,
                        const Eigen::Matrix<double, N, 1>& x, const drive::VoltageInput& v,
                        std::span<const AppliedForce> loads) {
  const drive::MotorOutputs out = drive::CalcMotorOutputs<N>(p, m, x, v);
  Sample s =
      MakeSample(p, variant, t, State(x.template head<kStateSize>()), {out.tau1, out.tau2}, loads);
  s.motor = out;
  return s;
}
template Sample MakeDrivenSample<kStateSize>(const Params&, const drive::MotorParams&, Variant,
                                             double, const Eigen::Matrix<double, kStateSize, 1>&,
                                             const drive::VoltageInput&,
                                             std::span<const AppliedForce>);
template Sample MakeDrivenSample<drive::kDrivenStateSize>(
    const Params&, const drive::MotorParams&, Variant, double,
    const Eigen::Matrix<double, drive::kDrivenStateSize, 1>&, const drive::VoltageInput&,
    std::span<const AppliedForce>);

SimulationResult Simulate(const RunSpec& spec) {
  ThrowIfErrors(Validate(spec));
  if (spec.loop) {
    const std::unique_ptr<control::Controller> controller = detail::DesignLoopController(spec);
    return detail::RunValidatedLoop(spec, *controller, nullptr);
  }
  if (spec.input.quantity == InputQuantity::kTorque) return Run(spec, TorquePlant{spec});
  const drive::MotorParams& m = *spec.plant.motor;
  SimulationResult r = m.L > 0 ? Run(spec, VoltagePlant<drive::kDrivenStateSize>{spec, m})
                               : Run(spec, VoltagePlant<kStateSize>{spec, m});
  r.motor = SummariseMotors(spec, r);
  return r;
}

IntegrationError EstimateIntegrationError(const RunSpec& spec, const SimulationResult& run) {
  RunSpec ref = spec;
  IntegrationError e;
  if (ref.solver.method == numerics::Method::kRk4) {
    ref.solver.step = ref.solver.Step() / 4;
    e.reference = "rk4 at step/4";
  } else {
    ref.solver.rtol /= 1000;
    ref.solver.atol /= 1000;
    e.reference = "dopri5 at rtol/1000, atol/1000";
  }
  const SimulationResult r = Simulate(ref);
  const std::size_t n = std::min(r.samples.size(), run.samples.size());
  for (std::size_t i = 0; i < n; ++i) {
    const State d = run.samples[i].x - r.samples[i].x;
    e.max_position = std::max(e.max_position, std::hypot(d.x(), d.y()));
    e.max_angle = std::max({e.max_angle, std::abs(d.theta()), std::abs(d.gamma())});
    e.max_speed = std::max(e.max_speed, std::abs(d.u()));
    e.max_rate = std::max({e.max_rate, std::abs(d.theta_dot()), std::abs(d.gamma_dot())});
  }
  return e;
}

}  // namespace twip::sim
