// SIMD lanes (numerics/lanes.hpp, sim/batch.hpp, SimulateClosedLoopLanes): every lane must be bit
// for bit what the scalar code computes for the same numbers, on every instruction set the CPU
// has. The scalar code is the independent reference (it is checked against closed forms and the
// Kane derivation elsewhere); equality is exact, not within a tolerance.
#include "twip/sim/batch.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "support/robots.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/numerics/lanes.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/closed_loop.hpp"
#include "twip/sweep/sweep.hpp"

namespace twip {
namespace {

using numerics::SinCos;
using numerics::SinCosT;
using sim::kLaneCount;
using sim::LaneScalar;
using sim::LaneVec;

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Runs the body once per instruction set this CPU can run, restoring the active one after.
template <class F>
void ForEachIsa(F body) {
  const sim::LaneIsa saved = sim::ActiveLaneIsa();
  for (sim::LaneIsa isa : {sim::LaneIsa::kGeneric, sim::LaneIsa::kAvx2, sim::LaneIsa::kAvx512}) {
    if (!sim::LaneIsaSupported(isa)) continue;
    sim::SetLaneIsa(isa);
    SCOPED_TRACE(std::string(sim::LaneIsaName(isa)));
    body();
  }
  sim::SetLaneIsa(saved);
}

TEST(Lanes, SinCosIsTheScalarSinCosLaneByLane) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-50, 50);
  const double specials[] = {0.0,
                             -0.0,
                             1e-300,
                             std::numbers::pi / 4,
                             1e5,
                             1e5 + 1,
                             -3e7,
                             std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  // Half the rounds with small angles: mostly every lane below kSinCosQuarterLimit (no reduction),
  // sometimes one lane above it (the full kernel for all).
  std::uniform_real_distribution<double> small(-0.8, 0.8);
  for (int round = 0; round < 2000; ++round) {
    LaneScalar x;
    for (int i = 0; i < kLaneCount; ++i) x.set(i, round < 1000 ? angle(rng) : small(rng));
    if (round < 9) x.set(round % kLaneCount, specials[round]);  // also the std::sin fallback
    const numerics::SinCosT<LaneScalar> r = numerics::SinCos(x);
    for (int i = 0; i < kLaneCount; ++i) {
      const numerics::SinCosT<double> s = numerics::SinCos(x[i]);
      ASSERT_EQ(Bits(r.s[i]), Bits(s.s)) << x[i];
      ASSERT_EQ(Bits(r.c[i]), Bits(s.c)) << x[i];
    }
  }
}

// Eight different robots and states, with axle friction and rotor inertia in some lanes.
struct Case {
  std::array<ModelConstants, kLaneCount> k{ModelConstants(Params{}), ModelConstants(Params{}),
                                           ModelConstants(Params{}), ModelConstants(Params{}),
                                           ModelConstants(Params{}), ModelConstants(Params{}),
                                           ModelConstants(Params{}), ModelConstants(Params{})};
  std::array<Input, kLaneCount> tau;
  std::array<numerics::Vec<sim::kTorquePlantSize>, kLaneCount> z;
};

Case MakeCase(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Case c;
  for (int i = 0; i < kLaneCount; ++i) {
    Params p = test::Table5();
    p.m_ch *= 1 + 0.3 * u(rng);
    p.h *= 1 + 0.3 * u(rng);
    p.r_w *= 1 + 0.2 * u(rng);
    if (i % 3 == 1) p.b_axle = 0.05 * (1 + u(rng));
    if (i % 4 == 2) p.J_rotor = 1e-4 * (1 + u(rng));
    c.k[i] = ModelConstants(p);
    c.tau[i] = {u(rng), u(rng)};
    for (int j = 0; j < sim::kTorquePlantSize; ++j) c.z[i][j] = 3 * u(rng);
  }
  return c;
}

// n chained RK4 steps of every lane from x with first stage k1 (Rk4StepPlantLanes), each one
// finite in every lane.
template <class P>
void StepLanes(const P& plant, typename P::Vec& x, typename P::Vec& k1, double h, int n) {
  typename P::Vec x_out, f_out;
  for (int step = 0; step < n; ++step) {
    LaneScalar bad;
    sim::Rk4StepPlantLanes(plant, x, k1, h, x_out, f_out, bad);
    for (int i = 0; i < kLaneCount; ++i) ASSERT_EQ(bad[i], 0.0) << "step " << step << " lane " << i;
    x = x_out;
    k1 = f_out;
  }
}

// The same n steps by the scalar code: numerics::Rk4StepWithSlope on f from x.
template <class Z, class F>
Z StepScalar(const F& f, Z x, double h, int n) {
  Z k, xo, fo;
  f(0, x, k);
  for (int step = 0; step < n; ++step) {
    numerics::Rk4StepWithSlope(f, 0.0, x, k, h, h, xo, fo);
    x = xo;
    k = fo;
  }
  return x;
}

TEST(Lanes, TorquePlantRhsIsTheScalarRhsLaneByLane) {
  ForEachIsa([] {
    for (std::uint64_t seed = 1; seed <= 50; ++seed) {
      const Case c = MakeCase(seed);
      for (Variant v : {Variant::kModified, Variant::kConventional}) {
        sim::TorquePlantLanes plant;
        plant.variant = v;
        LaneVec z, dz;
        for (int i = 0; i < kLaneCount; ++i) {
          plant.SetLane(i, c.k[i], c.tau[i]);
          sim::SetLane(z, i, c.z[i]);
        }
        sim::CalcPlantLanes(plant, z, dz);
        for (int i = 0; i < kLaneCount; ++i) {
          numerics::Vec<sim::kTorquePlantSize> want;
          sim::CalcTorquePlantTimeDerivatives(c.k[i], v, c.tau[i], GeneralizedForces{}, c.z[i],
                                              want);
          for (int j = 0; j < sim::kTorquePlantSize; ++j)
            ASSERT_EQ(Bits(dz[j][i]), Bits(want[j])) << i << " " << j;
        }
      }
    }
  });
}

// Loads in some lanes (a push, a slope, both), none in the others: each lane's derivative is
// the scalar one under that lane's loads, and a lane without loads gets exactly the derivative
// without any (the zeros the lanes add for it change nothing).
TEST(Lanes, TorquePlantUnderLoadsIsTheScalarPlantLaneByLane) {
  ForEachIsa([] {
    for (std::uint64_t seed = 1; seed <= 50; ++seed) {
      const Case c = MakeCase(200 + seed);
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(-1, 1);
      sim::TorquePlantLanes plant;
      LaneVec z, dz;
      std::array<sim::PlantLoads, kLaneCount> loads;
      for (int i = 0; i < kLaneCount; ++i) {
        if (i % 2 == 1) loads[i].push = {30 * u(rng), 10 * u(rng), 5 * u(rng), 0.3 * (1 + u(rng))};
        if (i % 3 == 1) {
          loads[i].slope_accel = 9.81 * std::sin(0.2 * u(rng));
          loads[i].slope_direction = 3 * u(rng);
          loads[i].m_ch = 4 * (1 + 0.2 * u(rng));
          loads[i].h = 0.2 * (1 + 0.2 * u(rng));
          loads[i].m_wheels = 0.8;
        }
        plant.SetLane(i, c.k[i], c.tau[i]);
        plant.loads.Set(i, loads[i]);
        sim::SetLane(z, i, c.z[i]);
      }
      plant.loads.any = true;
      sim::CalcPlantLanes(plant, z, dz);
      for (int i = 0; i < kLaneCount; ++i) {
        const bool none = i % 2 == 0 && i % 3 != 1;
        const State x = c.z[i].head<kStateSize>();
        const GeneralizedForces q = none ? GeneralizedForces{} : sim::CalcLoadForces(loads[i], x);
        if (!none) {
          ASSERT_NE(q.Q_u, 0.0);  // the loads act
        }
        numerics::Vec<sim::kTorquePlantSize> want;
        sim::CalcTorquePlantTimeDerivatives(c.k[i], Variant::kModified, c.tau[i], q, c.z[i], want);
        for (int j = 0; j < sim::kTorquePlantSize; ++j)
          ASSERT_EQ(Bits(dz[j][i]), Bits(want[j])) << i << " " << j;
      }
    }
  });
}

TEST(Lanes, Rk4StepIsTheScalarStepLaneByLane) {
  ForEachIsa([] {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const Case c = MakeCase(100 + seed);
      sim::TorquePlantLanes plant;
      LaneVec x, k1;
      for (int i = 0; i < kLaneCount; ++i) {
        plant.SetLane(i, c.k[i], c.tau[i]);
        sim::SetLane(x, i, c.z[i]);
      }
      sim::CalcPlantLanes(plant, x, k1);
      const double h = 1e-3 * (1 + 0.1 * static_cast<double>(seed));
      // 200 steps: rounding differences would grow and show.
      StepLanes(plant, x, k1, h, 200);
      for (int i = 0; i < kLaneCount; ++i) {
        auto f = [&](double, const numerics::Vec<sim::kTorquePlantSize>& z,
                     numerics::Vec<sim::kTorquePlantSize>& dz) {
          sim::CalcTorquePlantTimeDerivatives(c.k[i], Variant::kModified, c.tau[i],
                                              GeneralizedForces{}, z, dz);
        };
        const numerics::Vec<sim::kTorquePlantSize> xs = StepScalar(f, c.z[i], h, 200);
        for (int j = 0; j < sim::kTorquePlantSize; ++j)
          ASSERT_EQ(Bits(x[j][i]), Bits(xs[j])) << i << " " << j;
      }
    }
  });
}

