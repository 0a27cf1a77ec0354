// One closed-loop run as an object (LoopRun): everything of the closed loop but the integration of
// the plant between two instants. Internal to src/sim: closed_loop.cpp drives one run with
// SolveOde (SimulateClosedLoop), closed_loop_lanes.cpp drives up to 8 in SIMD lanes
// (SimulateClosedLoopLanes); both are this one implementation of the loop.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "run_common.hpp"
#include "twip/estimation/estimation.hpp"
#include "twip/sim/closed_loop.hpp"
#include "twip/sim/driven_plant.hpp"
#include "twip/sim/plant_loads.hpp"
#include "twip/sim/torque_plant.hpp"

namespace twip::sim::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Instants that coincide up to rounding (k/rate computed for different rates) are one instant.
// "Never" (infinity) coincides with no instant: without the isfinite test inf <= 1e-12 * inf
// made every instant "the payload's time" (and the push's), re-applying an absent payload.
inline bool SameInstant(double a, double b) {
  return std::isfinite(b) && std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b));
}

// A periodic schedule k * period, k = 0, 1, ... (no accumulated rounding).
class Periodic {
 public:
  Periodic() = default;
  explicit Periodic(double period) : period_(period), next_(std::isfinite(period) ? 0.0 : kInf) {}
  double Next() const { return next_; }
  // A schedule that never fires (no sensor) is the common case: one comparison, not SameInstant.
  bool Due(double t) const { return next_ <= t || (next_ != kInf && SameInstant(next_, t)); }
  void Advance() {
    ++k_;
    if (std::isfinite(period_)) next_ = static_cast<double>(k_) * period_;
  }

 private:
  double period_ = kInf;
  long k_ = 0;
  double next_ = kInf;  // k_ * period_, kept (it is read several times per instant)
};

inline InputValues Clamp(const InputValues& v, double limit) {
  return {std::clamp(v.ch1, -limit, limit), std::clamp(v.ch2, -limit, limit)};
}

// The plant between two instants: the mechanics (N = 9) or the driven plant (N = 9 or 11) under
// the held command and the current loads, plus one extra state: the actuator energy drawn.
template <int N>
struct LoopPlant {
  static constexpr int M = N + 1;
  Variant variant;
  const drive::MotorParams* motor = nullptr;  // voltage-driven plant, else torques
  drive::MotorConstants mc;                   // *motor's constants (SetMotor keeps them)
  Params p;                                   // current plant parameters (payload, slope)
  ModelConstants k{p};   // p's constant mass-matrix terms (SetParams keeps them)
  double g_full = 9.81;  // gravity before the slope split [m/s^2]
  InputValues held;      // command on the plant [N m or V]
  bool push_active = false;
  PushSpec push;
  double push_height = 0;  // push.height or the robot's h [m]
  double slope = 0, slope_direction = 0;

  long revision = 0;  // counts SetParams (the lanes reload a changed robot)

  void SetParams(const Params& q) {
    p = q;
    k = ModelConstants(q);
    ++revision;
  }
  void SetMotor(const drive::MotorParams* m) {
    motor = m;
    if (m) mc = drive::MotorConstants(*m);
  }
  // The held voltages within the supply limit [V].
  drive::VoltageInput AppliedVoltages() const {
    return drive::ApplyVoltageLimit(*motor, drive::VoltageInput{held.ch1, held.ch2});
  }

  // Whether a push or a slope acts now.
  bool HasLoads() const { return push_active || slope != 0; }
  // The loads now: the push's force (zero when it is not acting) and the slope's pull.
  PlantLoads LoadValues() const {
    PlantLoads l;
    if (push_active) l.push = {push.force_x, push.force_y, 0, push_height};
    if (slope != 0) {
      l.slope_accel = g_full * std::sin(slope);
      l.slope_direction = slope_direction;
      l.m_ch = p.m_ch;
      l.h = p.h;
      l.m_wheels = 2 * p.m_w;
    }
    return l;
  }
  // Loads at state x as forces (for the contact forces of a sample): the push (if active) and
  // the along-floor gravity of a slope.
  int Loads(const State& x, std::array<AppliedForce, 3>& out) const {
    int n = 0;
    if (push_active) out[n++] = {push.force_x, push.force_y, 0, push_height};
    if (slope != 0) {
      const auto s = CalcSlopeLoads(LoadValues(), x);
      out[n++] = s[0];
      out[n++] = s[1];
    }
    return n;
  }
  GeneralizedForces Generalized(const State& x) const {
    return HasLoads() ? CalcLoadForces(LoadValues(), x) : GeneralizedForces{};
  }

