#include "twip/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <stdexcept>

#include "twip/control/estimation.hpp"
#include "twip/sim/run_common.hpp"

namespace twip {
namespace {

using control::ClosedLoopSpec;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Instants that coincide up to rounding (k/rate computed for different rates) are one instant.
bool SameInstant(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }

// A periodic schedule k * period, k = 0, 1, ... (no accumulated rounding).
struct Periodic {
  double period = kInf;
  long k = 0;
  double Next() const { return std::isfinite(period) ? static_cast<double>(k) * period : kInf; }
  bool Due(double t) const { return SameInstant(Next(), t) || Next() < t; }
  void Advance() { ++k; }
};

InputValues Clamp(const InputValues& v, double limit) {
  return {std::clamp(v.ch1, -limit, limit), std::clamp(v.ch2, -limit, limit)};
}

// The plant between two instants: the mechanics (N = 9) or the driven plant (N = 9 or 11) under
// the held command and the current loads, plus one extra state: the actuator energy drawn.
template <int N>
struct LoopPlant {
  static constexpr int M = N + 1;
  Variant variant;
  const drive::MotorParams* motor = nullptr;  // voltage-driven plant, else torques
  Params p;                                  // current plant parameters (payload, slope)
  ModelConstants k{p};                       // p's constant mass-matrix terms (SetParams keeps them)
  double g_full = 9.81;                      // gravity before the slope split [m/s^2]
  InputValues held;                          // command on the plant [N m or V]
  bool push_active = false;
  control::PushSpec push;
  double slope = 0, slope_direction = 0;

  void SetParams(const Params& q) {
    p = q;
    k = ModelConstants(q);
  }

  // Loads at state x: the push (if active) and the along-floor gravity of a slope.
  int Loads(const State& x, std::array<AppliedForce, 3>& out) const {
    int n = 0;
    if (push_active) out[n++] = {push.force_x, push.force_y, 0, push.height};
    if (slope != 0) {
      const auto s = SlopeLoads(p, x, slope, slope_direction, g_full);
      out[n++] = s[0];
      out[n++] = s[1];
    }
    return n;
  }
  GeneralizedForces Generalized(const State& x) const {
    std::array<AppliedForce, 3> loads;
    const int n = Loads(x, loads);
    GeneralizedForces q;
    for (int i = 0; i < n; ++i) q += CalcGeneralizedForces(x, loads[i]);
    return q;
  }

  void Rhs(double, const sim::Vec<M>& z, sim::Vec<M>& dz) const {
    const State q = z.template head<kStateSize>();
    const GeneralizedForces qe = Generalized(q);
    const WheelRatesT<double> w = CalcWheelRates(p, q);
    if (!motor) {
      const Input tau{held.ch1, held.ch2};
      dz.template head<kStateSize>() = CalcTimeDerivatives(k, variant, q, tau, qe);
      dz[N] = tau.tau1 * (w.phi1_dot - q.gamma_dot()) + tau.tau2 * (w.phi2_dot - q.gamma_dot());
    } else {
      const sim::Vec<N> x = z.template head<N>();
      const drive::VoltageInput v{held.ch1, held.ch2};
      dz.template head<N>() = drive::CalcDrivenTimeDerivatives<double, N>(p, *motor, variant, x, v, qe);
      const drive::ArmatureT<double> a = drive::CalcArmature<double, N>(p, *motor, x, v);
      dz[N] = a.v.V1 * a.i1 + a.v.V2 * a.i2;
    }
  }

  // True accelerations at z under the held command (what an accelerometer feels).
  AccelerationsT<double> Accelerations(const sim::Vec<M>& z) const {
    sim::Vec<M> dz;
    Rhs(0, z, dz);
    return {dz[kU], dz[kThetaDot], dz[kGammaDot]};
  }

