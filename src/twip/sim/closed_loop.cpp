#include "twip/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>

#include "twip/control/estimation.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/run_common.hpp"
#include "twip/sim/torque_plant.hpp"

namespace twip {
namespace {

using control::ClosedLoopSpec;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Instants that coincide up to rounding (k/rate computed for different rates) are one instant.
// "Never" (infinity) coincides with no instant: without the isfinite test inf <= 1e-12 * inf
// made every instant "the payload's time" (and the push's), re-applying an absent payload.
bool SameInstant(double a, double b) {
  return std::isfinite(b) && std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b));
}

// A periodic schedule k * period, k = 0, 1, ... (no accumulated rounding).
class Periodic {
 public:
  Periodic() = default;
  explicit Periodic(double period) : period_(period), next_(std::isfinite(period) ? 0.0 : kInf) {}
  double Next() const { return next_; }
  bool Due(double t) const { return next_ <= t || SameInstant(next_, t); }
  void Advance() {
    ++k_;
    if (std::isfinite(period_)) next_ = static_cast<double>(k_) * period_;
  }

 private:
  double period_ = kInf;
  long k_ = 0;
  double next_ = kInf;  // k_ * period_, kept (it is read several times per instant)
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
    if constexpr (N == kStateSize) {
      if (!motor) return sim::CalcTorquePlantTimeDerivatives(k, variant, Input{held.ch1, held.ch2}, qe, z, dz);
    }
    const sim::Vec<N> x = z.template head<N>();
    const drive::VoltageInput v{held.ch1, held.ch2};
    dz.template head<N>() = drive::CalcDrivenTimeDerivatives<double, N>(p, *motor, variant, x, v, qe);
    const drive::ArmatureT<double> a = drive::CalcArmature<double, N>(p, *motor, x, v);
    dz[N] = a.v.V1 * a.i1 + a.v.V2 * a.i2;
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

// One closed-loop run: everything but the integration of the plant between two instants, so that
// the same code serves a run integrated on its own (SolveOde per segment, RunLoop below) and
// runs integrated together in SIMD lanes (sim/batch.cpp). Use:
//   LoopRun r(sc, motor);
//   while (!r.Done()) { t_next = r.NextInstant(); grid = r.SegmentGrid(t_next);
//                       ode = <integrate r.plant() from r.t(), r.z() to t_next, sampling grid
//                              into r.Record and checking r.Events()>; r.EndSegment(ode); }
//   SimulationResult res = r.Finish();
template <int N>
class LoopRun {
 public:
  using Plant = LoopPlant<N>;
  static constexpr int M = Plant::M;
  using V = sim::Vec<M>;

  LoopRun(const Scenario& sc, const drive::MotorParams* motor)
      : sc_(sc),
        cl_(*sc.closed_loop),
        cs_(cl_.controller),
        dist_(cl_.disturbance),
        wall_start_(std::chrono::steady_clock::now()),
        // The controller is designed on the nominal robot (no payload, flat floor).
        controller_(control::MakeController(cs_, sc.params,
                                            cs_.output == InputQuantity::kVoltage ? sc.motor : std::nullopt)),
        reference_(cl_.reference, sc.params, sc.initial),
        estimation_(cl_.sensors, cl_.estimator, sc.params, sc.initial) {
    plant_.variant = sc.variant;
    plant_.motor = motor;
    plant_.SetParams(ParamsOnSlope(sc.params, dist_.slope));
    plant_.g_full = sc.params.g;
    plant_.slope = dist_.slope;
    plant_.slope_direction = dist_.slope_direction;
    if (dist_.push) plant_.push = *dist_.push;
    limit_ = cs_.output == InputQuantity::kVoltage ? motor->V_max : cs_.torque_limit;
    tick_ = Periodic(1.0 / cs_.rate);
    imu_ = Periodic(estimation_.ImuPeriod());
    enc_ = Periodic(estimation_.EncoderPeriod());
    if (dist_.push) push_start_ = dist_.push->t, push_end_ = dist_.push->t + dist_.push->duration;
    if (dist_.payload) payload_time_ = dist_.payload->t;

    opt_.method = sc.integrator == IntegratorKind::kRk4 ? sim::Method::kRk4 : sim::Method::kDormandPrince54;
    opt_.step = sc.step;
    opt_.rtol = sc.rtol;
    opt_.atol = sc.atol;
    opt_.max_step = sc.max_step;
    events_ = sim_detail::TerminalEvents<M>(sc, plant_.p);

    summary_.controller = std::string(control::ControllerKindName(cs_.kind));
    summary_.design_poles = controller_->DesignPoles();
    summary_.gain = controller_->Gain();
    grid_ = sim_detail::OutputGrid(sc.duration, sc.output_step);
    res_.samples.reserve(grid_.size());
    z_.template head<kStateSize>() = sc.initial;
    Instant(0);
    if (gi_ < grid_.size() && SameInstant(grid_[gi_], 0)) Record(0, z_), ++gi_;
  }
  LoopRun(const LoopRun&) = delete;
  LoopRun& operator=(const LoopRun&) = delete;

