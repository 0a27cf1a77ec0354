// Runs integrated together, one per SIMD lane: the plant of kLaneCount robots stepped by one RK4
// step, every lane bit for bit the step the scalar code takes for that lane's robot.
//
// The plants are the closed loop's: torques (TorquePlantLanes) or motor voltages, without or
// with the armature currents as states (DrivenPlantLanes<9>, DrivenPlantLanes<11>), each lane
// under its own loads (a push, a slope: sim/plant_loads.hpp) or none. The kernels
// are the scalar ones (CalcTorquePlantTimeDerivatives, CalcDrivenPlantTimeDerivatives,
// numerics::Rk4StepWithSlope) instantiated for Lanes and compiled three times: for AVX-512 (the 8
// lanes in one register), for AVX2 (stepped as 2 groups of 4 lanes) and for the x86-64 baseline
// (4 groups of 2); the best one the CPU has is chosen at run time (no -march=native needed, and
// the binary still runs on a CPU without AVX). The closed loop's lane driver is
// SimulateClosedLoopLanes (closed_loop.hpp).
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "twip/numerics/lanes.hpp"
#include "twip/numerics/ode/dense_output.hpp"
#include "twip/sim/driven_plant.hpp"
#include "twip/sim/plant_loads.hpp"
#include "twip/sim/torque_plant.hpp"

namespace twip::sim {

/// Robots per batch: one AVX-512 register of doubles.
inline constexpr int kLaneCount = 8;
using LaneScalar = numerics::Lanes<kLaneCount>;
/// A plant state of kLaneCount robots (M components).
template <int M>
using LaneVecT = Eigen::Matrix<LaneScalar, M, 1>;
using LaneVec = TorquePlantVec<LaneScalar>;

/// Lane i of every member of a constants struct of lanes (ModelConstantsT, drive::MotorConstantsT,
/// PlantLoadsT, AppliedForceT) from the same struct of one robot.
template <template <class> class T, class L>
inline void SetLaneMembers(T<L>& lanes, int i, const T<double>& one) {
  for (std::size_t j = 0; j < T<double>::kMembers.size(); ++j)
    (lanes.*T<L>::kMembers[j]).set(i, one.*T<double>::kMembers[j]);
}

/// The loads of L::kWidth robots (sim::PlantLoadsT, zero where a lane has none), and whether any
/// lane has one: without, the kernels skip the loads' forces (they would add zeros).
template <class L>
struct LaneLoadsT {
  PlantLoadsT<L> loads;
  bool any = false;

  /// Lane i's loads.
  void Set(int i, const PlantLoads& l) {
    SetLaneMembers(loads, i, l);
    SetLaneMembers(loads.push, i, l.push);
  }
};

/// The torque plant of L::kWidth robots: each lane's constants, held torques and loads, one
/// variant.
template <class L>
struct TorquePlantLanesT {
  static constexpr int kN = kStateSize;           ///< the mechanical state's size
  static constexpr int kSize = kTorquePlantSize;  ///< the plant state's size
  using Vec = TorquePlantVec<L>;
  template <class L2>
  using Rebind = TorquePlantLanesT<L2>;  ///< the same plant on other lanes

  ModelConstantsT<L> k;
  Variant variant = Variant::kModified;
  InputT<L> tau;
  LaneLoadsT<L> loads;

  /// Sets lane i to robot k with held torques tau [N m].
  void SetLane(int i, const ModelConstants& robot, const Input& torques) {
    SetLaneMembers(k, i, robot);
    SetInput(i, torques);
  }
  /// Lane i's held torques [N m].
  void SetInput(int i, const Input& torques) {
    tau.tau1.set(i, torques.tau1);
    tau.tau2.set(i, torques.tau2);
  }
};
/// The plants of kLaneCount robots (the kernels may step them in narrower groups, bit for bit
/// the same).
using TorquePlantLanes = TorquePlantLanesT<LaneScalar>;

/// The voltage-driven plant of L::kWidth robots, driven-state size N (9: currents algebraic,
/// L = 0; 11: currents as states, L > 0): each lane's robot and motor constants, applied
/// voltages (within the supply limit) and loads, one variant.
template <class L, int N>
struct DrivenPlantLanesT {
  static_assert(N == kStateSize || N == drive::kDrivenStateSize);
  static constexpr int kN = N;
  static constexpr int kSize = N + 1;
  using Vec = DrivenPlantVec<L, N>;
  template <class L2>
  using Rebind = DrivenPlantLanesT<L2, N>;