// The voltage-driven plants (N = 9: currents algebraic; N = 11: currents as states) against the
// public scalar functions of the driven plant, drive::CalcDrivenTimeDerivatives and
// drive::CalcArmature on Params and MotorParams: eight robots and motors, voltages beyond the
// supply limit in some lanes (clamped), a wheel-side back-EMF in others; the right-hand side and
// 200 RK4 steps, bit for bit.
template <int N>
void ExpectDrivenLanesEqualScalar() {
  constexpr int M = N + 1;
  using Z = Eigen::Matrix<double, M, 1>;
  ForEachIsa([] {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(-1, 1);
      std::array<Params, kLaneCount> p;
      std::array<drive::MotorParams, kLaneCount> m;
      std::array<drive::VoltageInput, kLaneCount> v;
      std::array<Z, kLaneCount> z;
      sim::DrivenPlantLanes<N> plant;
      sim::LaneVecT<M> zl, dzl;
      for (int i = 0; i < kLaneCount; ++i) {
        p[i] = FindPreset("appendix-a")->params;
        p[i].m_ch *= 1 + 0.3 * u(rng);
        p[i].h *= 1 + 0.3 * u(rng);
        if (i % 3 == 1) p[i].b_axle = 0.02 * (1 + u(rng));
        m[i] = drive::FindMotorPreset("appendix-a")->params;
        m[i].R *= 1 + 0.2 * u(rng);
        m[i].K_t *= 1 + 0.2 * u(rng);
        m[i].L = N == kStateSize ? 0.0 : 1e-3 * (1.5 + u(rng));
        m[i].V_max = 6;
        if (i % 4 == 3) m[i].back_emf_side = drive::BackEmfSide::kWheelSide;
        v[i] = {8 * u(rng), 8 * u(rng)};  // beyond +-6 V in some lanes
        for (int j = 0; j < M; ++j) z[i][j] = 2 * u(rng);
        plant.SetLane(i, ModelConstants(p[i]), drive::MotorConstants(m[i]),
                      drive::ApplyVoltageLimit(m[i], v[i]));
        sim::SetLane(zl, i, z[i]);
      }
      const auto scalar_rhs = [&](int i, const Z& zi, Z& dz) {
        const Eigen::Matrix<double, N, 1> x = zi.template head<N>();
        dz.template head<N>() =
            drive::CalcDrivenTimeDerivatives<double, N>(p[i], m[i], Variant::kModified, x, v[i]);
        const drive::ArmatureT<double> a = drive::CalcArmature<double, N>(p[i], m[i], x, v[i]);
        dz[N] = a.v.V1 * a.i1 + a.v.V2 * a.i2;
      };
      sim::CalcPlantLanes(plant, zl, dzl);
      for (int i = 0; i < kLaneCount; ++i) {
        Z want;
        scalar_rhs(i, z[i], want);
        for (int j = 0; j < M; ++j)
          ASSERT_EQ(Bits(dzl[j][i]), Bits(want[j])) << "rhs lane " << i << " " << j;
      }
      const double h = 1e-4;
      StepLanes(plant, zl, dzl, h, 200);
      for (int i = 0; i < kLaneCount; ++i) {
        auto f = [&](double, const Z& zi, Z& dz) { scalar_rhs(i, zi, dz); };
        const Z xs = StepScalar(f, z[i], h, 200);
        ASSERT_NE(Bits(xs[kGamma]), Bits(z[i][kGamma]));  // the state moved
        for (int j = 0; j < M; ++j)
          ASSERT_EQ(Bits(zl[j][i]), Bits(xs[j])) << "step lane " << i << " " << j;
      }
    }
  });
}

