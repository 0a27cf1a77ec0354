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

#include "twip/sim/ode.hpp"

namespace twip::sim {
namespace {

template <class L>
inline void Rhs(const TorquePlantLanesT<L>& p, const TorquePlantVec<L>& z, TorquePlantVec<L>& dz) {
  CalcTorquePlantTimeDerivatives(p.k, p.variant, p.tau, GeneralizedForcesT<L>{}, z, dz);
}

template <class L>
inline void Step(const TorquePlantLanesT<L>& p, const TorquePlantVec<L>& x, const TorquePlantVec<L>& k1,
                 double h, TorquePlantVec<L>& x_out, TorquePlantVec<L>& f_out, L& non_finite) {
  auto f = [&p](double, const TorquePlantVec<L>& z, TorquePlantVec<L>& dz) { Rhs(p, z, dz); };
  detail::Rk4StepWithSlope(f, 0.0, x, k1, h, h, x_out, f_out);
  non_finite = NonFinite(x_out) + NonFinite(f_out);
}

// The same without the end slope (a segment's last step: SolveOde's last step of a solve).
template <class L>
inline void StepFromSlope(const TorquePlantLanesT<L>& p, const TorquePlantVec<L>& x, const TorquePlantVec<L>& k1,
                          double h, TorquePlantVec<L>& x_out, L& non_finite) {
  auto f = [&p](double, const TorquePlantVec<L>& z, TorquePlantVec<L>& dz) { Rhs(p, z, dz); };
  detail::Rk4StepFromSlope(f, 0.0, x, k1, h, h, x_out);
  non_finite = NonFinite(x_out);
}

inline void Interpolate(const detail::HermiteInterpolant<LaneVec>& step, double t, LaneVec& out) { step(t, out); }

// The kLaneCount lanes as G groups of L (L::kWidth * G == kLaneCount), for instruction sets whose
// registers hold fewer than 8 doubles: there one 8-lane value spans several registers and the
// RK4 step's ~60 live values spilled far more (8 lanes at once took 1110 ns a step on the x86-64
// baseline and 557 ns on AVX2; in groups of 2 and 4, 604 and 421 ns). Each group is stepped by
// the same lane-wise operations, so the results are the same bits.
template <class L, int G>
struct Groups {
  static constexpr int W = L::kWidth;
  static_assert(W * G == kLaneCount);
  std::array<TorquePlantLanesT<L>, G> plant;
  std::array<std::array<TorquePlantVec<L>, 2>, G> xb, fb;

  // The plant, and the state x and slope f into buffer slot `slot` of every group.
  Groups(const TorquePlantLanes& p, const LaneVec& x, const LaneVec& f, int slot) {
    SetPlant(p);
    Split(x, xb, slot);
    Split(f, fb, slot);
  }
  // Buffer slot `slot` of every group back into x and f.
  void Store(int slot, LaneVec& x, LaneVec& f) const {
    Merge(xb, slot, x);
    Merge(fb, slot, f);
  }

