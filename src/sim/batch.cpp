// Built with -ffp-contract=off (CMakeLists.txt, for the whole project): a fused multiply-add
// rounds once where the scalar code rounds twice, and the lanes must equal the scalar runs.
#include "twip/sim/batch.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "twip/numerics/ode/rk4.hpp"

namespace twip::sim {
namespace {

// How a kernel treats the plant's loads: as LaneLoadsT::any says (tested in every evaluation),
// or known not to have any, or to have some. The quiet steps and the slope at a segment's start
// are compiled for the last two and chosen once per call: a test in every evaluation would put
// the loads' code in every evaluation of the quiet steps. The single step (tests, benchmarks)
// tests in every evaluation.
enum class LoadMode { kAsFlagged, kNone, kSome };

// The loads' generalized forces at plant state z (zero without loads), as LoopPlant::Generalized.
template <LoadMode kMode, class L, class Z>
inline GeneralizedForcesT<L> LoadForces(const LaneLoadsT<L>& l, const Z& z) {
  if constexpr (kMode == LoadMode::kNone) {
    return {};
  } else {
    if (kMode == LoadMode::kAsFlagged && !l.any) return {};
    return CalcLoadForces(l.loads, StateT<L>(z.template head<kStateSize>()));
  }
}

// The plants' time derivatives.
template <LoadMode kMode, class L>
inline void Rhs(const TorquePlantLanesT<L>& p, const TorquePlantVec<L>& z, TorquePlantVec<L>& dz) {
  CalcTorquePlantTimeDerivatives(p.k, p.variant, p.tau, LoadForces<kMode>(p.loads, z), z, dz);
}
template <LoadMode kMode, class L, int N>
inline void Rhs(const DrivenPlantLanesT<L, N>& p, const DrivenPlantVec<L, N>& z,
                DrivenPlantVec<L, N>& dz) {
  CalcDrivenPlantTimeDerivatives<L, L, N>(p.k, p.m, p.variant, p.v, LoadForces<kMode>(p.loads, z),
                                          z, dz);
}

template <LoadMode kMode, class P>
inline void Step(const P& p, const typename P::Vec& x, const typename P::Vec& k1, double h,
                 typename P::Vec& x_out, typename P::Vec& f_out,
                 typename P::Vec::Scalar& non_finite) {
  auto f = [&p](double, const typename P::Vec& z, typename P::Vec& dz) { Rhs<kMode>(p, z, dz); };
  numerics::Rk4StepWithSlope(f, 0.0, x, k1, h, h, x_out, f_out);
  non_finite = NonFinite(x_out) + NonFinite(f_out);
}

// The same without the end slope (a segment's last step: SolveOde's last step of a solve).
template <LoadMode kMode, class P>
inline void StepFromSlope(const P& p, const typename P::Vec& x, const typename P::Vec& k1, double h,
                          typename P::Vec& x_out, typename P::Vec::Scalar& non_finite) {
  auto f = [&p](double, const typename P::Vec& z, typename P::Vec& dz) { Rhs<kMode>(p, z, dz); };
  numerics::Rk4StepFromSlope(f, 0.0, x, k1, h, h, x_out);
  non_finite = NonFinite(x_out);
}

template <class V>
inline void Interpolate(const numerics::HermiteInterpolant<V>& step, double t, V& out) {
  step(t, out);
}

// Copies lanes [from_lane, from_lane + n) of `from` into lanes [to_lane, to_lane + n) of `to`.
template <class A, class B>
inline void CopyLanes(const A& from, int from_lane, B& to, int to_lane, int n) {
  std::memcpy(reinterpret_cast<double*>(&to.v) + to_lane,
              reinterpret_cast<const double*>(&from.v) + from_lane,
              sizeof(double) * static_cast<std::size_t>(n));
}
// Lanes [lane0, lane0 + W) of every member of a constants struct (ModelConstantsT,
// drive::MotorConstantsT, PlantLoadsT, AppliedForceT) of 8 lanes into the same struct of W lanes.
template <template <class> class T, class A, class B>
inline void NarrowMembers(const T<A>& from, int lane0, T<B>& to) {
  for (std::size_t m = 0; m < T<A>::kMembers.size(); ++m)
    CopyLanes(from.*T<A>::kMembers[m], lane0, to.*T<B>::kMembers[m], 0, B::kWidth);
}
template <class A, class B>
inline void NarrowLoads(const LaneLoadsT<A>& from, int lane0, LaneLoadsT<B>& to) {
  to.any = from.any;
  if (!from.any) return;  // unused then
  NarrowMembers(from.loads, lane0, to.loads);
  NarrowMembers(from.loads.push, lane0, to.loads.push);
}
// Lanes [lane0, lane0 + W) of an 8-lane plant as a plant of W lanes.
template <class A, class B>
inline void NarrowPlant(const TorquePlantLanesT<A>& from, int lane0, TorquePlantLanesT<B>& to) {
  NarrowMembers(from.k, lane0, to.k);
  NarrowLoads(from.loads, lane0, to.loads);
  CopyLanes(from.tau.tau1, lane0, to.tau.tau1, 0, B::kWidth);
  CopyLanes(from.tau.tau2, lane0, to.tau.tau2, 0, B::kWidth);
  to.variant = from.variant;
}
template <class A, class B, int N>
inline void NarrowPlant(const DrivenPlantLanesT<A, N>& from, int lane0,
                        DrivenPlantLanesT<B, N>& to) {
  NarrowMembers(from.k, lane0, to.k);
  NarrowMembers(from.m, lane0, to.m);
  NarrowLoads(from.loads, lane0, to.loads);
  CopyLanes(from.v.V1, lane0, to.v.V1, 0, B::kWidth);
  CopyLanes(from.v.V2, lane0, to.v.V2, 0, B::kWidth);
  to.variant = from.variant;
}

// The kLaneCount lanes of plant P8 as G groups of L (L::kWidth * G == kLaneCount), for
// instruction sets whose registers hold fewer than 8 doubles: there one 8-lane value spans
// several registers and the RK4 step's live values spill far more than in register-wide groups.
// Each group is stepped by the same lane-wise operations, so the results are the same bits.
template <class P8, class L, int G>
struct Groups {
  static constexpr int W = L::kWidth;
  static constexpr int M = P8::kSize;
  static_assert(W * G == kLaneCount);
  using P = typename P8::template Rebind<L>;
  using V8 = typename P8::Vec;
  using VL = typename P::Vec;
  // The narrow plants are built without their members' initializers (NarrowPlant sets every
  // member a kernel reads; the loads only where there are some): a sweep without loads would
  // otherwise zero the loads on every call.
  static_assert(std::is_trivially_destructible_v<P>);
  union Plants {
    std::array<P, G> p;
    Plants() {}
  } storage;
  std::array<P, G>& plant = storage.p;
  std::array<std::array<VL, 2>, G> xb, fb;