TEST(Lanes, VoltagePlantIsTheScalarDrivenPlantLaneByLane) {
  ExpectDrivenLanesEqualScalar<kStateSize>();
}
TEST(Lanes, VoltagePlantWithCurrentsIsTheScalarDrivenPlantLaneByLane) {
  ExpectDrivenLanesEqualScalar<drive::kDrivenStateSize>();
}

// Rk4StepsPlantLanes against one Rk4StepPlantLanes call per step on the same time
// line: the same bits, and it hands back exactly the first step that needs a look.
TEST(Lanes, QuietStepsInTheKernelAreTheSingleSteps) {
  ForEachIsa([] {
    const Case c = MakeCase(7);
    sim::TorquePlantLanes plant;
    std::array<LaneVec, 2> xb, fb;
    for (int i = 0; i < kLaneCount; ++i) {
      plant.SetLane(i, c.k[i], c.tau[i]);
      sim::SetLane(xb[0], i, c.z[i]);
      xb[0][kGamma].set(i, 0.1 * i);  // lane i starts at pitch 0.1 i [rad]
    }
    sim::CalcPlantLanes(plant, xb[0], fb[0]);
    const std::array<LaneVec, 2> xb0 = xb, fb0 = fb;
    sim::LaneStepPlan plan;
    plan.t0 = 0.3, plan.h = 1e-3, plan.t1 = 0.35;  // 50 steps, the last one landing on t1
    plan.t = plan.t0;
    // The reference: single steps, as the driver took them before.
    const auto single = [&](long k, double t, LaneVec& x, LaneVec& f, LaneScalar& bad) {
      double t_new = plan.t0 + static_cast<double>(k + 1) * plan.h;
      if (t_new >= plan.t1 - 1e-9 * plan.h) t_new = plan.t1;
      LaneVec x1, f1;
      sim::Rk4StepPlantLanes(plant, x, f, t_new - t, x1, f1, bad);
      x = x1, f = f1;
      return t_new;
    };
    const auto expect_same = [](const LaneVec& a, const LaneVec& b) {
      for (int j = 0; j < sim::kTorquePlantSize; ++j)
        for (int i = 0; i < kLaneCount; ++i)
          ASSERT_EQ(Bits(a[j][i]), Bits(b[j][i])) << j << " " << i;
    };
    // 1. Nothing watched, no output time: it lands, all 50 steps.
    int cur = 0;
    plan.watch_t = std::numeric_limits<double>::infinity();
    sim::LaneSteps r = sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur);
    EXPECT_TRUE(r.landed);
    EXPECT_EQ(r.quiet_steps, 49);
    EXPECT_EQ(r.t_new, plan.t1);
    LaneVec x = xb0[0], f = fb0[0];
    LaneScalar bad;
    double t = plan.t0;
    for (long k = 0; k < 50; ++k) t = single(k, t, x, f, bad);
    EXPECT_EQ(r.t, plan.t0 + 49 * plan.h);
    expect_same(xb[cur], x);
    // The landing step leaves out its end slope; the caller's (CalcPlantLanes) is the
    // single step's.
    LaneVec f_end;
    sim::CalcPlantLanes(plant, xb[cur], f_end);
    expect_same(f_end, f);
    // 2. An output time inside step 12 (t in (0.312, 0.313]): that step is handed back.
    xb = xb0, fb = fb0, cur = 0;
    plan.watch_t = 0.3125;
    r = sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur);
    EXPECT_FALSE(r.landed);
    EXPECT_EQ(r.k, 12);
    EXPECT_EQ(r.quiet_steps, 12);
    EXPECT_LT(r.t, plan.watch_t);
    EXPECT_GE(r.t_new, plan.watch_t);
    // 3. A watched lane reaching its pitch bound: the first step that ends at or beyond it.
    plan.watch_t = std::numeric_limits<double>::infinity();
    const int lane = 3;
    x = xb0[0], f = fb0[0], t = plan.t0;
    double bound = 0;  // the lane's |pitch| at the end of step 20
    for (long k = 0; k <= 20; ++k) t = single(k, t, x, f, bad);
    bound = std::abs(x[kGamma][lane]);
    ASSERT_NE(bound, std::abs(xb0[0][kGamma][lane]));  // the pitch moves
    long first = -1;
    // The first step whose end has |pitch| >= bound, from the single steps.
    x = xb0[0], f = fb0[0], t = plan.t0;
    for (long k = 0; k < 50; ++k) {
      t = single(k, t, x, f, bad);
      if (!(std::abs(x[kGamma][lane]) < bound)) {
        first = k;
        break;
      }
    }
    ASSERT_GE(first, 0);
    xb = xb0, fb = fb0, cur = 0;
    plan.watch = {};
    plan.watch[lane] = true;
    plan.pitch_bound = std::numeric_limits<double>::infinity();
    plan.pitch_bound.set(lane, bound);
    r = sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur);
    EXPECT_EQ(r.k, first);
    EXPECT_FALSE(r.landed);
    expect_same(xb[cur], x);
    // The same bound on an unwatched lane changes nothing: it lands.
    xb = xb0, fb = fb0, cur = 0;
    plan.watch = {};
    EXPECT_TRUE(sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur).landed);
    // 4. A non-finite watched lane is handed back after the first step, with its NaN flag.
    xb = xb0, fb = fb0, cur = 0;
    xb[0][kU].set(5, std::numeric_limits<double>::infinity());
    plan.watch = {};
    plan.watch[5] = true;
    plan.pitch_bound = std::numeric_limits<double>::infinity();
    r = sim::Rk4StepsPlantLanes(plant, plan, xb, fb, cur);
    EXPECT_EQ(r.k, 0);
    EXPECT_TRUE(std::isnan(r.non_finite[5]));
    EXPECT_EQ(r.non_finite[4], 0.0);
  });
}