  template <class A, class B>
  static void Copy(const A& from, int from_lane, B& to, int to_lane, int n) {
    std::memcpy(reinterpret_cast<double*>(&to.v) + to_lane, reinterpret_cast<const double*>(&from.v) + from_lane,
                sizeof(double) * static_cast<std::size_t>(n));
  }
  void SetPlant(const TorquePlantLanes& p) {
    using K8 = ModelConstantsT<LaneScalar>;
    using KL = ModelConstantsT<L>;
    for (int g = 0; g < G; ++g) {
      for (std::size_t m = 0; m < K8::kMembers.size(); ++m) Copy(p.k.*K8::kMembers[m], g * W, plant[g].k.*KL::kMembers[m], 0, W);
      Copy(p.tau.tau1, g * W, plant[g].tau.tau1, 0, W);
      Copy(p.tau.tau2, g * W, plant[g].tau.tau2, 0, W);
      plant[g].variant = p.variant;
    }
  }
  static void Split(const LaneVec& v, std::array<std::array<TorquePlantVec<L>, 2>, G>& to, int slot) {
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < kTorquePlantSize; ++j) Copy(v[j], g * W, to[g][slot][j], 0, W);
  }
  static void Merge(const std::array<std::array<TorquePlantVec<L>, 2>, G>& from, int slot, LaneVec& v) {
    for (int g = 0; g < G; ++g)
      for (int j = 0; j < kTorquePlantSize; ++j) Copy(from[g][slot][j], 0, v[j], g * W, W);
  }
};

// Rk4StepsTorquePlantLanes on G groups of lanes L, each with its own double buffer xb[g], fb[g]
// (the current point in slot cur).
template <class L, int G>
inline void Steps(const std::array<const TorquePlantLanesT<L>*, G>& p, const LaneStepPlan& plan,
                  const std::array<std::array<TorquePlantVec<L>, 2>*, G>& xb,
                  const std::array<std::array<TorquePlantVec<L>, 2>*, G>& fb, int& cur, LaneSteps& out) {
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
    bound[g] = std::bit_cast<U>(b.v) & twip::detail::kAbsMask;
  }
  std::array<L, G> bad;
  out = LaneSteps{};
  double t = plan.t;
  for (long k = plan.k;; ++k) {
    double t_new = plan.t0 + static_cast<double>(k + 1) * plan.h;
    const bool land = t_new >= plan.t1 - 1e-9 * plan.h;
    if (land) t_new = plan.t1;
    std::uint64_t trouble = 0;
    for (int g = 0; g < G; ++g) {
      std::array<TorquePlantVec<L>, 2>& x = *xb[g];
      std::array<TorquePlantVec<L>, 2>& f = *fb[g];
      if (land) StepFromSlope(*p[g], x[cur], f[cur], t_new - t, x[1 - cur], bad[g]);
      else Step(*p[g], x[cur], f[cur], t_new - t, x[1 - cur], f[1 - cur], bad[g]);
      // Non-negative doubles order as their bits: |pitch| - bound wraps around to a set top bit
      // where |pitch| < bound, and NaN is above every bound (as !(|pitch| < bound)).
      const U pitch = std::bit_cast<U>(x[1 - cur][kGamma].v) & twip::detail::kAbsMask;
      const U lanes = (std::bit_cast<U>(bad[g].v) & twip::detail::kAbsMask) | (~(pitch - bound[g]) & kTop);
      trouble |= twip::detail::OrLanes(lanes & watch[g]);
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
template <class L, int G>
inline void StepsIn(const TorquePlantLanes& p, const LaneStepPlan& plan, std::array<LaneVec, 2>& xb,
                    std::array<LaneVec, 2>& fb, int& cur, LaneSteps& out) {
  if constexpr (G == 1) {
    Steps<LaneScalar, 1>({&p}, plan, {&xb}, {&fb}, cur, out);
  } else {
    Groups<L, G> gr(p, xb[cur], fb[cur], cur);
    std::array<const TorquePlantLanesT<L>*, G> pp;
    std::array<std::array<TorquePlantVec<L>, 2>*, G> xp, fp;
    for (int g = 0; g < G; ++g) pp[g] = &gr.plant[g], xp[g] = &gr.xb[g], fp[g] = &gr.fb[g];
    Steps<L, G>(pp, plan, xp, fp, cur, out);
    // Both slots: the caller reads the handed-back step's start and end (a call takes a step).
    for (int slot = 0; slot < 2; ++slot) gr.Store(slot, xb[slot], fb[slot]);
  }
}

template <class L, int G>
inline void StepIn(const TorquePlantLanes& p, const LaneVec& x, const LaneVec& k1, double h, LaneVec& x_out,
                   LaneVec& f_out, LaneScalar& non_finite) {
  if constexpr (G == 1) {
    Step(p, x, k1, h, x_out, f_out, non_finite);
  } else {
    Groups<L, G> gr(p, x, k1, 0);
    for (int g = 0; g < G; ++g) {
      L bad;
      Step(gr.plant[g], gr.xb[g][0], gr.fb[g][0], h, gr.xb[g][1], gr.fb[g][1], bad);
      for (int i = 0; i < L::kWidth; ++i) non_finite.set(g * L::kWidth + i, bad[i]);
    }
    gr.Store(1, x_out, f_out);
  }
}

// The kernels of one target: each inlines everything it calls (flatten), so all of it is
// compiled for that target. Lanes travel by reference only: a 64-byte vector passed by value
// between functions built for different targets would not have the same calling convention.
struct Kernels {
  void (*rhs)(const TorquePlantLanes&, const LaneVec&, LaneVec&);
  void (*step)(const TorquePlantLanes&, const LaneVec&, const LaneVec&, double, LaneVec&, LaneVec&, LaneScalar&);
  void (*interpolate)(const detail::HermiteInterpolant<LaneVec>&, double, LaneVec&);
  void (*steps)(const TorquePlantLanes&, const LaneStepPlan&, std::array<LaneVec, 2>&, std::array<LaneVec, 2>&, int&,
                LaneSteps&);
};
#define TWIP_LANE_KERNELS(NAME, L, G, ...)                                                            \
  __VA_ARGS__ void Rhs##NAME(const TorquePlantLanes& p, const LaneVec& z, LaneVec& dz) { Rhs(p, z, dz); } \
  __VA_ARGS__ void Step##NAME(const TorquePlantLanes& p, const LaneVec& x, const LaneVec& k1, double h,   \
                              LaneVec& x_out, LaneVec& f_out, LaneScalar& bad) {                      \
    StepIn<L, G>(p, x, k1, h, x_out, f_out, bad);                                                     \
  }                                                                                                    \
  __VA_ARGS__ void Interpolate##NAME(const detail::HermiteInterpolant<LaneVec>& st, double t, LaneVec& out) { \
    Interpolate(st, t, out);                                                                           \
  }                                                                                                    \
  __VA_ARGS__ void Steps##NAME(const TorquePlantLanes& p, const LaneStepPlan& plan,                   \
                               std::array<LaneVec, 2>& xb, std::array<LaneVec, 2>& fb, int& cur,      \
                               LaneSteps& out) {                                                      \
    StepsIn<L, G>(p, plan, xb, fb, cur, out);                                                         \
  }                                                                                                    \
  constexpr Kernels k##NAME{Rhs##NAME, Step##NAME, Interpolate##NAME, Steps##NAME};