  Sample At(double t, const sim::Vec<M>& z) const {
    const State q = z.template head<kStateSize>();
    std::array<AppliedForce, 3> loads;
    const int n = Loads(q, loads);
    const std::span<const AppliedForce> l(loads.data(), static_cast<std::size_t>(n));
    if (!motor) return MakeSample(p, variant, t, q, Input{held.ch1, held.ch2}, l);
    return MakeDrivenSample<N>(p, *motor, variant, t, z.template head<N>(),
                               drive::VoltageInput{held.ch1, held.ch2}, l);
  }
};

// Error statistics of one quantity over the samples from t_start on.
template <class Err>
TrackingMetric Track(std::string name, std::string unit, double floor,
                     const std::vector<Sample>& samples, double t_start, Err err) {
  TrackingMetric m;
  m.name = std::move(name);
  m.unit = std::move(unit);
  double sum2 = 0, first = 0;
  long n = 0;
  for (const Sample& s : samples) {
    if (s.t < t_start) continue;
    const double e = err(s);
    if (n == 0) first = e;
    sum2 += e * e;
    m.peak = std::max(m.peak, std::abs(e));
    if (first != 0 && e * first < 0) m.overshoot = std::max(m.overshoot, std::abs(e) / std::abs(first) * 100);
    m.final = e;
    ++n;
  }
  if (n == 0) return m;
  m.rms = std::sqrt(sum2 / static_cast<double>(n));
  const double band = std::max(0.02 * m.peak, floor);
  m.settling_time = 0;
  for (auto it = samples.rbegin(); it != samples.rend() && it->t >= t_start; ++it) {
    if (std::abs(err(*it)) > band) {
      m.settling_time = it == samples.rbegin() ? std::numeric_limits<double>::quiet_NaN() : it->t;
      break;
    }
  }
  return m;
}

// Which channels a run tracks, from the reference and the controller.
std::vector<TrackingMetric> TrackingMetrics(const ClosedLoopSpec& cl, const std::vector<Sample>& s) {
  const control::ReferenceSpec& r = cl.reference;
  const auto ref = [](const Sample& x) -> const control::ReferenceValues& { return x.loop->ref; };
  std::vector<TrackingMetric> out;
  out.push_back(Track("pitch", "rad", 1e-2, s, 0, [&](const Sample& x) { return x.x.gamma() - ref(x).gamma; }));
  const double t0 = r.t_step;
  if (!r.waypoints.empty()) {
    out.push_back(Track("cross_track", "m", 1e-2, s, t0, [&](const Sample& x) { return ref(x).cross_track; }));
    out.push_back(Track("speed", "m/s", 2e-2, s, t0, [&](const Sample& x) { return x.x.u() - ref(x).u; }));
    return out;
  }
  if (r.position) {
    out.push_back(Track("position", "m", 1e-2, s, t0, [&](const Sample& x) { return x.loop->xi - ref(x).xi; }));
  } else {
    out.push_back(Track("speed", "m/s", 2e-2, s, t0, [&](const Sample& x) { return x.x.u() - ref(x).u; }));
  }
  if (r.theta) {
    out.push_back(Track("heading", "rad", 1e-2, s, t0, [&](const Sample& x) { return x.x.theta() - ref(x).theta; }));
  } else {
    out.push_back(Track("yaw_rate", "rad/s", 2e-2, s, t0,
                        [&](const Sample& x) { return x.x.theta_dot() - ref(x).theta_dot; }));
  }
  return out;
}

template <int N>
SimulationResult RunLoop(const Scenario& sc, const drive::MotorParams* motor) {
  using Plant = LoopPlant<N>;
  constexpr int M = Plant::M;
  using V = sim::Vec<M>;
  const auto wall_start = std::chrono::steady_clock::now();
  const ClosedLoopSpec& cl = *sc.closed_loop;
  const control::ControllerSpec& cs = cl.controller;
  const control::DisturbanceSpec& dist = cl.disturbance;

  Plant plant;
  plant.variant = sc.variant;
  plant.motor = motor;
  plant.SetParams(ParamsOnSlope(sc.params, dist.slope));
  plant.g_full = sc.params.g;
  plant.slope = dist.slope;
  plant.slope_direction = dist.slope_direction;
  if (dist.push) plant.push = *dist.push;

  // The controller is designed on the nominal robot (no payload, flat floor).
  const std::unique_ptr<control::Controller> controller = control::MakeController(
      cs, sc.params, cs.output == InputQuantity::kVoltage ? sc.motor : std::nullopt);
  control::Reference reference(cl.reference, sc.params, sc.initial);
  control::Estimation estimation(cl.sensors, cl.estimator, sc.params, sc.initial);
  const double limit = cs.output == InputQuantity::kVoltage ? motor->V_max : cs.torque_limit;

  // Schedules.
  Periodic tick{1.0 / cs.rate};
  Periodic imu{estimation.ImuPeriod()};
  Periodic enc{estimation.EncoderPeriod()};
  struct Pending {
    double t;            // when it takes effect [s]
    InputValues value;   // after limits
    bool saturated;      // the limits changed it
  };
  std::deque<Pending> pending;  // delayed commands
  double push_start = kInf, push_end = kInf, payload_time = kInf;
  if (dist.push) push_start = dist.push->t, push_end = dist.push->t + dist.push->duration;
  if (dist.payload) payload_time = dist.payload->t;

  sim::OdeOptions opt;
  opt.method = sc.integrator == IntegratorKind::kRk4 ? sim::Method::kRk4 : sim::Method::kDormandPrince54;
  opt.step = sc.step;
  opt.rtol = sc.rtol;
  opt.atol = sc.atol;
  opt.max_step = sc.max_step;
  const std::vector<sim::OdeEvent<M>> events = sim_detail::TerminalEvents<M>(sc, plant.p);

  SimulationResult res;
  ClosedLoopSummary summary;
  summary.controller = std::string(control::ControllerKindName(cs.kind));
  summary.design_poles = controller->DesignPoles();
  summary.gain = controller->Gain();

  LoopSample loop;  // the controller's view, held between instants
  bool held_saturated = false;
  const std::vector<double> grid = sim_detail::OutputGrid(sc.duration, sc.output_step);
  res.samples.reserve(grid.size());
  std::size_t gi = 0;

  V z = V::Zero();
  z.template head<kStateSize>() = sc.initial;
  double t = 0;

  const auto record = [&](double ts, const V& zs) {
    Sample s = plant.At(ts, zs);
    LoopSample l = loop;
    l.xi = control::Xi(plant.p, s.x);
    l.energy_drawn = zs[N];
    s.loop = l;
    res.samples.push_back(std::move(s));
  };

  // Everything that happens at instant t, in the documented order.
  const auto instant = [&](double now) {
    if (SameInstant(now, payload_time) || (payload_time < now)) {
      plant.SetParams(ParamsOnSlope(WithPayload(sc.params, dist.payload->mass, dist.payload->height), dist.slope));
      payload_time = kInf;
    }
    if (SameInstant(now, push_start) || push_start < now) plant.push_active = true, push_start = kInf;
    if (SameInstant(now, push_end) || push_end < now) plant.push_active = false, push_end = kInf;
    while (!pending.empty() && (SameInstant(pending.front().t, now) || pending.front().t < now)) {
      plant.held = pending.front().value;
      held_saturated = pending.front().saturated;
      pending.pop_front();
    }
    const State x = z.template head<kStateSize>();
    if (imu.Due(now)) {
      estimation.SampleImu(now, plant.p, x, plant.Accelerations(z));
      imu.Advance();
    }
    if (enc.Due(now)) {
      estimation.SampleEncoders(now, x);
      enc.Advance();
    }
    if (tick.Due(now)) {
      const State x_hat = estimation.Estimate(x);
      loop.estimate = x_hat;
      loop.ref = reference.At(now, x_hat);
      loop.command = controller->Compute(now, x_hat, loop.ref);
      loop.applied = Clamp(loop.command, limit);
      controller->Applied(loop.command, loop.applied);
      const bool saturated = loop.applied.ch1 != loop.command.ch1 || loop.applied.ch2 != loop.command.ch2;
      if (cs.delay > 0) {
        pending.push_back({now + cs.delay, loop.applied, saturated});
      } else {
        plant.held = loop.applied;
        held_saturated = saturated;
      }
      ++summary.ticks;
      tick.Advance();
    }
    const control::Measurements m = estimation.Last();
    loop.gyro_pitch_rate = m.gyro_y;
    loop.accel_pitch = m.accel_pitch;
    loop.encoder1 = m.encoder1;
    loop.encoder2 = m.encoder2;
  };

  instant(0);
  if (gi < grid.size() && SameInstant(grid[gi], 0)) record(0, z), ++gi;
  sim::OdeStats stats;
  sim::OdeStatus status = sim::OdeStatus::kCompleted;
  std::string message;
  std::vector<double> seg_grid;
  while (t < sc.duration && !SameInstant(t, sc.duration)) {
    double t_next = std::min({tick.Next(), imu.Next(), enc.Next(), push_start, push_end, payload_time,
                              sc.duration});
    if (!pending.empty()) t_next = std::min(t_next, pending.front().t);
    if (!(t_next > t)) t_next = std::nextafter(t, kInf);  // guard; instants are processed at t
    seg_grid.clear();
    while (gi < grid.size() && grid[gi] < t_next && !SameInstant(grid[gi], t_next)) seg_grid.push_back(grid[gi++]);
    auto rhs = [&plant](double tt, const V& x, V& dx) { plant.Rhs(tt, x, dx); };
    auto observer = [&](double ts, const V& zs) { record(ts, zs); };
    const sim::OdeResult<M> ode = sim::SolveOde<M>(rhs, t, t_next, z, opt, seg_grid, observer,
                                                   std::span<const sim::OdeEvent<M>>(events));
    stats.steps_accepted += ode.stats.steps_accepted;
    stats.steps_rejected += ode.stats.steps_rejected;
    stats.rhs_evaluations += ode.stats.rhs_evaluations;
    stats.smallest_step = std::min(stats.smallest_step, ode.stats.smallest_step);
    stats.largest_step = std::max(stats.largest_step, ode.stats.largest_step);
    if (held_saturated) summary.saturation_time += ode.t_final - t;
    z = ode.x_final;
    t = ode.t_final;
    if (ode.status != sim::OdeStatus::kCompleted) {
      status = ode.status;
      message = ode.message;
      for (const auto& e : ode.events) res.events.push_back(sim_detail::DescribeEvent(sc, e.name, e.t));
      if (res.samples.empty() || res.samples.back().t < t) record(t, z);
      break;
    }
    instant(t);
    if (gi < grid.size() && SameInstant(grid[gi], t)) record(t, z), ++gi;
  }
  res.status = status;
  res.message = message;
  res.stats = stats;
  sim_detail::CheckSamples(sc, res);

  // Figures of merit.
  for (const SimulationEvent& e : res.events) {
    summary.fell = true;
    summary.fall_time = e.t;
  }
  for (const Sample& s : res.samples) {
    summary.peak_pitch = std::max(summary.peak_pitch, std::abs(s.x.gamma()));
    summary.peak_torque = std::max({summary.peak_torque, std::abs(s.input.tau1), std::abs(s.input.tau2)});
    if (s.motor) {
      summary.peak_voltage = std::max({summary.peak_voltage, std::abs(s.motor->V1), std::abs(s.motor->V2)});
      summary.peak_current = std::max({summary.peak_current, std::abs(s.motor->i1), std::abs(s.motor->i2)});
    }
  }
  summary.energy_drawn = z[N];
  summary.tracking = TrackingMetrics(cl, res.samples);
  res.closed_loop = std::move(summary);
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return res;
}

}  // namespace

Params ParamsOnSlope(const Params& p, double slope) {
  Params q = p;
  q.g = p.g * std::cos(slope);
  return q;
}

std::array<AppliedForce, 2> SlopeLoads(const Params& p, const State& x, double slope,
                                       double direction, double g) {
  // Downhill along-floor gravity g sin(slope), seen in frame 1 (heading theta).
  const double a = g * std::sin(slope);
  const double c = std::cos(direction - x.theta()), s = std::sin(direction - x.theta());
  const double m_wheels = 2 * p.m_w;
  return {AppliedForce{-p.m_ch * a * c, -p.m_ch * a * s, 0, p.h},
          AppliedForce{-m_wheels * a * c, -m_wheels * a * s, 0, 0}};
}

SimulationResult SimulateClosedLoop(const Scenario& sc) {
  if (!sc.closed_loop) throw std::invalid_argument("SimulateClosedLoop: the scenario has no [controller]");
  const control::ControllerSpec& cs = sc.closed_loop->controller;
  if (cs.output == InputQuantity::kTorque) return RunLoop<kStateSize>(sc, nullptr);
  if (!sc.motor) throw std::invalid_argument("SimulateClosedLoop: voltage output needs [motor]");
  SimulationResult r = sc.motor->L > 0 ? RunLoop<drive::kDrivenStateSize>(sc, &*sc.motor)
                                       : RunLoop<kStateSize>(sc, &*sc.motor);
  return r;
}

}  // namespace twip