std::filesystem::path Example(const std::string& name) { return test::ExamplesDir() / name; }
// The run of an example scenario with overrides.
sim::RunSpec Load(const std::string& example, const std::vector<std::string>& overrides = {}) {
  return scenario::Load(Example(example), overrides).run;
}

// Everything a run records, compared exactly: every output column of every sample, the events,
// the status, the solver counters and the sweep metrics.
void ExpectSameRun(const sim::SimulationResult& a, const sim::SimulationResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t s = 0; s < a.samples.size(); ++s) {
    for (const sim::Signal& sig : sim::Signals(false, true))
      ASSERT_EQ(Bits(sig.get(a.samples[s])), Bits(sig.get(b.samples[s])))
          << "sample " << s << " " << sig.name;
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t e = 0; e < a.events.size(); ++e)
    EXPECT_EQ(Bits(a.events[e].t), Bits(b.events[e].t));
  EXPECT_EQ(a.stats.steps_accepted, b.stats.steps_accepted);
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  EXPECT_EQ(Bits(a.stats.smallest_step), Bits(b.stats.smallest_step));
  EXPECT_EQ(Bits(a.stats.largest_step), Bits(b.stats.largest_step));
  ASSERT_TRUE(a.closed_loop && b.closed_loop);
  const auto ma = sweep::ClosedLoopMetrics(*a.closed_loop, false);
  const auto mb = sweep::ClosedLoopMetrics(*b.closed_loop, false);
  ASSERT_EQ(ma.size(), mb.size());
  for (std::size_t m = 0; m < ma.size(); ++m)
    EXPECT_EQ(Bits(ma[m].second), Bits(mb[m].second)) << ma[m].first.name;
  EXPECT_EQ(a.closed_loop->fell, b.closed_loop->fell);
  EXPECT_EQ(a.closed_loop->ticks, b.closed_loop->ticks);
}

