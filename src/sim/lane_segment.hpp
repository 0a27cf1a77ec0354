// One segment of up to 8 closed-loop runs with their plants in SIMD lanes: what the lane drivers
// share (SimulateClosedLoopLanes in closed_loop_lanes.cpp, TickStepper's StepTogether in
// tick_stepper.cpp). Internal to src/sim.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "loop_run.hpp"
#include "twip/numerics/ode/events.hpp"
#include "twip/numerics/ode/rk4.hpp"
#include "twip/sim/batch.hpp"

namespace twip::sim::detail {

// The plants the lanes have kernels for.
enum class LanePlant { kTorque, kVoltage, kVoltageWithCurrents };

inline std::optional<LanePlant> LanePlantOf(const RunSpec& spec) {
  if (!spec.loop) return std::nullopt;
  if (spec.loop->controller.output == InputQuantity::kTorque) return LanePlant::kTorque;
  if (!spec.plant.motor) return std::nullopt;
  return spec.plant.motor->L > 0 ? LanePlant::kVoltageWithCurrents : LanePlant::kVoltage;
}

// |pitch| below which no terminal event of the run can fire, with a margin for the rounding of
// the events' own functions: the pitch limit, and a quarter turn if the chassis can touch the
// floor (its clearance r_w + extent cos(gamma) is positive for |gamma| < pi/2).
template <int M>
double SafePitch(const EventSpec& ev, const Params& p,
                 std::span<const numerics::OdeEvent<M>> events) {
  for (const auto& e : events)  // a new terminal event needs its bound here
    if (e.name != "pitch_limit" && e.name != "floor_contact")
      throw std::logic_error("SafePitch: no pitch bound for the event '" + e.name + "'");
  double safe = kInf;
  if (ev.pitch_limit) safe = std::min(safe, *ev.pitch_limit);
  if (ev.floor_contact && p.chassis_extent > p.r_w) safe = std::min(safe, std::numbers::pi / 2);
  return safe * (1 - 1e-9) - 1e-9;
}

// A run's plant into lane i of the lanes' plant: its robot (and motors) and held input; and the
// held input alone (the robot stays in its lane until its run changes it: a payload).
inline void LoadLane(sim::TorquePlantLanes& lanes, int i, const LoopPlant<kStateSize>& p) {
  lanes.SetLane(i, p.k, Input{p.held.ch1, p.held.ch2});
}
inline void HoldLane(sim::TorquePlantLanes& lanes, int i, const LoopPlant<kStateSize>& p) {
  lanes.SetInput(i, Input{p.held.ch1, p.held.ch2});
}
template <int N>
void LoadLane(sim::DrivenPlantLanes<N>& lanes, int i, const LoopPlant<N>& p) {
  lanes.SetLane(i, p.k, p.mc, p.AppliedVoltages());
}
template <int N>
void HoldLane(sim::DrivenPlantLanes<N>& lanes, int i, const LoopPlant<N>& p) {
  lanes.SetInput(i, p.AppliedVoltages());
}

// LaneSegment's arrays, kept from segment to segment (zeroing them for every segment would cost
// more than the segment's bookkeeping).
template <class P8>
struct LaneWorkspace {
  using Run = LoopRun<P8::kN>;
  static constexpr int M = Run::M;
  static_assert(M == P8::kSize);
  using LaneVec = typename P8::Vec;
  P8 plant;
  std::array<LaneVec, 2> xb, fb;               // the step's start and end, swapped by index
  numerics::HermiteInterpolant<LaneVec> step;  // all lanes
  LaneVec xs;                                  // interpolated at a grid point
  std::array<numerics::OdeResult<M>, sim::kLaneCount> res;  // each lane's segment
  numerics::HermiteStep<M> lane;                            // one lane, for its events
  int cur = 0;                                              // xb[cur], fb[cur]: the current point
  bool loaded = false;                                      // the lanes hold the runs' robots
  std::array<int, sim::kLaneCount> twin_of;                 // an idle lane: the live lane it copies
  std::array<long, sim::kLaneCount> revision{};   // the LoopPlant::revision of each lane's robot
  std::array<bool, sim::kLaneCount> loads_set{};  // a lane whose loads are not all zero
  LaneWorkspace() { twin_of.fill(-1); }
};

// Integrates the plants of the runs that are not done from their common t() to t_next, as
// SolveOde's RK4 would for each on its own, and hands each its segment's outcome.
//
// Per step: the kernel of sim/batch.hpp for all lanes; a lane whose |pitch| leaves SafePitch
// goes through SolveOde's own event and sampling code (numerics::StepSampler) for that step, the
// others are sampled on the output grid by the same Hermite interpolant, evaluated for all lanes.
// Where the steps end, how they are counted and what a non-finite one reports are the rules of
// numerics/ode/rk4.hpp, which SolveOde's RK4 follows too.
template <class P8>
void LaneSegment(std::span<LoopRun<P8::kN>* const> runs, std::span<const int> live,
                 std::span<const double> safe_pitch, double t0, double t1,
                 std::span<const double> grid, LaneWorkspace<P8>& w) {
  using Run = LoopRun<P8::kN>;
  constexpr int M = Run::M;
  using V = typename Run::V;
  using LaneVec = typename P8::Vec;
  const double h = runs[live[0]]->options().step;

  P8& plant = w.plant;
  plant.variant = runs[live[0]]->plant().variant;
  std::array<LaneVec, 2>& xb = w.xb;
  std::array<LaneVec, 2>& fb = w.fb;
  int& cur = w.cur;
  // The robots and their states stay in the lanes from segment to segment; a robot is loaded
  // again when its run changed it (a payload put on), and every segment brings the held inputs
  // and the loads (a push, a slope) of its instant.
  if (!w.loaded) {
    for (int i = 0; i < sim::kLaneCount; ++i) {
      const std::size_t run = static_cast<std::size_t>(i) < runs.size() ? i : 0;
      const Run& r = *runs[run];
      LoadLane(plant, i, r.plant());
      w.revision[i] = r.plant().revision;
      sim::SetLane(xb[cur], i, r.z());
    }
    w.loaded = true;
  }
  plant.loads.any = false;
  const auto hold = [&](int i, const typename Run::Plant& from) {
    HoldLane(plant, i, from);
    const bool loads = from.HasLoads();
    if (loads || w.loads_set[i]) plant.loads.Set(i, from.LoadValues());  // zero when it has none
    w.loads_set[i] = loads;
    plant.loads.any |= loads;
  };
  // A lane whose run has ended would go on integrating a fallen robot, whose angles may grow
  // past SinCos's fast range (or become inf) and slow every lane down: it follows the first
  // live lane instead, as its twin (same robot, state, inputs and loads, so the same numbers:
  // copied once, then the inputs and loads of each segment).
  std::array<bool, sim::kLaneCount> is_live{};
  for (int i : live) is_live[i] = true;
  const Run& lead = *runs[live[0]];
  for (int i = 0; i < sim::kLaneCount; ++i) {
    if (is_live[i]) continue;
    if (w.twin_of[i] != live[0] || w.revision[i] != lead.plant().revision) {
      LoadLane(plant, i, lead.plant());
      w.revision[i] = lead.plant().revision;
      sim::SetLane(xb[cur], i, sim::GetLane(xb[cur], live[0]));
      w.twin_of[i] = live[0];
    }
    hold(i, lead.plant());
  }
  std::array<numerics::OdeResult<M>, sim::kLaneCount>& res = w.res;
  std::array<bool, sim::kLaneCount> running{};
  for (int i : live) {
    const Run& r = *runs[i];
    res[i].status = numerics::OdeStatus::kCompleted;
    res[i].events.clear();
    res[i].message.clear();
    if (w.revision[i] != r.plant().revision) {
      LoadLane(plant, i, r.plant());
      w.revision[i] = r.plant().revision;
    }
    hold(i, r.plant());
    running[i] = true;
  }
  int n_running = static_cast<int>(live.size());
  // Every running lane has taken the same steps: one set of counters, copied into a lane's
  // result when it stops.
  numerics::OdeStats seg;
  // Lanes whose landing-step slope was evaluated: one more evaluation than the shared counters.
  std::array<bool, sim::kLaneCount> slope_counted{};
  const auto stats_of = [&](int i) {
    numerics::OdeStats s = seg;
    if (slope_counted[i]) numerics::CountRk4Slope(s);
    return s;
  };
  const auto stop = [&](int i, const numerics::OdeStats& stats) {  // res[i] has been ended
    res[i].stats = stats;
    running[i] = false;
    --n_running;
  };
  std::size_t next = 0;
  for (; next < grid.size() && grid[next] <= t0; ++next)
    for (int i : live) runs[i]->Record(t0, runs[i]->z());
  // The start, checked as SolveOde does: the state, then f at t0.
  sim::CalcPlantLanes(plant, xb[cur], fb[cur]);
  const sim::LaneScalar bad_x0 = sim::NonFinite(xb[cur]), bad_f0 = sim::NonFinite(fb[cur]);
  for (int i : live) {
    if (bad_x0[i] == 0) continue;
    numerics::EndAtNonFiniteStart(res[i], t0, runs[i]->z(), numerics::NonFiniteStart::kState);
    stop(i, seg);
  }
  numerics::CountRk4Slope(seg);
  for (int i : live) {
    if (!running[i] || bad_f0[i] == 0) continue;
    numerics::EndAtNonFiniteStart(res[i], t0, runs[i]->z(), numerics::NonFiniteStart::kSlope);
    stop(i, seg);
  }

  numerics::HermiteInterpolant<LaneVec>& step = w.step;
  LaneVec& xs = w.xs;
  numerics::HermiteStep<M>& lane = w.lane;
  double t = t0;
  long k = 0;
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
    const sim::LaneSteps quiet = sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur);
    numerics::CountRk4Steps(seg, quiet.quiet_steps, quiet.smallest, quiet.largest);
    k = quiet.k;
    t = quiet.t;
    const double t_new = quiet.t_new;
    const bool land = quiet.landed;
    const LaneVec &x0 = xb[1 - cur], &f0 = fb[1 - cur];
    const LaneVec& x1 = xb[cur];
    LaneVec& f1 = fb[cur];  // the landing step leaves it out, as SolveOde's last step
    const sim::LaneScalar& bad = quiet.non_finite;
    std::size_t last = next;  // grid points in (t, t_new]
    while (last < grid.size() && grid[last] <= t_new) ++last;
    numerics::CountRk4Stages(seg, !land);
    // A lane that ends in this step and did not fail in it: its counters, with the step.
    const auto accepted_stats_of = [&](int i) {
      numerics::OdeStats s = stats_of(i);
      numerics::CountAcceptedStep(s, t_new - t);
      return s;
    };
    // The landing step's end slope (the old torques'), for the lanes whose dense output needs it
    // inside the step: evaluated once for all lanes, counted and checked for those lanes only.
    bool have_f1 = !land;
    sim::LaneScalar bad_f1 = 0.0;
    const auto slope_for = [&](int i) {  // false: not finite, the lane has ended
      if (!have_f1) {
        sim::CalcPlantLanes(plant, x1, f1);
        bad_f1 = sim::NonFinite(f1);
        have_f1 = true;
      }
      if (slope_counted[i]) return true;
      slope_counted[i] = true;
      if (bad_f1[i] == 0) return true;
      numerics::EndAtNonFiniteStep(res[i], t, sim::GetLane(x0, i));
      stop(i, stats_of(i));
      return false;
    };
    // Which lanes are near an event (they take SolveOde's sampler below), which are not.
    std::array<bool, sim::kLaneCount> near{};
    bool any_near = false;
    for (int i : live) {
      if (!running[i]) continue;
      if (bad[i] != 0) {
        numerics::EndAtNonFiniteStep(res[i], t, sim::GetLane(x0, i));
        stop(i, stats_of(i));
        continue;
      }
      near[i] = !(std::abs(x1[kGamma][i]) < safe_pitch[i]);
      any_near |= near[i];
    }
    // An output time inside the landing step: every lane's dense output needs the slope.
    if (land && last > next)
      for (int i : live)
        if (running[i]) slope_for(i);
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
      lane.t0 = t, lane.t1 = t_new;
      lane.x0 = sim::GetLane(x0, i), lane.f0 = sim::GetLane(f0, i);
      lane.x1 = sim::GetLane(x1, i);
      auto observer = [&](double ts, const V& zs) { runs[i]->Record(ts, zs); };
      numerics::StepSampler<M, decltype(observer)> sampler(grid.subspan(next, last - next),
                                                           observer, runs[i]->Events(), t, lane.x0);
      if (land && sampler.NeedsInterior(t_new, lane.x1) && !slope_for(i)) continue;
      if (have_f1) lane.f1 = sim::GetLane(f1, i);  // else unused: no interior point in the step
      if (sampler.OnStep(t, t_new, lane.x1, lane, res[i])) stop(i, accepted_stats_of(i));
    }
    numerics::CountAcceptedStep(seg, t_new - t);
    next = last;
    t = t_new;
    if (land) break;
    ++k;
  }
  // Two passes: EndSegment reading a result just written (two 8-byte stores read back as one
  // 16-byte load) would stall on store forwarding.
  for (int i : live) {
    if (!running[i]) continue;
    res[i].t_final = t;
    res[i].x_final = sim::GetLane(xb[cur], i);
    res[i].stats = stats_of(i);
  }
  for (int i : live) runs[i]->EndSegment(res[i]);
}

// LaneSegment after LaneSegment of the runs that are not done and for which active(i) holds,
// until there are none: all of them in lockstep, at the same instants to the bit (a mismatch is
// a bug of the caller, who puts runs of the same time line and time together).
template <class P8, class Active>
void LaneSegments(std::span<LoopRun<P8::kN>* const> runs, std::span<const double> safe_pitch,
                  LaneWorkspace<P8>& w, Active active) {
  std::vector<int> live;
  while (true) {
    live.clear();
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (!runs[i]->Done() && active(static_cast<int>(i))) live.push_back(static_cast<int>(i));
    if (live.empty()) break;
    const double t0 = runs[live[0]]->t(), t1 = runs[live[0]]->NextInstant();
    std::span<const double> grid;
    for (int i : live) {
      if (runs[i]->t() != t0 || runs[i]->NextInstant() != t1)
        throw std::logic_error("lanes: the runs' instants diverged");
      grid = runs[i]->SegmentGrid(t1);
    }
    LaneSegment<P8>(runs, live, safe_pitch, t0, t1, grid, w);
  }
}

}  // namespace twip::sim::detail