  // The plant, and the state x and slope f into buffer slot `slot` of every group.
  Groups(const P8& p, const V8& x, const V8& f, int slot) {
    for (int g = 0; g < G; ++g) NarrowPlant(p, g * W, plant[g]);
    Split(x, xb, slot);
    Split(f, fb, slot);
  }
  // Buffer slot `slot` of every group back into x and f.
  void Store(int slot, V8& x, V8& f) const {
    Merge(xb, slot, x);
    Merge(fb, slot, f);
  }
  static void Split(const V8& v, std::array<std::array<VL, 2>, G>& to, int slot) {
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < M; ++j) CopyLanes(v[j], g * W, to[g][slot][j], 0, W);
  }
  static void Merge(const std::array<std::array<VL, 2>, G>& from, int slot, V8& v) {
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < M; ++j) CopyLanes(from[g][slot][j], 0, v[j], g * W, W);
  }
};

// Rk4StepsPlantLanes on G groups of plants P (lanes P::Vec::Scalar), each with its own double
// buffer xb[g], fb[g] (the current point in slot cur).
template <LoadMode kMode, class P, int G>
inline void Steps(const std::array<const P*, G>& p, const LaneStepPlan& plan,
                  const std::array<std::array<typename P::Vec, 2>*, G>& xb,
                  const std::array<std::array<typename P::Vec, 2>*, G>& fb, int& cur,
                  LaneSteps& out) {
  using L = typename P::Vec::Scalar;
  using U = typename L::U;
  constexpr int W = L::kWidth;
  constexpr std::uint64_t kTop = std::uint64_t{1} << 63;
  std::array<U, G> watch, bound;
  for (int g = 0; g < G; ++g) {
    L b;
    for (int i = 0; i < W; ++i) {
      watch[g][i] = plan.watch[g * W + i] ? ~std::uint64_t{0} : 0;
      b.set(i, plan.pitch_bound[g * W + i]);
    }
    bound[g] = std::bit_cast<U>(b.v) & numerics::detail::kAbsMask;
  }
  std::array<L, G> bad;
  out = LaneSteps{};
  double t = plan.t;
  for (long k = plan.k;; ++k) {
    const numerics::Rk4StepEnd end = numerics::NextRk4StepEnd(plan.t0, k, plan.h, plan.t1);
    const double t_new = end.t;
    const bool land = end.land;
    std::uint64_t trouble = 0;
    for (int g = 0; g < G; ++g) {
      std::array<typename P::Vec, 2>& x = *xb[g];
      std::array<typename P::Vec, 2>& f = *fb[g];
      if (land)
        StepFromSlope<kMode>(*p[g], x[cur], f[cur], t_new - t, x[1 - cur], bad[g]);
      else
        Step<kMode>(*p[g], x[cur], f[cur], t_new - t, x[1 - cur], f[1 - cur], bad[g]);
      // Non-negative doubles order as their bits: |pitch| - bound wraps around to a set top bit
      // where |pitch| < bound, and NaN is above every bound (as !(|pitch| < bound)).
      const U pitch = std::bit_cast<U>(x[1 - cur][kGamma].v) & numerics::detail::kAbsMask;
      const U lanes =
          (std::bit_cast<U>(bad[g].v) & numerics::detail::kAbsMask) | (~(pitch - bound[g]) & kTop);
      trouble |= numerics::detail::OrLanes(lanes & watch[g]);
    }
    cur = 1 - cur;
    if (land || t_new >= plan.watch_t || trouble != 0) {
      out.k = k, out.t = t, out.t_new = t_new, out.landed = land;
      for (int g = 0; g < G; ++g)
        for (int i = 0; i < W; ++i) out.non_finite.set(g * W + i, bad[g][i]);
      return;
    }
    ++out.quiet_steps;
    out.smallest = std::min(out.smallest, t_new - t);
    out.largest = std::max(out.largest, t_new - t);
    t = t_new;
  }
}