// Eight runs of one example with different robots, initial pitches (some fall) and seeds.
std::vector<sim::RunSpec> Variations(const std::string& example,
                                     const std::vector<std::string>& common) {
  std::vector<sim::RunSpec> out;
  for (int i = 0; i < kLaneCount; ++i) {
    std::vector<std::string> o = common;
    o.push_back("robot.m_ch=" + std::to_string(3.0 + 0.3 * i));
    o.push_back("robot.h=" + std::to_string(0.15 + 0.02 * i));
    o.push_back("initial.gamma=" + std::to_string(-0.7 + 0.2 * i));  // |0.7| falls
    o.push_back("simulation.duration=2");
    out.push_back(Load(example, o));
  }
  return out;
}

void ExpectLanesEqualScalar(const std::vector<sim::RunSpec>& scs) {
  std::vector<sim::SimulationResult> scalar;
  for (const sim::RunSpec& sc : scs) scalar.push_back(sim::Simulate(sc));
  std::vector<const sim::RunSpec*> ptrs;
  for (const sim::RunSpec& sc : scs) ptrs.push_back(&sc);
  int fell = 0;
  for (const sim::SimulationResult& r : scalar) fell += r.closed_loop->fell;
  EXPECT_GT(fell, 0) << "the set should include runs that fall";
  EXPECT_LT(fell, static_cast<int>(scs.size())) << "and runs that recover";
  ForEachIsa([&] {
    const std::vector<sim::SimulationResult> lanes = sim::SimulateClosedLoopLanes(ptrs);
    ASSERT_EQ(lanes.size(), scs.size());
    for (std::size_t i = 0; i < scs.size(); ++i) {
      SCOPED_TRACE("lane " + std::to_string(i));
      ExpectSameRun(lanes[i], scalar[i]);
    }
  });
}