  const Plant& plant() const { return plant_; }
  const sim::OdeOptions& options() const { return opt_; }
  std::span<const sim::OdeEvent<M>> Events() const { return events_; }
  double t() const { return t_; }
  const V& z() const { return z_; }
  bool Done() const { return stopped_ || !(t_ < sc_.duration && !SameInstant(t_, sc_.duration)); }

  /// The next instant after t() where something happens (the end of the next segment) [s].
  double NextInstant() const { return next_instant_; }

  /// The output times inside (t(), t_next) (those at t_next are recorded after its instant).
  const std::vector<double>& SegmentGrid(double t_next) {
    seg_grid_.clear();
    while (gi_ < grid_.size() && grid_[gi_] < t_next && !SameInstant(grid_[gi_], t_next))
      seg_grid_.push_back(grid_[gi_++]);
    return seg_grid_;
  }

  /// Records the plant at ts, as sampled inside a segment.
  void Record(double ts, const V& zs) {
    Sample s = plant_.At(ts, zs);
    LoopSample l = loop_;
    l.xi = control::Xi(plant_.p, s.x);
    l.energy_drawn = zs[N];
    s.loop = l;
    res_.samples.push_back(std::move(s));
  }

  /// Takes the segment's outcome: a completed one goes on with the instant at its end, a failed
  /// one or a terminal event ends the run.
  void EndSegment(const sim::OdeResult<M>& ode) {
    stats_.steps_accepted += ode.stats.steps_accepted;
    stats_.steps_rejected += ode.stats.steps_rejected;
    stats_.rhs_evaluations += ode.stats.rhs_evaluations;
    stats_.smallest_step = std::min(stats_.smallest_step, ode.stats.smallest_step);
    stats_.largest_step = std::max(stats_.largest_step, ode.stats.largest_step);
    if (held_saturated_) summary_.saturation_time += ode.t_final - t_;
    z_ = ode.x_final;
    t_ = ode.t_final;
    if (ode.status != sim::OdeStatus::kCompleted) {
      status_ = ode.status;
      message_ = ode.message;
      for (const auto& e : ode.events) res_.events.push_back(sim_detail::DescribeEvent(sc_, e.name, e.t));
      if (res_.samples.empty() || res_.samples.back().t < t_) Record(t_, z_);
      stopped_ = true;
      return;
    }
    Instant(t_);
    if (gi_ < grid_.size() && SameInstant(grid_[gi_], t_)) Record(t_, z_), ++gi_;
  }

  /// The result with its figures of merit.
  SimulationResult Finish() {
    res_.status = status_;
    res_.message = message_;
    res_.stats = stats_;
    sim_detail::CheckSamples(sc_, res_);
    for (const SimulationEvent& e : res_.events) {
      summary_.fell = true;
      summary_.fall_time = e.t;
    }
    for (const Sample& s : res_.samples) {
      summary_.peak_pitch = std::max(summary_.peak_pitch, std::abs(s.x.gamma()));
      summary_.peak_torque = std::max({summary_.peak_torque, std::abs(s.input.tau1), std::abs(s.input.tau2)});
      if (s.motor) {
        summary_.peak_voltage = std::max({summary_.peak_voltage, std::abs(s.motor->V1), std::abs(s.motor->V2)});
        summary_.peak_current = std::max({summary_.peak_current, std::abs(s.motor->i1), std::abs(s.motor->i2)});
      }
    }
    summary_.energy_drawn = z_[N];
    summary_.tracking = TrackingMetrics(cl_, res_.samples);
    res_.closed_loop = std::move(summary_);
    res_.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    return std::move(res_);
  }