  ModelConstantsT<L> k;
  drive::MotorConstantsT<L> m;
  Variant variant = Variant::kModified;
  drive::VoltageInputT<L> v;
  LaneLoadsT<L> loads;

  /// Sets lane i to robot k, motors `motor` and applied voltages v_applied [V].
  void SetLane(int i, const ModelConstants& robot, const drive::MotorConstants& motor,
               const drive::VoltageInput& v_applied) {
    SetLaneMembers(k, i, robot);
    SetLaneMembers(m, i, motor);
    SetInput(i, v_applied);
  }
  /// Lane i's applied voltages [V].
  void SetInput(int i, const drive::VoltageInput& v_applied) {
    v.V1.set(i, v_applied.V1);
    v.V2.set(i, v_applied.V2);
  }
};
template <int N>
using DrivenPlantLanes = DrivenPlantLanesT<LaneScalar, N>;

/// Lane i of v, and the reverse (inline: the lane driver calls them for every lane of every
/// segment).
template <int M>
inline Eigen::Matrix<double, M, 1> GetLane(const LaneVecT<M>& v, int i) {
  Eigen::Matrix<double, M, 1> x;
  for (int j = 0; j < M; ++j) x[j] = v[j][i];
  return x;
}
template <int M>
inline void SetLane(LaneVecT<M>& v, int i, const Eigen::Matrix<double, M, 1>& x) {
  for (int j = 0; j < M; ++j) v[j].set(i, x[j]);
}

/// Lane i is 0 if every component of lane i of v is finite, NaN otherwise (v - v is 0 for finite
/// v and NaN for inf/NaN; a sum keeps any NaN).
template <class L, int M>
inline L NonFinite(const Eigen::Matrix<L, M, 1>& v) {
  L bad = 0.0;
  for (int j = 0; j < M; ++j) bad += v[j] - v[j];
  return bad;
}

/// dz/dt of every lane (the plant's time derivatives under its loads).
void CalcPlantLanes(const TorquePlantLanes& plant, const LaneVec& z, LaneVec& dz);
void CalcPlantLanes(const DrivenPlantLanes<kStateSize>& plant, const LaneVecT<kStateSize + 1>& z,
                    LaneVecT<kStateSize + 1>& dz);
void CalcPlantLanes(const DrivenPlantLanes<drive::kDrivenStateSize>& plant,
                    const LaneVecT<drive::kDrivenStateSize + 1>& z,
                    LaneVecT<drive::kDrivenStateSize + 1>& dz);

/// One RK4 step of size h [s] from x with first stage k1 = f(x), and f at the new point:
/// numerics::Rk4StepWithSlope for every lane (the plants do not depend on t). Lane i of
/// `non_finite` is 0 if x_out and f_out are finite in lane i, NaN otherwise.
void Rk4StepPlantLanes(const TorquePlantLanes& plant, const LaneVec& x, const LaneVec& k1, double h,
                       LaneVec& x_out, LaneVec& f_out, LaneScalar& non_finite);
void Rk4StepPlantLanes(const DrivenPlantLanes<kStateSize>& plant, const LaneVecT<kStateSize + 1>& x,
                       const LaneVecT<kStateSize + 1>& k1, double h,
                       LaneVecT<kStateSize + 1>& x_out, LaneVecT<kStateSize + 1>& f_out,
                       LaneScalar& non_finite);
void Rk4StepPlantLanes(const DrivenPlantLanes<drive::kDrivenStateSize>& plant,
                       const LaneVecT<drive::kDrivenStateSize + 1>& x,
                       const LaneVecT<drive::kDrivenStateSize + 1>& k1, double h,
                       LaneVecT<drive::kDrivenStateSize + 1>& x_out,
                       LaneVecT<drive::kDrivenStateSize + 1>& f_out, LaneScalar& non_finite);

/// A run of steps of a lane segment (the closed loop's lane driver): step k ends where
/// numerics::NextRk4StepEnd(t0, k, h, t1) says, as in SolveOde's RK4.
struct LaneStepPlan {
  double t0 = 0, h = 0, t1 = 0;          ///< the segment [s]
  long k = 0;                            ///< the first step to take
  double t = 0;                          ///< its start (t_k, exactly as the caller has it) [s]
  double watch_t = 0;                    ///< hand back the step that reaches this time [s]
  std::array<bool, kLaneCount> watch{};  ///< lanes whose pitch and finiteness are watched
  LaneScalar pitch_bound = 0.0;  ///< hand back a step that ends with !(|pitch| < bound) [rad]
};

/// What Rk4StepsPlantLanes did: `quiet_steps` steps that needed no look (their sizes
/// between smallest and largest), then the step from t to t_new, the k-th, which ends at t1
/// (`landed`), reaches watch_t, or leaves a watched lane non-finite (`non_finite` as in
/// Rk4StepPlantLanes) or at or beyond its pitch bound.
struct LaneSteps {
  long quiet_steps = 0;
  double smallest = std::numeric_limits<double>::infinity(), largest = 0;  ///< [s]
  long k = 0;
  double t = 0, t_new = 0;  ///< [s]
  bool landed = false;
  LaneScalar non_finite = 0.0;
};

/// Rk4StepPlantLanes from xb[cur], fb[cur] (the state and f at plan.t), step after step, each
/// one's end written to the other buffer and cur switched to it, until a step needs the caller's
/// look (LaneSteps). The same steps, to the bit, as one Rk4StepPlantLanes call per step, in one
/// call of the kernel; but the step that lands on t1 leaves out the end slope (fb[cur] is then
/// stale and `non_finite` is the state's only), as SolveOde's last step does: the caller computes
/// it (CalcPlantLanes) if an output time or event inside that step needs the dense output.
LaneSteps Rk4StepsPlantLanes(const TorquePlantLanes& plant, const LaneStepPlan& plan,
                             std::array<LaneVec, 2>& xb, std::array<LaneVec, 2>& fb, int& cur);
LaneSteps Rk4StepsPlantLanes(const DrivenPlantLanes<kStateSize>& plant, const LaneStepPlan& plan,
                             std::array<LaneVecT<kStateSize + 1>, 2>& xb,
                             std::array<LaneVecT<kStateSize + 1>, 2>& fb, int& cur);
LaneSteps Rk4StepsPlantLanes(const DrivenPlantLanes<drive::kDrivenStateSize>& plant,
                             const LaneStepPlan& plan,
                             std::array<LaneVecT<drive::kDrivenStateSize + 1>, 2>& xb,
                             std::array<LaneVecT<drive::kDrivenStateSize + 1>, 2>& fb, int& cur);

/// The step's cubic Hermite interpolant (numerics::HermiteInterpolant) at t in [step.t0, step.t1],
/// every lane.
void InterpolateLanes(const numerics::HermiteInterpolant<LaneVec>& step, double t, LaneVec& out);
void InterpolateLanes(
    const numerics::HermiteInterpolant<LaneVecT<drive::kDrivenStateSize + 1>>& step, double t,
    LaneVecT<drive::kDrivenStateSize + 1>& out);

/// Instruction sets the lane kernels are compiled for.
enum class LaneIsa { kGeneric, kAvx2, kAvx512 };
std::string_view LaneIsaName(LaneIsa isa);  ///< "generic", "avx2", "avx512"
std::optional<LaneIsa> ParseLaneIsa(std::string_view name);
/// Whether this CPU can run the kernels compiled for isa.
bool LaneIsaSupported(LaneIsa isa);
/// The kernels in use: the best supported one, unless the environment variable TWIP_LANE_ISA
/// names another supported one (generic, avx2, avx512) or SetLaneIsa chose.
LaneIsa ActiveLaneIsa();
/// Chooses the kernels (tests and benchmarks compare them); throws std::invalid_argument if the
/// CPU cannot run them. Not thread-safe against running kernels.
void SetLaneIsa(LaneIsa isa);

}  // namespace twip::sim