TEST(ClosedLoopLanes, LqrWithSensorsKalmanDelayAndLimitsEqualsScalarRuns) {
  ExpectLanesEqualScalar(Variations("balance_lqr.toml", {"sensors.seed=11"}));
}

TEST(ClosedLoopLanes, EveryControllerKindEqualsScalarRuns) {
  for (const char* ex :
       {"balance_dlqr.toml", "balance_place.toml", "balance_pid.toml", "balance_smc.toml"}) {
    SCOPED_TRACE(ex);
    ExpectLanesEqualScalar(Variations(ex, {}));
  }
}

TEST(ClosedLoopLanes, FewerRunsThanLanesAndTrueState) {
  std::vector<sim::RunSpec> scs = Variations("balance_lqr.toml", {"estimator.type=true_state"});
  scs.resize(3);  // lanes 3..7 idle
  scs[0] = Load("balance_lqr.toml", {"estimator.type=true_state", "initial.gamma=1.2",
                                     "simulation.duration=2"});  // falls at once
  ExpectLanesEqualScalar(scs);
}

TEST(ClosedLoopLanes, PayloadFromTheStartEqualsScalarRuns) {
  // The controller designed on the nominal robot, a payload it does not know about on the plant
  // (examples/sweep_grid.toml): the payload is in the lane's robot from the start.
  std::vector<sim::RunSpec> scs = Variations(
      "balance_lqr.toml", {"disturbance.payload_time=0", "disturbance.payload_height=0.3",
                           "disturbance.payload_mass=1.5"});
  for (const sim::RunSpec& sc : scs) ASSERT_TRUE(sim::CanRunInLanes(sc));
  ExpectLanesEqualScalar(scs);
  // The payload changes the runs (else this would not test it).
  const sim::RunSpec plain = Load("balance_lqr.toml", {"simulation.duration=2"});
  const sim::RunSpec loaded =
      Load("balance_lqr.toml", {"simulation.duration=2", "disturbance.payload_time=0",
                                "disturbance.payload_height=0.3", "disturbance.payload_mass=1.5"});
  EXPECT_GT(std::abs(sim::Simulate(plain).closed_loop->energy_drawn -
                     sim::Simulate(loaded).closed_loop->energy_drawn),
            1e-3);
}