  void Rhs(double, const numerics::Vec<M>& z, numerics::Vec<M>& dz) const {
    const State q = z.template head<kStateSize>();
    const GeneralizedForces qe = Generalized(q);
    if constexpr (N == kStateSize) {
      if (!motor)
        return CalcTorquePlantTimeDerivatives(k, variant, Input{held.ch1, held.ch2}, qe, z, dz);
    }
    CalcDrivenPlantTimeDerivatives<double, double, N>(k, mc, variant, AppliedVoltages(), qe, z, dz);
  }

  // True accelerations at z under the held command (what an accelerometer feels).
  AccelerationsT<double> Accelerations(const numerics::Vec<M>& z) const {
    numerics::Vec<M> dz;
    Rhs(0, z, dz);
    return {dz[kU], dz[kThetaDot], dz[kGammaDot]};
  }

  Sample At(double t, const numerics::Vec<M>& z) const {
    const State q = z.template head<kStateSize>();
    std::array<AppliedForce, 3> loads;
    const int n = Loads(q, loads);
    const std::span<const AppliedForce> l(loads.data(), static_cast<std::size_t>(n));
    if (!motor) return MakeSample(p, variant, t, q, Input{held.ch1, held.ch2}, l);
    return MakeDrivenSample<N>(p, *motor, variant, t, z.template head<N>(),
                               drive::VoltageInput{held.ch1, held.ch2}, l);
  }
};

// Which channels a run tracks (pitch, speed or position, yaw rate or heading, path), with their
// error statistics over the samples.
std::vector<TrackingMetric> TrackingMetrics(const ClosedLoopSpec& cl, const std::vector<Sample>& s);

// One closed-loop run: everything but the integration of the plant between two instants, so that
// the same code serves a run integrated on its own (SolveOde per segment, RunLoop below) and
// runs integrated together in SIMD lanes (sim/batch.cpp). Use:
//   LoopRun r(spec, motor, controller, estimator);
//   while (!r.Done()) { t_next = r.NextInstant(); grid = r.SegmentGrid(t_next);
//                       ode = <integrate r.plant() from r.t(), r.z() to t_next, sampling grid
//                              into r.Record and checking r.Events()>; r.EndSegment(ode); }
//   SimulationResult res = r.Finish();
template <int N>
class LoopRun {
 public:
  using Plant = LoopPlant<N>;
  static constexpr int M = Plant::M;
  using V = numerics::Vec<M>;

  /// `controller` (and `estimator`, when given) must outlive the run.
  LoopRun(const RunSpec& spec, const drive::MotorParams* motor, control::Controller& controller,
          estimation::Estimator* estimator)
      : spec_(spec),
        cl_(*spec.loop),
        cs_(cl_.controller),
        dist_(cl_.disturbance),
        wall_start_(std::chrono::steady_clock::now()),
        controller_(&controller),
        reference_(cl_.reference, spec.plant.robot, spec.initial),
        estimation_(cl_.sensors, cl_.estimator, spec.plant.robot, spec.initial, estimator) {
    const Params& robot = spec.plant.robot;
    plant_.variant = spec.plant.variant;
    plant_.SetMotor(motor);
    plant_.SetParams(ParamsOnSlope(robot, dist_.slope));
    plant_.g_full = robot.g;
    plant_.slope = dist_.slope;
    plant_.slope_direction = dist_.slope_direction;
    if (dist_.push)
      plant_.push = *dist_.push, plant_.push_height = dist_.push->height.value_or(robot.h);
    limit_ = cs_.output == InputQuantity::kVoltage ? motor->V_max : cs_.torque_limit;
    tick_ = Periodic(1.0 / cs_.rate);
    imu_ = Periodic(estimation_.ImuPeriod());
    enc_ = Periodic(estimation_.EncoderPeriod());
    if (dist_.push) push_start_ = dist_.push->t, push_end_ = dist_.push->t + dist_.push->duration;
    if (dist_.payload) payload_time_ = dist_.payload->t;

    opt_ = ToOdeOptions(spec.solver);
    events_ = TerminalEvents<M>(spec.events, plant_.p);

    summary_.controller = std::string(control::ControllerKindName(cs_.kind));
    summary_.design_poles = controller_->DesignPoles();
    summary_.gain = controller_->Gain();
    grid_ = OutputGrid(spec.solver.duration, spec.solver.output_step);
    res_.samples.reserve(grid_.size());
    z_.template head<kStateSize>() = spec.initial;
    Instant(0);
    if (gi_ < grid_.size() && SameInstant(grid_[gi_], 0)) Record(0, z_), ++gi_;
    done_ = !(0 < spec.solver.duration && !SameInstant(0, spec.solver.duration));
  }
  LoopRun(const LoopRun&) = delete;
  LoopRun& operator=(const LoopRun&) = delete;