// The steps in groups as wide as the target's registers: 2 doubles (x86-64 baseline, SSE2),
// 4 (AVX2), 8 (AVX-512).
TWIP_LANE_KERNELS(Generic, Lanes<2>, 4, [[gnu::flatten]])
#if defined(__x86_64__) && defined(__GNUC__)
#define TWIP_LANES_X86 1
TWIP_LANE_KERNELS(Avx2, Lanes<4>, 2, [[gnu::target("avx2"), gnu::flatten]])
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

const Kernels& ActiveKernels() {
  switch (Active()) {
#ifdef TWIP_LANES_X86
    case LaneIsa::kAvx512: return kAvx512;
    case LaneIsa::kAvx2: return kAvx2;
#endif
    default: return kGeneric;
  }
}

}  // namespace

void CalcTorquePlantLanes(const TorquePlantLanes& plant, const LaneVec& z, LaneVec& dz) {
  ActiveKernels().rhs(plant, z, dz);
}

void Rk4StepTorquePlantLanes(const TorquePlantLanes& plant, const LaneVec& x, const LaneVec& k1,
                             double h, LaneVec& x_out, LaneVec& f_out, LaneScalar& non_finite) {
  ActiveKernels().step(plant, x, k1, h, x_out, f_out, non_finite);
}

LaneSteps Rk4StepsTorquePlantLanes(const TorquePlantLanes& plant, const LaneStepPlan& plan,
                                   std::array<LaneVec, 2>& xb, std::array<LaneVec, 2>& fb, int& cur) {
  LaneSteps out;
  ActiveKernels().steps(plant, plan, xb, fb, cur, out);
  return out;
}

void InterpolateLanes(const detail::HermiteInterpolant<LaneVec>& step, double t, LaneVec& out) {
  ActiveKernels().interpolate(step, t, out);
}

std::string_view LaneIsaName(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kGeneric: return "generic";
    case LaneIsa::kAvx2: return "avx2";
    case LaneIsa::kAvx512: return "avx512";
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
    case LaneIsa::kGeneric: return true;
#ifdef TWIP_LANES_X86
    case LaneIsa::kAvx2: return __builtin_cpu_supports("avx2");
    case LaneIsa::kAvx512: return __builtin_cpu_supports("avx512f");
#endif
    default: return false;
  }
}

LaneIsa ActiveLaneIsa() { return Active(); }

void SetLaneIsa(LaneIsa isa) {
  if (!LaneIsaSupported(isa))
    throw std::invalid_argument("SetLaneIsa: this CPU cannot run the " + std::string(LaneIsaName(isa)) + " kernels");
  Active() = isa;
}

}  // namespace twip::sim