TEST(ClosedLoopLanes, VoltageOutputEqualsScalarRuns) {
  // LQR and PID on motor voltages, with the armature currents as states (L > 0, the examples)
  // and without (L = 0), sensors, delay and the 12 V supply limit.
  for (const char* ex : {"balance_lqr_voltage.toml", "balance_pid_voltage.toml"}) {
    for (const char* inductance : {"", "motor.L=0"}) {
      SCOPED_TRACE(std::string(ex) + " " + inductance);
      std::vector<std::string> o = {"sensors.seed=5"};
      if (*inductance) o.push_back(inductance);
      std::vector<sim::RunSpec> scs = Variations(ex, o);
      // These loops recover from every pitch of Variations: two lanes start falling fast.
      for (int i : {0, 7}) {
        std::vector<std::string> far = o;
        far.insert(far.end(),
                   {"simulation.duration=2", std::string("initial.gamma=") + (i ? "1.4" : "-1.4"),
                    std::string("initial.gamma_dot=") + (i ? "8" : "-8")});
        scs[i] = Load(ex, far);
      }
      for (const sim::RunSpec& sc : scs) ASSERT_TRUE(sim::CanRunInLanes(sc));
      ExpectLanesEqualScalar(scs);
    }
  }
}

// Eight runs of one example under a push at 0.5 s and a payload from 1 s, with different push
// forces (0 to 280 N), slopes (0 to 0.15 rad, towards different azimuths), payload masses (0 to
// 1 kg), robots and initial pitches; the strongest pushes make the robot fall after them.
std::vector<sim::RunSpec> DisturbedVariations(const std::string& example,
                                              const std::vector<std::string>& common) {
  std::vector<sim::RunSpec> out;
  for (int i = 0; i < kLaneCount; ++i) {
    std::vector<std::string> o = common;
    const auto set = [&](const std::string& key, double v) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s=%.17g", key.c_str(), v);
      o.emplace_back(buf);
    };
    set("simulation.duration", 2);
    set("robot.m_ch", 3 + 0.3 * i);
    set("initial.gamma", -0.3 + 0.1 * i);
    set("disturbance.push_time", 0.5);
    set("disturbance.push_duration", 0.1);
    set("disturbance.push_force_x", 40.0 * i);
    set("disturbance.push_force_y", 5.0 * (i % 3));
    set("disturbance.slope", 0.05 * (i % 4));
    set("disturbance.slope_direction", 0.5 * i);
    set("disturbance.payload_time", 1);
    set("disturbance.payload_mass", 0.5 * (i % 3));
    out.push_back(Load(example, o));
  }
  return out;
}