  const Plant& plant() const { return plant_; }
  const numerics::OdeOptions& options() const { return opt_; }
  std::span<const numerics::OdeEvent<M>> Events() const { return events_; }
  double t() const { return t_; }
  const V& z() const { return z_; }
  bool Done() const { return done_; }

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
  void EndSegment(const numerics::OdeResult<M>& ode) {
    stats_.steps_accepted += ode.stats.steps_accepted;
    stats_.steps_rejected += ode.stats.steps_rejected;
    stats_.rhs_evaluations += ode.stats.rhs_evaluations;
    stats_.smallest_step = std::min(stats_.smallest_step, ode.stats.smallest_step);
    stats_.largest_step = std::max(stats_.largest_step, ode.stats.largest_step);
    if (held_saturated_) summary_.saturation_time += ode.t_final - t_;
    z_ = ode.x_final;
    t_ = ode.t_final;
    if (ode.status != numerics::OdeStatus::kCompleted) {
      status_ = ode.status;
      message_ = ode.message;
      for (const auto& e : ode.events)
        res_.events.push_back(DescribeEvent(spec_.events, e.name, e.t));
      if (res_.samples.empty() || res_.samples.back().t < t_) Record(t_, z_);
      done_ = true;
      return;
    }
    Instant(t_);
    if (gi_ < grid_.size() && SameInstant(grid_[gi_], t_)) Record(t_, z_), ++gi_;
    done_ = !(t_ < spec_.solver.duration && !SameInstant(t_, spec_.solver.duration));
  }

  /// Replaces the command of the tick at t() (a command decided after the instant, by a caller
  /// that steps the loop tick by tick): limits, delay and the loop's view as for the controller's
  /// own. Only right after a tick, before the next segment.
  void SetTickCommand(const InputValues& command) {
    const InputValues applied = Clamp(command, limit_);
    controller_->Applied(command, applied);
    loop_.command = command;
    loop_.applied = applied;
    const bool saturated = applied.ch1 != command.ch1 || applied.ch2 != command.ch2;
    if (cs_.delay > 0) {
      pending_.back().value = applied;  // the tick's own entry: the last one pushed
      pending_.back().saturated = saturated;
    } else {
      plant_.held = applied;
      held_saturated_ = saturated;
    }
  }
  /// The time of the last controller tick [s] (-inf before the first).
  double LastTick() const { return last_tick_; }

  /// The result with its figures of merit.
  SimulationResult Finish() {
    res_.status = status_;
    res_.message = message_;
    res_.stats = stats_;
    CheckSamples(spec_.checks, res_);
    for (const SimulationEvent& e : res_.events) {
      summary_.fell = true;
      summary_.fall_time = e.t;
    }
    for (const Sample& s : res_.samples) {
      summary_.peak_pitch = std::max(summary_.peak_pitch, std::abs(s.x.gamma()));
      summary_.peak_torque =
          std::max({summary_.peak_torque, std::abs(s.input.tau1), std::abs(s.input.tau2)});
      if (s.motor) {
        summary_.peak_voltage = std::max(summary_.peak_voltage, drive::PeakVoltage(*s.motor));
        summary_.peak_current = std::max(summary_.peak_current, drive::PeakCurrent(*s.motor));
      }
    }
    summary_.energy_drawn = z_[N];
    summary_.tracking = TrackingMetrics(cl_, res_.samples);
    res_.closed_loop = std::move(summary_);
    CheckFinite(res_);
    res_.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    return std::move(res_);
  }

 private:
  struct Pending {
    double t;           // when it takes effect [s]
    InputValues value;  // after limits
    bool saturated;     // the limits changed it
  };