 private:
  struct Pending {
    double t;            // when it takes effect [s]
    InputValues value;   // after limits
    bool saturated;      // the limits changed it
  };

  // Everything that happens at instant t, in the documented order.
  void Instant(double now) {
    if (SameInstant(now, payload_time_) || (payload_time_ < now)) {
      plant_.SetParams(ParamsOnSlope(WithPayload(sc_.params, dist_.payload->mass, dist_.payload->height), dist_.slope));
      payload_time_ = kInf;
    }
    if (SameInstant(now, push_start_) || push_start_ < now) plant_.push_active = true, push_start_ = kInf;
    if (SameInstant(now, push_end_) || push_end_ < now) plant_.push_active = false, push_end_ = kInf;
    while (!pending_.empty() && (SameInstant(pending_.front().t, now) || pending_.front().t < now)) {
      plant_.held = pending_.front().value;
      held_saturated_ = pending_.front().saturated;
      pending_.pop_front();
    }
    const State x = z_.template head<kStateSize>();
    if (imu_.Due(now)) {
      estimation_.SampleImu(now, plant_.p, x, plant_.Accelerations(z_));
      imu_.Advance();
    }
    if (enc_.Due(now)) {
      estimation_.SampleEncoders(now, x);
      enc_.Advance();
    }
    if (tick_.Due(now)) {
      const State x_hat = estimation_.Estimate(x);
      loop_.estimate = x_hat;
      loop_.ref = reference_.At(now, x_hat);
      loop_.command = controller_->Compute(now, x_hat, loop_.ref);
      loop_.applied = Clamp(loop_.command, limit_);
      controller_->Applied(loop_.command, loop_.applied);
      const bool saturated = loop_.applied.ch1 != loop_.command.ch1 || loop_.applied.ch2 != loop_.command.ch2;
      if (cs_.delay > 0) {
        pending_.push_back({now + cs_.delay, loop_.applied, saturated});
      } else {
        plant_.held = loop_.applied;
        held_saturated_ = saturated;
      }
      ++summary_.ticks;
      tick_.Advance();
    }
    const control::Measurements m = estimation_.Last();
    loop_.gyro_pitch_rate = m.gyro_y;
    loop_.accel_pitch = m.accel_pitch;
    loop_.encoder1 = m.encoder1;
    loop_.encoder2 = m.encoder2;
    next_instant_ = std::min({tick_.Next(), imu_.Next(), enc_.Next(), push_start_, push_end_, payload_time_,
                              sc_.duration});
    if (!pending_.empty()) next_instant_ = std::min(next_instant_, pending_.front().t);
    if (!(next_instant_ > now)) next_instant_ = std::nextafter(now, kInf);  // guard; instants are processed at t
  }

