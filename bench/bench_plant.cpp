// Google Benchmark suite of the plant and its integrators (not part of the test run):
//   cmake --build build --target twip_bench && build/bench/twip_bench
// Numbers and how to read them: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cfloat>
#include <filesystem>

#include "cli/keep_freed_memory.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/transfer_function.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/closed_loop.hpp"
#include "twip/sim/simulate.hpp"

namespace twip {
namespace {

using V9 = numerics::Vec<kStateSize>;

const Params& Table5() { return FindPreset("ghaffari2015")->params; }

// The right-hand side as an integrator sees it: the full 3-D model, ideal torques, constants
// precomputed once (ModelConstants).
struct Rhs {
  ModelConstants k;
  Input in{0.1, -0.1};
  void operator()(double, const V9& x, V9& dx) const {
    dx = CalcTimeDerivatives(k, Variant::kModified, State(x), in);
  }
};

// The same through the Params overload (ModelConstants built in every call).
struct RhsParams {
  const Params* p;
  void operator()(double, const V9& x, V9& dx) const {
    dx = CalcTimeDerivatives(*p, Variant::kModified, State(x), Input{0.1, -0.1});
  }
};

// One evaluation of the right-hand side (throughput: successive calls are independent).
void BM_TimeDerivatives(benchmark::State& st) {
  const ModelConstants k(Table5());
  State x = Table6InitialState();
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    State xd = CalcTimeDerivatives(k, Variant::kModified, x, Input{0.1, -0.1});
    benchmark::DoNotOptimize(xd);
  }
}
BENCHMARK(BM_TimeDerivatives);

void BM_TimeDerivativesFromParams(benchmark::State& st) {
  const Params& p = Table5();
  State x = Table6InitialState();
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    State xd = CalcTimeDerivatives(p, Variant::kModified, x, Input{0.1, -0.1});
    benchmark::DoNotOptimize(xd);
  }
}
BENCHMARK(BM_TimeDerivativesFromParams);

// One classical RK4 step of the full 3-D model with ideal torques (4 evaluations); each step
// starts from the previous one's result, so this is the latency of a step.
template <class F>
void Rk4StepLoop(benchmark::State& st, const F& f) {
  const numerics::ScopedFlushDenormals ftz;
  V9 x = Table6InitialState();
  double t = 0;
  for (auto _ : st) {
    numerics::Rk4Step<kStateSize>(f, t, x, 1e-3, x);
    t += 1e-3;
    benchmark::DoNotOptimize(x);
  }
}
void BM_Rk4Step(benchmark::State& st) { Rk4StepLoop(st, Rhs{ModelConstants(Table5())}); }
BENCHMARK(BM_Rk4Step);

