// Built with -ffp-contract=off (CMakeLists.txt, for the whole project): a fused multiply-add
// rounds once where the scalar code rounds twice, and the lanes must equal the scalar runs.
#include "twip/sim/batch.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "twip/sim/ode.hpp"

namespace twip::sim {
namespace {

inline void Rhs(const TorquePlantLanes& p, const LaneVec& z, LaneVec& dz) {
  CalcTorquePlantTimeDerivatives(p.k, p.variant, p.tau, GeneralizedForcesT<LaneScalar>{}, z, dz);
}

inline void Step(const TorquePlantLanes& p, const LaneVec& x, const LaneVec& k1, double h,
                 LaneVec& x_out, LaneVec& f_out, LaneScalar& non_finite) {
  auto f = [&p](double, const LaneVec& z, LaneVec& dz) { Rhs(p, z, dz); };
  detail::Rk4StepWithSlope(f, 0.0, x, k1, h, h, x_out, f_out);
  non_finite = NonFinite(x_out) + NonFinite(f_out);
}

inline void Interpolate(const detail::HermiteInterpolant<LaneVec>& step, double t, LaneVec& out) { step(t, out); }

inline void Steps(const TorquePlantLanes& p, const LaneStepPlan& plan, std::array<LaneVec, 2>& xb,
                  std::array<LaneVec, 2>& fb, int& cur, LaneSteps& out) {
  using U = LaneScalar::U;
  constexpr std::uint64_t kTop = std::uint64_t{1} << 63;
  U watch;
  for (int i = 0; i < kLaneCount; ++i) watch[i] = plan.watch[i] ? ~std::uint64_t{0} : 0;
  const U bound = std::bit_cast<U>(plan.pitch_bound.v) & twip::detail::kAbsMask;
  out = LaneSteps{};
  double t = plan.t;
  for (long k = plan.k;; ++k) {
    double t_new = plan.t0 + static_cast<double>(k + 1) * plan.h;
    const bool land = t_new >= plan.t1 - 1e-9 * plan.h;
    if (land) t_new = plan.t1;
    const LaneVec &x0 = xb[cur], &f0 = fb[cur];
    LaneVec &x1 = xb[1 - cur], &f1 = fb[1 - cur];
    cur = 1 - cur;
    Step(p, x0, f0, t_new - t, x1, f1, out.non_finite);
    // Non-negative doubles order as their bits: |pitch| - bound wraps around to a set top bit
    // where |pitch| < bound, and NaN is above every bound (as !(|pitch| < bound)).
    const U pitch = std::bit_cast<U>(x1[kGamma].v) & twip::detail::kAbsMask;
    const U trouble = (std::bit_cast<U>(out.non_finite.v) & twip::detail::kAbsMask) | (~(pitch - bound) & kTop);
    if (land || t_new >= plan.watch_t || twip::detail::OrLanes(trouble & watch) != 0) {
      out.k = k, out.t = t, out.t_new = t_new, out.landed = land;
      return;
    }
    ++out.quiet_steps;
    out.smallest = std::min(out.smallest, t_new - t);
    out.largest = std::max(out.largest, t_new - t);
    t = t_new;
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
#define TWIP_LANE_KERNELS(NAME, ...)                                                                   \
  __VA_ARGS__ void Rhs##NAME(const TorquePlantLanes& p, const LaneVec& z, LaneVec& dz) { Rhs(p, z, dz); } \
  __VA_ARGS__ void Step##NAME(const TorquePlantLanes& p, const LaneVec& x, const LaneVec& k1, double h,   \
                              LaneVec& x_out, LaneVec& f_out, LaneScalar& bad) {                      \
    Step(p, x, k1, h, x_out, f_out, bad);                                                             \
  }                                                                                                    \
  __VA_ARGS__ void Interpolate##NAME(const detail::HermiteInterpolant<LaneVec>& st, double t, LaneVec& out) { \
    Interpolate(st, t, out);                                                                           \
  }                                                                                                    \
  __VA_ARGS__ void Steps##NAME(const TorquePlantLanes& p, const LaneStepPlan& plan,                   \
                               std::array<LaneVec, 2>& xb, std::array<LaneVec, 2>& fb, int& cur,      \
                               LaneSteps& out) {                                                      \
    Steps(p, plan, xb, fb, cur, out);                                                                  \
  }                                                                                                    \
  constexpr Kernels k##NAME{Rhs##NAME, Step##NAME, Interpolate##NAME, Steps##NAME};

TWIP_LANE_KERNELS(Generic, [[gnu::flatten]])
#if defined(__x86_64__) && defined(__GNUC__)
#define TWIP_LANES_X86 1
TWIP_LANE_KERNELS(Avx2, [[gnu::target("avx2"), gnu::flatten]])
TWIP_LANE_KERNELS(Avx512, [[gnu::target("avx512f"), gnu::flatten]])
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

void TorquePlantLanes::SetLane(int i, const ModelConstants& robot, const Input& torques) {
  using KL = ModelConstantsT<LaneScalar>;
  for (std::size_t m = 0; m < ModelConstants::kMembers.size(); ++m)
    (k.*KL::kMembers[m]).set(i, robot.*ModelConstants::kMembers[m]);
  tau.tau1.set(i, torques.tau1);
  tau.tau2.set(i, torques.tau2);
}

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