// The 8 lanes in place (one group), or split into G groups of L and merged back.
template <LoadMode kMode, class P8, class L, int G>
inline void StepsIn(const P8& p, const LaneStepPlan& plan, std::array<typename P8::Vec, 2>& xb,
                    std::array<typename P8::Vec, 2>& fb, int& cur, LaneSteps& out) {
  if constexpr (G == 1) {
    Steps<kMode, P8, 1>({&p}, plan, {&xb}, {&fb}, cur, out);
  } else {
    using Gr = Groups<P8, L, G>;
    Gr gr(p, xb[cur], fb[cur], cur);
    std::array<const typename Gr::P*, G> pp;
    std::array<std::array<typename Gr::VL, 2>*, G> xp, fp;
    for (int g = 0; g < G; ++g) pp[g] = &gr.plant[g], xp[g] = &gr.xb[g], fp[g] = &gr.fb[g];
    Steps<kMode, typename Gr::P, G>(pp, plan, xp, fp, cur, out);
    // Both slots: the caller reads the handed-back step's start and end (a call takes a step).
    for (int slot = 0; slot < 2; ++slot) gr.Store(slot, xb[slot], fb[slot]);
  }
}

template <class P8, class L, int G>
inline void StepIn(const P8& p, const typename P8::Vec& x, const typename P8::Vec& k1, double h,
                   typename P8::Vec& x_out, typename P8::Vec& f_out, LaneScalar& non_finite) {
  if constexpr (G == 1) {
    Step<LoadMode::kAsFlagged>(p, x, k1, h, x_out, f_out, non_finite);
  } else {
    Groups<P8, L, G> gr(p, x, k1, 0);
    for (int g = 0; g < G; ++g) {
      L bad;
      Step<LoadMode::kAsFlagged>(gr.plant[g], gr.xb[g][0], gr.fb[g][0], h, gr.xb[g][1], gr.fb[g][1],
                                 bad);
      for (int i = 0; i < L::kWidth; ++i) non_finite.set(g * L::kWidth + i, bad[i]);
    }
    gr.Store(1, x_out, f_out);
  }
}