// The same near upright (pitch 0.1 rad, heading 0.2 rad), where SinCos needs no reduction, as in
// a balancing robot's run; restarted every 128 steps (0.128 s: the pitch stays below 0.17 rad,
// the heading below 0.24 rad).
void BM_Rk4StepUpright(benchmark::State& st) {
  const numerics::ScopedFlushDenormals ftz;
  const Rhs f{ModelConstants(Table5())};
  State x0;
  x0.gamma() = 0.1;
  x0.theta() = 0.2;
  x0.u() = 0.5;
  x0.theta_dot() = 0.3;
  V9 x = x0;
  double t = 0;
  long n = 0;
  for (auto _ : st) {
    if ((++n & 127) == 0) x = x0, t = 0;
    numerics::Rk4Step<kStateSize>(f, t, x, 1e-3, x);
    t += 1e-3;
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_Rk4StepUpright);
void BM_Rk4StepFromParams(benchmark::State& st) { Rk4StepLoop(st, RhsParams{&Table5()}); }
BENCHMARK(BM_Rk4StepFromParams);

// RK4 steps of a lane plant from x0 with the kernels of Arg 0 (generic, x86-64 baseline), 1
// (AVX2) or 2 (AVX-512), each step starting from the last (as a run does), restarted from x0 every
// `restart` steps (0: never); skipped when the CPU lacks the instruction set. items/s = lane
// steps per second, to compare with 1 / BM_Rk4Step.
template <class P>
void LaneStepLoop(benchmark::State& st, const P& plant, const typename P::Vec& x0, double h,
                  long restart) {
  const sim::LaneIsa isa = static_cast<sim::LaneIsa>(st.range(0));
  if (!sim::LaneIsaSupported(isa)) {
    st.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  const sim::LaneIsa saved = sim::ActiveLaneIsa();
  sim::SetLaneIsa(isa);
  const numerics::ScopedFlushDenormals ftz;
  typename P::Vec x = x0, k1, x_out, f_out;
  sim::CalcPlantLanes(plant, x, k1);
  sim::LaneScalar bad;
  long n = 0;
  for (auto _ : st) {
    if (restart > 0 && ++n % restart == 0) {
      x = x0;
      sim::CalcPlantLanes(plant, x, k1);
    }
    sim::Rk4StepPlantLanes(plant, x, k1, h, x_out, f_out, bad);
    x = x_out;
    k1 = f_out;
    benchmark::DoNotOptimize(x);
  }
  st.SetItemsProcessed(st.iterations() * sim::kLaneCount);
  st.SetLabel(std::string(sim::LaneIsaName(isa)));
  sim::SetLaneIsa(saved);
}

// One RK4 step of the torque plant (the 9 states and the energy drawn) of 8 robots, at the
// Table 6 state.
void BM_Rk4StepLanes(benchmark::State& st) {
  sim::TorquePlantLanes plant;
  sim::LaneVec x;
  for (int i = 0; i < sim::kLaneCount; ++i) {
    Params p = Table5();
    p.m_ch *= 1 + 0.05 * i;  // eight different robots
    plant.SetLane(i, ModelConstants(p), Input{});
    numerics::Vec<sim::kTorquePlantSize> z = numerics::Vec<sim::kTorquePlantSize>::Zero();
    z.head<kStateSize>() = V9(Table6InitialState());
    sim::SetLane(x, i, z);
  }
  LaneStepLoop(st, plant, x, 1e-3, 0);
}
BENCHMARK(BM_Rk4StepLanes)->Arg(0)->Arg(1)->Arg(2);

// The same for the voltage-driven plant with the armature currents as states (12 components:
// the appendix A robot and motors, 6 V on each, eight different chassis masses), from upright at
// a small pitch as in a balancing run, restarted before the robots drive far from it.
void BM_Rk4StepDrivenLanes(benchmark::State& st) {
  constexpr int N = drive::kDrivenStateSize;
  using Z = sim::DrivenPlantVec<double, N>;
  sim::DrivenPlantLanes<N> plant;
  sim::LaneVecT<N + 1> x;
  const drive::MotorParams motor = drive::FindMotorPreset("appendix-a")->params;
  for (int i = 0; i < sim::kLaneCount; ++i) {
    Params p = FindPreset("appendix-a")->params;
    p.m_ch *= 1 + 0.05 * i;
    plant.SetLane(i, ModelConstants(p), drive::MotorConstants(motor), drive::VoltageInput{6, 6});
    Z z = Z::Zero();
    z[kGamma] = 0.1;
    sim::SetLane(x, i, z);
  }
  LaneStepLoop(st, plant, x, 2.5e-4, 128);
}
BENCHMARK(BM_Rk4StepDrivenLanes)->Arg(0)->Arg(1)->Arg(2);

// One accepted DOPRI5 step (6 evaluations with FSAL) plus Accept (dense-output coefficients).
void BM_DormandPrinceStep(benchmark::State& st) {
  const numerics::ScopedFlushDenormals ftz;
  const Rhs f{ModelConstants(Table5())};
  numerics::DormandPrince54<kStateSize> dp(1e-10, 1e-12);
  dp.Reset(f, 0.0, V9(Table6InitialState()));
  for (auto _ : st) {
    const double err = dp.TryStep(f, 1e-3);
    benchmark::DoNotOptimize(err);
    dp.Accept();
  }
}
BENCHMARK(BM_DormandPrinceStep);

// The solver alone on the Table 6 case (zero torque), 100 s, no output: RK4 at 1 ms (100 000
// steps, the "100 s at 1 kHz" run) and DOPRI5 at rtol 1e-10, atol 1e-12, automatic first step.
void BM_Solve100s(benchmark::State& st) {
  const bool rk4 = st.range(0) != 0;
  const Rhs f{ModelConstants(Table5()), Input{}};
  numerics::OdeOptions opt;
  opt.method = rk4 ? numerics::Method::kRk4 : numerics::Method::kDormandPrince54;
  opt.step = rk4 ? 1e-3 : 0;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  long steps = 0;
  for (auto _ : st) {
    const numerics::OdeResult<kStateSize> r =
        numerics::SolveOde<kStateSize>(f, 0.0, 100.0, V9(Table6InitialState()), opt);
    steps = r.stats.steps_accepted;
    benchmark::DoNotOptimize(r.x_final);
  }
  st.counters["steps"] = static_cast<double>(steps);
  st.SetLabel(rk4 ? "rk4 1 ms" : "dopri5 rtol 1e-10");
}
BENCHMARK(BM_Solve100s)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// The Table 6 case, 100 s, with every output sample and derived signal (the CLI's work minus
// file writing), for both integrators: RK4 at 1 ms (100 000 steps) and DOPRI5 at rtol 1e-10.
void BM_Table6Run(benchmark::State& st) {
  const bool rk4 = st.range(0) != 0;
  std::vector<std::string> sets;
  if (rk4) sets = {"simulation.integrator=rk4", "simulation.step=0.001"};
  const scenario::Scenario sc = scenario::Parse(scenario::DefaultText(), "<built-in>", sets);
  for (auto _ : st) {
    sim::SimulationResult r = scenario::Simulate(sc);
    benchmark::DoNotOptimize(r.samples.data());
  }
  st.SetLabel(rk4 ? "rk4 1 ms" : "dopri5 rtol 1e-10");
}
BENCHMARK(BM_Table6Run)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// One closed-loop run with sensors: examples/balance_lqr.toml (10 s, LQR at 200 Hz with IMU and
// encoders at 500 Hz, Kalman estimator, RK4 at 0.5 ms) and the same on the true state.
// Freed memory is kept, as the sweep commands do (cli::KeepFreedMemory): otherwise glibc
// unmaps the recorded samples after each iteration and faults them in again, and the runs would
// be timed with page faults that depend on the benchmarks before them.
void BM_ClosedLoopRun(benchmark::State& st) {
  cli::KeepFreedMemory();
  const bool sensors = st.range(0) != 0;
  std::vector<std::string> sets;
  if (!sensors) sets = {"estimator.type=true_state", "sensors.enabled=false"};
  const scenario::Scenario sc = scenario::Load(
      std::filesystem::path(TWIP_SOURCE_DIR) / "examples" / "balance_lqr.toml", sets);
  for (auto _ : st) {
    sim::SimulationResult r = scenario::Simulate(sc);
    benchmark::DoNotOptimize(r.samples.data());
  }
  st.SetLabel(sensors ? "10 s, sensors + Kalman" : "10 s, true state");
}
BENCHMARK(BM_ClosedLoopRun)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// The same run for 8 robots (chassis mass 3.6-4.3 kg) at once in SIMD lanes
// (SimulateClosedLoopLanes); items/s = runs per second, to compare with 1 / BM_ClosedLoopRun.
void BM_ClosedLoopRunLanes(benchmark::State& st) {
  cli::KeepFreedMemory();
  const bool sensors = st.range(0) != 0;
  std::vector<scenario::Scenario> scs;
  for (int i = 0; i < sim::kLaneCount; ++i) {
    std::vector<std::string> sets{"robot.m_ch=" + std::to_string(3.6 + 0.1 * i)};
    if (!sensors) sets.insert(sets.end(), {"estimator.type=true_state", "sensors.enabled=false"});
    scs.push_back(scenario::Load(
        std::filesystem::path(TWIP_SOURCE_DIR) / "examples" / "balance_lqr.toml", sets));
  }
  std::vector<const sim::RunSpec*> ptrs;
  for (const scenario::Scenario& sc : scs) ptrs.push_back(&sc.run);
  for (auto _ : st) {
    std::vector<sim::SimulationResult> r = sim::SimulateClosedLoopLanes(ptrs);
    benchmark::DoNotOptimize(r.data());
  }
  st.SetItemsProcessed(st.iterations() * sim::kLaneCount);
  st.SetLabel(std::string(sensors ? "8 x 10 s, sensors + Kalman, " : "8 x 10 s, true state, ") +
              std::string(sim::LaneIsaName(sim::ActiveLaneIsa())));
}
BENCHMARK(BM_ClosedLoopRunLanes)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// A decaying state: 9 damped oscillators (x'' = -x - x', decay rate 0.5/s), RK4 at 10 ms, 1000
// steps (10 s) per iteration. range(0) = 1: from an amplitude of 1e-306, so the state is subnormal
// (< 2.2e-308) after ~8 s and stays there for ~55 s until it falls below 1e-320, where it is
// restarted; range(0) = 0: from 1, normal numbers throughout. range(1) = 1 flushes subnormals
// (ScopedFlushDenormals, as SolveOde does; the state then stops at ~1e-306 instead of entering the
// subnormal range), 0 keeps the default mode: the difference is the slowdown the guard removes.
void BM_DecayingState(benchmark::State& st) {
  const bool tiny = st.range(0) != 0;
  const bool flush = st.range(1) != 0;
  using V18 = numerics::Vec<18>;
  auto f = [](double, const V18& x, V18& dx) {
    dx.head<9>() = x.tail<9>();
    dx.tail<9>() = -x.head<9>() - x.tail<9>();
  };
  const double a0 = tiny ? 1e-306 : 1.0;
  V18 x = V18::Constant(a0);
  long subnormal_steps = 0, steps = 0;
  auto run = [&] {
    for (int i = 0; i < 1000; ++i) {
      numerics::Rk4Step<18>(f, 0.0, x, 1e-2, x);
      const double m = x.cwiseAbs().maxCoeff();
      subnormal_steps += (m < DBL_MIN);
      if (m < (tiny ? 1e-320 : 1e-20)) x.setConstant(a0);  // restart the decay
    }
    steps += 1000;
    benchmark::DoNotOptimize(x);
  };
  if (flush) {
    const numerics::ScopedFlushDenormals ftz;
    for (auto _ : st) run();
  } else {
    for (auto _ : st) run();
  }
  st.counters["subnormal_fraction"] = static_cast<double>(subnormal_steps) / steps;
  st.SetItemsProcessed(steps);
  st.SetLabel(std::string(tiny ? "from 1e-306" : "from 1") +
              (flush ? ", FTZ/DAZ" : ", default FP mode"));
}
BENCHMARK(BM_DecayingState)->Args({0, 1})->Args({1, 1})->Args({0, 0})->Args({1, 0});

// Exact linearisation about upright at rest (Eigen AutoDiff through the same equations).
void BM_LinearizeTorquePlant(benchmark::State& st) {
  const Params& p = Table5();
  for (auto _ : st) {
    linear::StateSpace sys = linear::LinearizeTorquePlant(p, Variant::kModified, State{}, Input{});
    benchmark::DoNotOptimize(sys.A.data());
  }
}
BENCHMARK(BM_LinearizeTorquePlant)->Unit(benchmark::kMicrosecond);

// All transfer functions (2 inputs x 10 outputs) of that linear model.
void BM_TransferFunctions(benchmark::State& st) {
  const linear::StateSpace sys =
      linear::LinearizeTorquePlant(Table5(), Variant::kModified, State{}, Input{});
  for (auto _ : st) {
    for (int i = 0; i < sys.inputs(); ++i)
      for (int o = 0; o < sys.outputs(); ++o) {
        linear::TransferFunction tf = linear::ToTransferFunction(sys, i, o);
        benchmark::DoNotOptimize(tf);
      }
  }
  st.SetItemsProcessed(st.iterations() * sys.inputs() * sys.outputs());
}
BENCHMARK(BM_TransferFunctions)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace twip

BENCHMARK_MAIN();