TEST(ClosedLoopLanes, PushSlopeAndPayloadEqualScalarRuns) {
  // Torques (LQR with position integral action on the true state) and voltages (LQR with
  // sensors and Kalman filter, currents as states): the loads' forces in the lanes, the robot
  // reloaded when its payload comes.
  for (const char* ex : {"disturbances.toml", "balance_lqr_voltage.toml"}) {
    SCOPED_TRACE(ex);
    const std::vector<sim::RunSpec> scs = DisturbedVariations(ex, {});
    for (const sim::RunSpec& sc : scs) ASSERT_TRUE(sim::CanRunInLanes(sc));
    ExpectLanesEqualScalar(scs);
  }
}

TEST(ClosedLoopLanes, RefusesWhatLanesCannotRun) {
  const sim::RunSpec lqr = Load("balance_lqr.toml");
  EXPECT_TRUE(sim::CanRunInLanes(lqr));
  EXPECT_TRUE(sim::CanRunInLanes(Load("disturbances.toml")));
  // A push's and a payload's times are instants of the time line; their sizes are not.
  const sim::RunSpec pushed =
      Load("balance_lqr.toml", {"disturbance.push_time=1", "disturbance.push_force_x=5"});
  EXPECT_TRUE(sim::SameTimeLine(
      pushed, Load("balance_lqr.toml", {"disturbance.push_time=1", "disturbance.push_force_x=9"})));
  EXPECT_FALSE(sim::SameTimeLine(pushed, Load("balance_lqr.toml", {"disturbance.push_time=1.5",
                                                                   "disturbance.push_force_x=5"})));
  EXPECT_FALSE(sim::SameTimeLine(pushed, lqr));
  const sim::RunSpec loaded =
      Load("balance_lqr.toml", {"disturbance.payload_time=1", "disturbance.payload_mass=1"});
  EXPECT_TRUE(sim::SameTimeLine(loaded, Load("balance_lqr.toml", {"disturbance.payload_time=1",
                                                                  "disturbance.payload_mass=2"})));
  EXPECT_FALSE(sim::SameTimeLine(loaded, lqr));
  EXPECT_TRUE(sim::SameTimeLine(lqr, Load("balance_lqr.toml", {"disturbance.slope=0.1"})));
  // Torques, voltages with and without current states: three plants, never in one batch.
  const sim::RunSpec volts = Load("balance_lqr_voltage.toml");
  const sim::RunSpec volts_l0 = Load("balance_lqr_voltage.toml", {"motor.L=0"});
  EXPECT_TRUE(sim::CanRunInLanes(volts));
  EXPECT_FALSE(sim::SameTimeLine(volts, volts_l0));
  EXPECT_FALSE(sim::SameTimeLine(
      volts, Load("balance_lqr_voltage.toml", {"controller.output=torque", "motor.L=0"})));
  EXPECT_FALSE(sim::CanRunInLanes(Load("balance_lqr.toml", {"simulation.integrator=dopri5"})));
  const sim::RunSpec other_rate = Load("balance_lqr.toml", {"controller.rate=250"});
  EXPECT_FALSE(sim::SameTimeLine(lqr, other_rate));
  EXPECT_TRUE(sim::SameTimeLine(lqr, Load("balance_lqr.toml", {"robot.m_ch=5"})));
  const sim::RunSpec* two[] = {&lqr, &other_rate};
  EXPECT_THROW(sim::SimulateClosedLoopLanes(two), std::invalid_argument);
}

}  // namespace
}  // namespace twip