// The kernels of one target for plant P8: each inlines everything it calls (flatten), so all of
// it is compiled for that target. Lanes travel by reference only: a 64-byte vector passed by
// value between functions built for different targets would not have the same calling
// convention.
template <class P8>
struct Kernels {
  using V = typename P8::Vec;
  void (*rhs)(const P8&, const V&, V&);
  void (*step)(const P8&, const V&, const V&, double, V&, V&, LaneScalar&);
  void (*interpolate)(const numerics::HermiteInterpolant<V>&, double, V&);
  using StepsFn = void (*)(const P8&, const LaneStepPlan&, std::array<V, 2>&, std::array<V, 2>&,
                           int&, LaneSteps&);
  StepsFn steps;             // for plants without loads
  StepsFn steps_with_loads;  // with: each its own function, compiled for its case
};
#define TWIP_LANE_KERNELS(NAME, L, G, ...)                                                        \
  template <class P8>                                                                             \
  __VA_ARGS__ void Rhs##NAME(const P8& p, const typename P8::Vec& z, typename P8::Vec& dz) {      \
    if (p.loads.any)                                                                              \
      Rhs<LoadMode::kSome>(p, z, dz);                                                             \
    else                                                                                          \
      Rhs<LoadMode::kNone>(p, z, dz);                                                             \
  }                                                                                               \
  template <class P8>                                                                             \
  __VA_ARGS__ void Step##NAME(const P8& p, const typename P8::Vec& x, const typename P8::Vec& k1, \
                              double h, typename P8::Vec& x_out, typename P8::Vec& f_out,         \
                              LaneScalar& bad) {                                                  \
    StepIn<P8, L, G>(p, x, k1, h, x_out, f_out, bad);                                             \
  }                                                                                               \
  template <class P8>                                                                             \
  __VA_ARGS__ void Interpolate##NAME(const numerics::HermiteInterpolant<typename P8::Vec>& st,    \
                                     double t, typename P8::Vec& out) {                           \
    Interpolate(st, t, out);                                                                      \
  }                                                                                               \
  template <class P8, LoadMode kMode>                                                             \
  __VA_ARGS__ void Steps##NAME(const P8& p, const LaneStepPlan& plan,                             \
                               std::array<typename P8::Vec, 2>& xb,                               \
                               std::array<typename P8::Vec, 2>& fb, int& cur, LaneSteps& out) {   \
    StepsIn<kMode, P8, L, G>(p, plan, xb, fb, cur, out);                                          \
  }                                                                                               \
  template <class P8>                                                                             \
  constexpr Kernels<P8> k##NAME{Rhs##NAME<P8>, Step##NAME<P8>, Interpolate##NAME<P8>,             \
                                Steps##NAME<P8, LoadMode::kNone>,                                 \
                                Steps##NAME<P8, LoadMode::kSome>};

// The steps in groups as wide as the target's registers: 2 doubles (x86-64 baseline, SSE2),
// 4 (AVX2), 8 (AVX-512).
TWIP_LANE_KERNELS(Generic, numerics::Lanes<2>, 4, [[gnu::flatten]])
#if defined(__x86_64__) && defined(__GNUC__)
#define TWIP_LANES_X86 1
TWIP_LANE_KERNELS(Avx2, numerics::Lanes<4>, 2, [[gnu::target("avx2"), gnu::flatten]])
TWIP_LANE_KERNELS(Avx512, LaneScalar, 1, [[gnu::target("avx512f"), gnu::flatten]])
#endif
#undef TWIP_LANE_KERNELS