  const Scenario& sc_;
  const ClosedLoopSpec& cl_;
  const control::ControllerSpec& cs_;
  const control::DisturbanceSpec& dist_;
  std::chrono::steady_clock::time_point wall_start_;
  Plant plant_;
  std::unique_ptr<control::Controller> controller_;
  control::Reference reference_;
  control::Estimation estimation_;
  double limit_ = kInf;
  Periodic tick_, imu_, enc_;  // schedules
  std::deque<Pending> pending_;  // delayed commands
  double push_start_ = kInf, push_end_ = kInf, payload_time_ = kInf;
  double next_instant_ = kInf;  // NextInstant(), set by each Instant
  sim::OdeOptions opt_;
  std::vector<sim::OdeEvent<M>> events_;
  SimulationResult res_;
  ClosedLoopSummary summary_;
  LoopSample loop_;  // the controller's view, held between instants
  bool held_saturated_ = false;
  std::vector<double> grid_, seg_grid_;
  std::size_t gi_ = 0;
  V z_ = V::Zero();
  double t_ = 0;
  sim::OdeStats stats_;
  sim::OdeStatus status_ = sim::OdeStatus::kCompleted;
  std::string message_;
  bool stopped_ = false;
};

// A run integrated on its own: SolveOde from instant to instant.
template <int N>
SimulationResult RunLoop(const Scenario& sc, const drive::MotorParams* motor) {
  LoopRun<N> run(sc, motor);
  using V = typename LoopRun<N>::V;
  constexpr int M = LoopRun<N>::M;
  while (!run.Done()) {
    const double t_next = run.NextInstant();
    const std::vector<double>& seg_grid = run.SegmentGrid(t_next);
    auto rhs = [&run](double tt, const V& x, V& dx) { run.plant().Rhs(tt, x, dx); };
    auto observer = [&run](double ts, const V& zs) { run.Record(ts, zs); };
    run.EndSegment(sim::SolveOde<M>(rhs, run.t(), t_next, run.z(), run.options(), seg_grid, observer,
                                    run.Events()));
  }
  return run.Finish();
}

// |pitch| below which no terminal event of the run can fire, with a margin for the rounding of
// the events' own functions: the pitch limit, and a quarter turn if the chassis can touch the
// floor (its clearance r_w + extent cos(gamma) is positive for |gamma| < pi/2).
double SafePitch(const Scenario& sc, std::span<const sim::OdeEvent<kStateSize + 1>> events) {
  for (const auto& e : events)  // a new terminal event needs its bound here
    if (e.name != "pitch_limit" && e.name != "floor_contact")
      throw std::logic_error("SafePitch: no pitch bound for the event '" + e.name + "'");
  double safe = kInf;
  if (sc.pitch_limit) safe = std::min(safe, *sc.pitch_limit);
  if (sc.floor_contact && sc.params.chassis_extent > sc.params.r_w) safe = std::min(safe, std::numbers::pi / 2);
  return safe * (1 - 1e-9) - 1e-9;
}

// LaneSegment's arrays, kept from segment to segment (zeroing ~10 kB per segment showed).
struct LaneWorkspace {
  static constexpr int M = LoopRun<kStateSize>::M;
  sim::TorquePlantLanes plant;
  std::array<sim::LaneVec, 2> xb, fb;                  // the step's start and end, swapped by index
  sim::detail::HermiteInterpolant<sim::LaneVec> step;  // all lanes
  sim::LaneVec xs;                                     // interpolated at a grid point
  std::array<sim::OdeResult<M>, sim::kLaneCount> res;  // each lane's segment
  sim::detail::HermiteStep<M> lane;                    // one lane, for its events
  int cur = 0;                                         // xb[cur], fb[cur]: the current point
  bool loaded = false;                                 // the lanes hold the runs' robots
  std::array<int, sim::kLaneCount> twin_of;            // an idle lane: the live lane it copies
  LaneWorkspace() { twin_of.fill(-1); }
};

// Lane i is 0 if every component of lane i of v is finite, NaN otherwise.
sim::LaneScalar NonFinite(const sim::LaneVec& v) {
  sim::LaneScalar bad = 0.0;
  for (int j = 0; j < sim::kTorquePlantSize; ++j) bad += v[j] - v[j];
  return bad;
}

// Integrates the plants of the runs that are not done from their common t() to t_next, as
// SolveOde's RK4 would for each on its own, and hands each its segment's outcome.
//
// Per step: the kernel of sim/batch.hpp for all lanes; a lane whose |pitch| leaves SafePitch
// goes through SolveOde's own event and sampling code (detail::StepSampler) for that step, the
// others are sampled on the output grid by the same Hermite interpolant, evaluated for all lanes.
void LaneSegment(std::span<const std::unique_ptr<LoopRun<kStateSize>>> runs, std::span<const int> live,
                 std::span<const double> safe_pitch, double t0, double t1, std::span<const double> grid,
                 LaneWorkspace& w) {
  using Run = LoopRun<kStateSize>;
  constexpr int M = Run::M;
  using V = Run::V;
  using sim::LaneVec;
  const double h = runs[live[0]]->options().step;

  sim::TorquePlantLanes& plant = w.plant;
  plant.variant = runs[live[0]]->plant().variant;
  std::array<LaneVec, 2>& xb = w.xb;
  std::array<LaneVec, 2>& fb = w.fb;
  int& cur = w.cur;
  // The robots and their states stay in the lanes from segment to segment (lanes have no
  // payload, and instants do not move the plant); only the held torques change.
  if (!w.loaded) {
    for (int i = 0; i < sim::kLaneCount; ++i) {
      const Run& r = *runs[static_cast<std::size_t>(i) < runs.size() ? static_cast<std::size_t>(i) : 0];
      plant.SetLane(i, r.plant().k, Input{r.plant().held.ch1, r.plant().held.ch2});
      sim::SetLane(xb[cur], i, r.z());
    }
    w.loaded = true;
  }
  // A lane whose run has ended would go on integrating a fallen robot, whose angles may grow
  // past SinCos's fast range (or become inf) and slow every lane down: it follows the first
  // live lane instead, as its twin (same robot, state and torques, so the same numbers: copied
  // once, then only the torques of each segment).
  std::array<bool, sim::kLaneCount> is_live{};
  for (int i : live) is_live[i] = true;
  const Run& lead = *runs[live[0]];
  for (int i = 0; i < sim::kLaneCount; ++i) {
    if (is_live[i]) continue;
    if (w.twin_of[i] != live[0]) {
      plant.SetLane(i, lead.plant().k, Input{lead.plant().held.ch1, lead.plant().held.ch2});
      sim::SetLane(xb[cur], i, sim::GetLane(xb[cur], live[0]));
      w.twin_of[i] = live[0];
    }
    plant.tau.tau1.set(i, lead.plant().held.ch1);
    plant.tau.tau2.set(i, lead.plant().held.ch2);
  }
  std::array<sim::OdeResult<M>, sim::kLaneCount>& res = w.res;
  std::array<bool, sim::kLaneCount> running{};
  for (int i : live) {
    const Run& r = *runs[i];
    res[i].status = sim::OdeStatus::kCompleted;
    res[i].events.clear();
    res[i].message.clear();
    plant.tau.tau1.set(i, r.plant().held.ch1);
    plant.tau.tau2.set(i, r.plant().held.ch2);
    running[i] = true;
  }
  const auto end = [&](int i, sim::OdeStatus status, std::string message) {
    res[i].status = status;
    res[i].message = std::move(message);
    running[i] = false;
  };
  std::size_t next = 0;
  for (; next < grid.size() && grid[next] <= t0; ++next)
    for (int i : live) runs[i]->Record(t0, runs[i]->z());
  sim::CalcTorquePlantLanes(plant, xb[cur], fb[cur]);
  const sim::LaneScalar bad_x0 = NonFinite(xb[cur]), bad_f0 = NonFinite(fb[cur]);
  // Every running lane has taken the same steps: one set of counters, copied into a lane's
  // result when it stops.
  sim::OdeStats seg;
  seg.rhs_evaluations = 1;
  for (int i : live) {
    if (bad_x0[i] != 0) end(i, sim::OdeStatus::kNonFinite, "non-finite initial state");
    else if (bad_f0[i] != 0) end(i, sim::OdeStatus::kNonFinite, "non-finite f at t0");
    if (!running[i]) res[i].t_final = t0, res[i].x_final = runs[i]->z(), res[i].stats = seg;
  }

  sim::detail::HermiteInterpolant<LaneVec>& step = w.step;
  LaneVec& xs = w.xs;
  sim::detail::HermiteStep<M>& lane = w.lane;
  V x_lane;
  double t = t0;
  long k = 0;
  int n_running = 0;
  for (int i : live) n_running += running[i];
  sim::LaneStepPlan plan;
  plan.t0 = t0, plan.h = h, plan.t1 = t1;
  while (t < t1 && n_running > 0) {
    // The steps that need no look run in the kernel; this loop takes the one that does.
    plan.k = k, plan.t = t;
    plan.watch_t = next < grid.size() ? grid[next] : std::numeric_limits<double>::infinity();
    for (int i = 0; i < sim::kLaneCount; ++i) {
      plan.watch[i] = running[i];
      plan.pitch_bound.set(i, running[i] ? std::max(safe_pitch[i], 0.0) : 0.0);
    }
    const sim::LaneSteps quiet = sim::Rk4StepsTorquePlantLanes(plant, plan, xb, fb, cur);
    seg.rhs_evaluations += 4 * quiet.quiet_steps;
    seg.steps_accepted += quiet.quiet_steps;
    if (quiet.quiet_steps > 0) {
      seg.smallest_step = std::min(seg.smallest_step, quiet.smallest);
      seg.largest_step = std::max(seg.largest_step, quiet.largest);
    }
    k = quiet.k;
    t = quiet.t;
    const double t_new = quiet.t_new;
    const bool land = quiet.landed;
    const LaneVec &x0 = xb[1 - cur], &f0 = fb[1 - cur];
    const LaneVec &x1 = xb[cur], &f1 = fb[cur];
    const sim::LaneScalar& bad = quiet.non_finite;
    std::size_t last = next;  // grid points in (t, t_new]
    while (last < grid.size() && grid[last] <= t_new) ++last;
    seg.rhs_evaluations += 4;
    // Which lanes are near an event (they take SolveOde's sampler below), which are not.
    std::array<bool, sim::kLaneCount> near{};
    bool any_near = false;
    for (int i : live) {
      if (!running[i]) continue;
      if (bad[i] != 0) {  // as SolveOde: the last accepted point, the step not counted
        res[i].t_final = t;
        res[i].x_final = sim::GetLane(x0, i);
        res[i].stats = seg;
        end(i, sim::OdeStatus::kNonFinite, "non-finite state or f in the step" + sim::detail::AtTime(t));
        --n_running;
        continue;
      }
      near[i] = !(std::abs(x1[kGamma][i]) < safe_pitch[i]);
      any_near |= near[i];
    }
    sim::detail::CountStep(seg, t_new - t);
    if (last > next) {
      step.t0 = t, step.t1 = t_new;
      step.x0 = x0, step.f0 = f0, step.x1 = x1, step.f1 = f1;
      for (std::size_t g = next; g < last; ++g) {
        sim::InterpolateLanes(step, grid[g], xs);
        for (int i : live)
          if (running[i] && !near[i]) runs[i]->Record(grid[g], sim::GetLane(xs, i));
      }
    }
    for (int i : live) {
      if (!any_near) break;
      if (!running[i] || !near[i]) continue;
      // Near an event: SolveOde's sampler on this lane alone.
      lane = {t, t_new, sim::GetLane(x0, i), sim::GetLane(f0, i), sim::GetLane(x1, i), sim::GetLane(f1, i)};
      auto observer = [&](double ts, const V& zs) { runs[i]->Record(ts, zs); };
      sim::detail::StepSampler<M, decltype(observer)> sampler(grid.subspan(next, last - next), observer,
                                                             runs[i]->Events(), t, lane.x0);
      double t_stop = t;
      if (sampler.OnStep(t, t_new, lane.x1, lane, res[i], &t_stop, &x_lane)) {
        res[i].t_final = t_stop;
        res[i].x_final = x_lane;
        res[i].stats = seg;
        end(i, sim::OdeStatus::kTerminalEvent, "terminal event '" + res[i].events.back().name + "'" +
                                                   sim::detail::AtTime(t_stop));
        --n_running;
      }
    }
    next = last;
    t = t_new;
    if (land) break;
    ++k;
  }
  for (int i : live) {
    if (running[i]) res[i].t_final = t, res[i].x_final = sim::GetLane(xb[cur], i), res[i].stats = seg;
    runs[i]->EndSegment(res[i]);
  }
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

namespace twip {

bool CanRunInLanes(const Scenario& sc) {
  if (!sc.closed_loop || sc.integrator != IntegratorKind::kRk4) return false;
  const control::ClosedLoopSpec& cl = *sc.closed_loop;
  // A payload there from t = 0 is part of the robot before the lanes are loaded (the first
  // instant puts it on); one that comes later would change a lane's robot in mid-run.
  const bool payload_from_start = !cl.disturbance.payload || SameInstant(0, cl.disturbance.payload->t);
  return cl.controller.output == InputQuantity::kTorque && !cl.disturbance.push && payload_from_start &&
         cl.disturbance.slope == 0;
}

bool SameTimeLine(const Scenario& a, const Scenario& b) {
  if (!a.closed_loop || !b.closed_loop) return false;
  const control::ClosedLoopSpec& ca = *a.closed_loop;
  const control::ClosedLoopSpec& cb = *b.closed_loop;
  const auto imu_period = [](const control::ClosedLoopSpec& c) { return c.sensors.enabled ? 1 / c.sensors.imu.rate : kInf; };
  const auto enc_period = [](const control::ClosedLoopSpec& c) {
    return c.sensors.enabled ? 1 / c.sensors.encoders.rate : kInf;
  };
  return a.variant == b.variant && a.integrator == b.integrator && a.step == b.step && a.duration == b.duration &&
         a.output_step == b.output_step && a.pitch_limit == b.pitch_limit && a.floor_contact == b.floor_contact &&
         ca.controller.rate == cb.controller.rate && ca.controller.delay == cb.controller.delay &&
         imu_period(ca) == imu_period(cb) && enc_period(ca) == enc_period(cb);
}

std::vector<SimulationResult> SimulateClosedLoopLanes(std::span<const Scenario* const> scenarios) {
  using Run = LoopRun<kStateSize>;
  if (scenarios.empty()) return {};
  if (scenarios.size() > static_cast<std::size_t>(sim::kLaneCount))
    throw std::invalid_argument("SimulateClosedLoopLanes: more scenarios than lanes");
  for (const Scenario* sc : scenarios) {
    if (!CanRunInLanes(*sc)) throw std::invalid_argument("SimulateClosedLoopLanes: '" + sc->name + "' cannot run in lanes");
    if (!SameTimeLine(*sc, *scenarios[0]))
      throw std::invalid_argument("SimulateClosedLoopLanes: '" + sc->name + "' has another time line");
  }
  const sim::ScopedFlushDenormals flush_denormals;
  std::vector<std::unique_ptr<Run>> runs;
  std::vector<double> safe;
  for (const Scenario* sc : scenarios) {
    runs.push_back(std::make_unique<Run>(*sc, nullptr));
    safe.push_back(SafePitch(*sc, runs.back()->Events()));
  }
  std::vector<int> live;
  LaneWorkspace workspace;
  while (true) {
    live.clear();
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (!runs[i]->Done()) live.push_back(static_cast<int>(i));
    if (live.empty()) break;
    const Run& lead = *runs[live[0]];
    const double t0 = lead.t(), t1 = lead.NextInstant();
    std::span<const double> grid;
    for (int i : live) {
      // Same time line: the same instants and grid, to the bit (a mismatch is a bug here).
      if (runs[i]->t() != t0 || runs[i]->NextInstant() != t1)
        throw std::logic_error("SimulateClosedLoopLanes: the lanes' instants diverged");
      grid = runs[i]->SegmentGrid(t1);
    }
    LaneSegment(runs, live, safe, t0, t1, grid, workspace);
  }
  std::vector<SimulationResult> out;
  for (auto& r : runs) out.push_back(r->Finish());
  return out;
}

std::vector<std::optional<SimulationResult>> SimulateGroupInLanes(std::span<const Scenario* const> scenarios) {
  std::vector<std::optional<SimulationResult>> out(scenarios.size());
  std::vector<std::size_t> lanes;
  for (std::size_t k = 0; k < scenarios.size() && lanes.size() < static_cast<std::size_t>(sim::kLaneCount); ++k) {
    const Scenario* sc = scenarios[k];
    if (sc && CanRunInLanes(*sc) && (lanes.empty() || SameTimeLine(*sc, *scenarios[lanes[0]]))) lanes.push_back(k);
  }
  if (lanes.size() < 2) return out;
  std::vector<const Scenario*> batch;
  for (std::size_t k : lanes) batch.push_back(scenarios[k]);
  try {
    std::vector<SimulationResult> res = SimulateClosedLoopLanes(batch);
    for (std::size_t j = 0; j < lanes.size(); ++j) out[lanes[j]] = std::move(res[j]);
  } catch (const std::exception&) {
    for (auto& r : out) r.reset();
  }
  return out;
}

}  // namespace twip