  // Everything that happens at instant t, in the documented order.
  void Instant(double now) {
    if (SameInstant(now, payload_time_) || (payload_time_ < now)) {
      const Params& robot = spec_.plant.robot;
      plant_.SetParams(ParamsOnSlope(
          WithPayload(robot, dist_.payload->mass, dist_.payload->height.value_or(robot.h)),
          dist_.slope));
      payload_time_ = kInf;
    }
    if (SameInstant(now, push_start_) || push_start_ < now)
      plant_.push_active = true, push_start_ = kInf;
    if (SameInstant(now, push_end_) || push_end_ < now)
      plant_.push_active = false, push_end_ = kInf;
    while (!pending_.empty() &&
           (SameInstant(pending_.front().t, now) || pending_.front().t < now)) {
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
      const control::ReferenceValues ref = reference_.At(now, x_hat);
      const InputValues command = controller_->Compute(now, x_hat, ref);
      const InputValues applied = Clamp(command, limit_);
      controller_->Applied(command, applied);
      // Into the loop's view after the calls: copying a result the callee has just stored (as
      // 8-byte stores, read back 16 bytes at a time) stalls on store forwarding
      // (docs/performance.md).
      loop_.estimate = x_hat;
      loop_.ref = ref;
      loop_.command = command;
      loop_.applied = applied;
      const bool saturated = applied.ch1 != command.ch1 || applied.ch2 != command.ch2;
      if (cs_.delay > 0) {
        pending_.push_back({now + cs_.delay, applied, saturated});
      } else {
        plant_.held = applied;
        held_saturated_ = saturated;
      }
      last_tick_ = now;
      ++summary_.ticks;
      tick_.Advance();
    }
    const estimation::Measurements m = estimation_.Last();
    loop_.gyro_pitch_rate = m.gyro_y;
    loop_.accel_pitch = m.accel_pitch;
    loop_.encoder1 = m.encoder1;
    loop_.encoder2 = m.encoder2;
    next_instant_ = std::min({tick_.Next(), imu_.Next(), enc_.Next(), push_start_, push_end_,
                              payload_time_, spec_.solver.duration});
    if (!pending_.empty()) next_instant_ = std::min(next_instant_, pending_.front().t);
    if (!(next_instant_ > now))
      next_instant_ = std::nextafter(now, kInf);  // guard; instants are processed at t
  }

  const RunSpec& spec_;
  const ClosedLoopSpec& cl_;
  const control::ControllerSpec& cs_;
  const DisturbanceSpec& dist_;
  std::chrono::steady_clock::time_point wall_start_;
  Plant plant_;
  control::Controller* controller_;
  control::Reference reference_;
  estimation::Estimation estimation_;
  double limit_ = kInf;
  Periodic tick_, imu_, enc_;    // schedules
  std::deque<Pending> pending_;  // delayed commands
  double push_start_ = kInf, push_end_ = kInf, payload_time_ = kInf;
  double next_instant_ = kInf;  // NextInstant(), set by each Instant
  double last_tick_ = -kInf;    // LastTick()
  numerics::OdeOptions opt_;
  std::vector<numerics::OdeEvent<M>> events_;
  SimulationResult res_;
  ClosedLoopSummary summary_;
  LoopSample loop_;  // the controller's view, held between instants
  bool held_saturated_ = false;
  std::vector<double> grid_, seg_grid_;
  std::size_t gi_ = 0;
  V z_ = V::Zero();
  double t_ = 0;
  numerics::OdeStats stats_;
  numerics::OdeStatus status_ = numerics::OdeStatus::kCompleted;
  std::string message_;
  bool done_ = false;  // Done(): stopped, or t() at the end (set where t() changes)
};

// One segment of a run integrated on its own: SolveOde from t() to the next instant, sampling
// the output grid and watching the events (SimulateClosedLoop, and the tick stepper).
template <int N>
void IntegrateSegment(LoopRun<N>& run) {
  using V = typename LoopRun<N>::V;
  constexpr int M = LoopRun<N>::M;
  const double t_next = run.NextInstant();
  const std::vector<double>& seg_grid = run.SegmentGrid(t_next);
  auto rhs = [&run](double tt, const V& x, V& dx) { run.plant().Rhs(tt, x, dx); };
  auto observer = [&run](double ts, const V& zs) { run.Record(ts, zs); };
  run.EndSegment(numerics::SolveOde<M>(rhs, run.t(), t_next, run.z(), run.options(), seg_grid,
                                       observer, run.Events()));
}

}  // namespace twip::sim::detail