LaneIsa BestIsa() {
  const char* env = std::getenv("TWIP_LANE_ISA");
  if (env) {
    const std::optional<LaneIsa> isa = ParseLaneIsa(env);
    if (isa && LaneIsaSupported(*isa)) return *isa;
  }
  if (LaneIsaSupported(LaneIsa::kAvx512)) return LaneIsa::kAvx512;
  if (LaneIsaSupported(LaneIsa::kAvx2)) return LaneIsa::kAvx2;
  return LaneIsa::kGeneric;
}

LaneIsa& Active() {
  static LaneIsa isa = BestIsa();
  return isa;
}

template <class P8>
const Kernels<P8>& ActiveKernels() {
  switch (Active()) {
#ifdef TWIP_LANES_X86
    case LaneIsa::kAvx512:
      return kAvx512<P8>;
    case LaneIsa::kAvx2:
      return kAvx2<P8>;
#endif
    default:
      return kGeneric<P8>;
  }
}

}  // namespace

#define TWIP_PLANT_LANES_API(P8)                                                                   \
  void CalcPlantLanes(const P8& plant, const P8::Vec& z, P8::Vec& dz) {                            \
    ActiveKernels<P8>().rhs(plant, z, dz);                                                         \
  }                                                                                                \
  void Rk4StepPlantLanes(const P8& plant, const P8::Vec& x, const P8::Vec& k1, double h,           \
                         P8::Vec& x_out, P8::Vec& f_out, LaneScalar& non_finite) {                 \
    ActiveKernels<P8>().step(plant, x, k1, h, x_out, f_out, non_finite);                           \
  }                                                                                                \
  LaneSteps Rk4StepsPlantLanes(const P8& plant, const LaneStepPlan& plan,                          \
                               std::array<P8::Vec, 2>& xb, std::array<P8::Vec, 2>& fb, int& cur) { \
    LaneSteps out;                                                                                 \
    const Kernels<P8>& k = ActiveKernels<P8>();                                                    \
    (plant.loads.any ? k.steps_with_loads : k.steps)(plant, plan, xb, fb, cur, out);               \
    return out;                                                                                    \
  }
TWIP_PLANT_LANES_API(TorquePlantLanes)
TWIP_PLANT_LANES_API(DrivenPlantLanes<kStateSize>)
TWIP_PLANT_LANES_API(DrivenPlantLanes<drive::kDrivenStateSize>)
#undef TWIP_PLANT_LANES_API

void InterpolateLanes(const numerics::HermiteInterpolant<LaneVec>& step, double t, LaneVec& out) {
  ActiveKernels<TorquePlantLanes>().interpolate(step, t, out);
}
void InterpolateLanes(
    const numerics::HermiteInterpolant<LaneVecT<drive::kDrivenStateSize + 1>>& step, double t,
    LaneVecT<drive::kDrivenStateSize + 1>& out) {
  ActiveKernels<DrivenPlantLanes<drive::kDrivenStateSize>>().interpolate(step, t, out);
}

std::string_view LaneIsaName(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kGeneric:
      return "generic";
    case LaneIsa::kAvx2:
      return "avx2";
    case LaneIsa::kAvx512:
      return "avx512";
  }
  return "generic";
}

std::optional<LaneIsa> ParseLaneIsa(std::string_view name) {
  for (LaneIsa isa : {LaneIsa::kGeneric, LaneIsa::kAvx2, LaneIsa::kAvx512})
    if (name == LaneIsaName(isa)) return isa;
  return std::nullopt;
}

bool LaneIsaSupported(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kGeneric:
      return true;
#ifdef TWIP_LANES_X86
    case LaneIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case LaneIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
#endif
    default:
      return false;
  }
}

LaneIsa ActiveLaneIsa() { return Active(); }

void SetLaneIsa(LaneIsa isa) {
  if (!LaneIsaSupported(isa))
    throw std::invalid_argument("SetLaneIsa: this CPU cannot run the " +
                                std::string(LaneIsaName(isa)) + " kernels");
  Active() = isa;
}

}  // namespace twip::sim
