// DC motors driving the wheels: motor parameters, their field table, validation and presets, and
// the voltage-driven plant built on twip::CalcTimeDerivatives.
//
// Motor model (appendix A, (A1)-(A4), per motor i = 1 left / wheel 1, 2 right / wheel 2):
//   L di_i/dt = V_i - R i_i - emf_i,   emf_i = k_e (phi_i' - gamma'),   tau_i = n1 K_t i_i
// with k_e = K_e n1 (BackEmfSide::kMotorShaft) or K_e (BackEmfSide::kWheelSide) and V_i clamped to
// [-V_max, V_max]. The gear's reflected rotor inertia n1^2 J_m and the friction f_bw are not here:
// they act on the wheel-chassis relative angle and are Params::J_rotor and Params::b_axle of the
// plant, so the mechanics stay in one place (twip::CalcAccelerations).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "twip/common/fields.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace twip::drive {

/// Where the back-EMF constant K_e is applied.
enum class BackEmfSide {
  /// Physical: the EMF is proportional to the motor shaft speed, emf = K_e n1 (phi_i' - gamma').
  /// With K_t = K_e in SI units the motor converts power without loss or gain.
  kMotorShaft,
  /// As printed in (A1), with theta_m the wheel-chassis angle of (A5): emf = K_e (phi_i' - gamma'),
  /// no n1. This is what reproduces the appendix's transfer functions (A45)-(A47); for n1 != 1
  /// the electrical power K_e theta_m' i is n1 times smaller than the mechanical power
  /// n1 K_t i theta_m' it produces, so the motor is not energy-consistent.
  kWheelSide,
};

std::string_view BackEmfSideName(BackEmfSide side);  ///< "motor_shaft" / "wheel_side"
std::optional<BackEmfSide> ParseBackEmfSide(std::string_view name);  ///< inverse of BackEmfSideName

/// Parameters of one DC motor with its gear; both motors are identical. SI units.
struct MotorParams {
  double L = 0;    ///< armature inductance [H]; 0 = current algebraic (no current states)
  double R = 0;    ///< armature resistance [Ohm]
  double K_t = 0;  ///< torque constant on the motor side [N m/A]; wheel torque is n1 K_t i
  double K_e = 0;  ///< back-EMF constant [V s/rad], applied as `back_emf_side` says
  double n1 = 1;   ///< gear ratio: motor shaft turns per turn of the wheel relative to the chassis
  /// Supply limit [V]: each applied voltage is clamped to [-V_max, V_max]; infinity = none.
  double V_max = std::numeric_limits<double>::infinity();
  BackEmfSide back_emf_side = BackEmfSide::kMotorShaft;
};

/// One row of the motor parameter table (the double-valued fields; `back_emf_side` is parsed
/// with ParseBackEmfSide), for the scenario parser and printing.
struct MotorParamField {
  std::string_view name;
  double MotorParams::*member;
  std::string_view unit;
  std::string_view description;
  bool may_be_zero;      ///< false for fields that must be strictly positive
  bool may_be_infinite;  ///< true only for V_max (infinity = no limit)
};

/// All double-valued motor fields, in a fixed documented order: L, R, K_t, K_e, n1, V_max.
std::span<const MotorParamField> MotorParamFields();

/// Checks each field: not NaN, finite unless the field allows infinity (V_max), R, K_t, K_e, n1,
/// V_max strictly positive, L non-negative. Returns an empty list for a valid set.
std::vector<ParamError> Validate(const MotorParams& m);

/// The names of BackEmfSide, in enum order.
inline constexpr std::string_view kBackEmfSideNames[] = {"motor_shaft", "wheel_side"};

/// The fields for readers and writers (twip/common/fields.hpp): MotorParamFields(), then
/// back_emf_side; their requirements are Validate(const MotorParams&)'s.
template <class V>
void VisitFields(MotorParams& m, V& v) {
  for (const MotorParamField& f : MotorParamFields())
    v.Number({.key = f.name, .unit = f.unit, .doc = f.description, .bound = common::Bound::kAny},
             m.*f.member);
  v.Choice({.key = "back_emf_side",
            .doc = "which side of the gear the back-EMF constant K_e is on",
            .choices = kBackEmfSideNames,
            .choice_what = "back-EMF side"},
           m.back_emf_side);
}

/// A named motor set; its name matches the robot preset (twip::FindPreset) with the mechanics.
struct MotorPreset {
  std::string_view name;
  std::string_view source;
  MotorParams params;
};

std::span<const MotorPreset> MotorPresets();  ///< all built-in motor presets
const MotorPreset* FindMotorPreset(
    std::string_view name);  ///< the preset with this name, or nullptr

// ---- the voltage-driven plant ----

/// The driven state: twip::State (StateIndex 0..8) followed, when L > 0, by the armature currents.
enum DrivenStateIndex : int {
  kI1 = kStateSize,      ///< armature current of motor 1 (left, wheel 1) [A]
  kI2 = kStateSize + 1,  ///< armature current of motor 2 (right, wheel 2) [A]
  kDrivenStateSize = kStateSize + 2
};

/// Names and units of the 11 driven-state components, in DrivenStateIndex order.
inline constexpr std::array<std::string_view, kDrivenStateSize> kDrivenStateNames{
    "x", "y", "theta", "gamma", "phi1", "phi2", "u", "theta_dot", "gamma_dot", "i1", "i2"};
inline constexpr std::array<std::string_view, kDrivenStateSize> kDrivenStateUnits{
    "m", "m", "rad", "rad", "rad", "rad", "m/s", "rad/s", "rad/s", "A", "A"};

/// Dimension of the driven state for these motors: 11 with inductance (currents are states), 9
/// without (currents algebraic).
inline int DrivenStateSize(const MotorParams& m) {
  return m.L > 0 ? int{kDrivenStateSize} : int{kStateSize};
}

/// Motor terminal voltages [V]: V1 on motor 1 (left, wheel 1), V2 on motor 2 (right, wheel 2),
/// each positive when it drives its wheel forward relative to the chassis.
template <class S>
struct VoltageInputT {
  S V1 = 0;
  S V2 = 0;
};
using VoltageInput = VoltageInputT<double>;

/// The electrical side of both motors at one instant.
template <class S>
struct ArmatureT {
  VoltageInputT<S> v;  ///< applied voltages after clamping to +-V_max [V]
  S emf1, emf2;        ///< back-EMF [V]
  S i1, i2;            ///< armature currents [A]
};

namespace detail {
template <class S>
S Clamp(const S& v, double limit) {
  // Strict comparisons: at exactly +-limit the unsaturated branch (derivative 1) is taken.
  if (v > limit) return S(limit);
  if (v < -limit) return S(-limit);
  return v;
}

template <int N>
void CheckStateSize(const MotorParams& m) {
  static_assert(N == kStateSize || N == kDrivenStateSize,
                "the driven state has 9 or 11 components");
  if ((N == kDrivenStateSize) != (m.L > 0))
    throw std::invalid_argument(m.L > 0 ? "driven plant: L > 0 needs the 11-component state"
                                        : "driven plant: L = 0 needs the 9-component state");
}
}  // namespace detail

/// The motor constants of the driven plant's equations: one motor set (K = double), or one per
/// robot in SIMD lanes (K = Lanes, sim/batch.hpp). Built from MotorParams; the voltage limit is
/// not here (ApplyVoltageLimit acts on the input).
template <class K>
struct MotorConstantsT {
  K L;               ///< armature inductance [H]
  K R;               ///< armature resistance [Ohm]
  K k_e;             ///< back-EMF per wheel-chassis rate: K_e n1 or K_e (`back_emf_side`) [V s/rad]
  K torque_per_amp;  ///< wheel torque per armature current, n1 K_t [N m/A]

  /// Every member, for code that copies them one by one (the lanes of a batch).
  static constexpr std::array kMembers{&MotorConstantsT::L, &MotorConstantsT::R,
                                       &MotorConstantsT::k_e, &MotorConstantsT::torque_per_amp};

  MotorConstantsT() = default;
  explicit MotorConstantsT(const MotorParams& m)
      : L(m.L),
        R(m.R),
        k_e(m.back_emf_side == BackEmfSide::kMotorShaft ? m.K_e * m.n1 : m.K_e),
        torque_per_amp(m.n1 * m.K_t) {}
};
using MotorConstants = MotorConstantsT<double>;

/// The voltages as applied: each clamped to [-V_max, V_max] [V].
template <class S>
VoltageInputT<S> ApplyVoltageLimit(const MotorParams& m, const VoltageInputT<S>& v) {
  return {detail::Clamp(v.V1, m.V_max), detail::Clamp(v.V2, m.V_max)};
}

/// Back-EMF and currents at driven state x (N = 9 or 11, matching L) under the applied voltages
/// v_applied (ApplyVoltageLimit) [V]. With N = 11 the currents are x[kI1], x[kI2]; with N = 9
/// they are algebraic, i = (V - emf) / R. The caller matches N with L (the overload on Params and
/// MotorParams below checks).
template <class S, class K, int N>
ArmatureT<S> CalcArmature(const ModelConstantsT<K>& k, const MotorConstantsT<K>& m,
                          const Eigen::Matrix<S, N, 1>& x, const VoltageInputT<S>& v_applied) {
  static_assert(N == kStateSize || N == kDrivenStateSize,
                "the driven state has 9 or 11 components");
  const StateT<S> q = x.template head<kStateSize>();
  const WheelRatesT<S> w = CalcWheelRates(k, q);
  ArmatureT<S> a;
  a.v = v_applied;
  a.emf1 = m.k_e * (w.phi1_dot - q.gamma_dot());
  a.emf2 = m.k_e * (w.phi2_dot - q.gamma_dot());
  if constexpr (N == kDrivenStateSize) {
    a.i1 = x[kI1];
    a.i2 = x[kI2];
  } else {
    a.i1 = (a.v.V1 - a.emf1) / m.R;
    a.i2 = (a.v.V2 - a.emf2) / m.R;
  }
  return a;
}

/// Voltages (clamped to +-V_max), back-EMF and currents at driven state x (N =
/// DrivenStateSize(m)) under terminal voltages v [V]. Throws std::invalid_argument if N does not
/// match L.
template <class S, int N>
ArmatureT<S> CalcArmature(const Params& p, const MotorParams& m, const Eigen::Matrix<S, N, 1>& x,
                          const VoltageInputT<S>& v) {
  detail::CheckStateSize<N>(m);
  return CalcArmature(ModelConstants(p), MotorConstants(m), x, ApplyVoltageLimit(m, v));
}

/// Motor torques on the wheels, tau_i = n1 K_t i_i [N m] (before the plant's axle friction).
template <class S, class K>
InputT<S> CalcMotorTorques(const MotorConstantsT<K>& m, const ArmatureT<S>& a) {
  return {m.torque_per_amp * a.i1, m.torque_per_amp * a.i2};
}
template <class S>
InputT<S> CalcMotorTorques(const MotorParams& m, const ArmatureT<S>& a) {
  return CalcMotorTorques(MotorConstants(m), a);
}

/// Writes the time derivative of the driven state x (N = 9 or 11) into xd (any writable N-vector
/// expression) given its armature a = CalcArmature(k, m, x, v_applied): the mechanics of
/// twip::WriteTimeDerivatives driven by the motor torques, and for N = 11 the current rates
/// di_i/dt = (V_i - R i_i - emf_i) / L [A/s].
template <class S, class K, int N, class Out>
void WriteDrivenTimeDerivatives(const ModelConstantsT<K>& k, const MotorConstantsT<K>& m,
                                Variant variant, const Eigen::Matrix<S, N, 1>& x,
                                const ArmatureT<S>& a, const GeneralizedForcesT<S>& q_ext,
                                Out&& xd) {
  const StateT<S> q = x.template head<kStateSize>();
  WriteTimeDerivatives(k, variant, q, CalcMotorTorques(m, a), q_ext,
                       xd.template head<kStateSize>());
  if constexpr (N == kDrivenStateSize) {
    xd[kI1] = (a.v.V1 - m.R * a.i1 - a.emf1) / m.L;
    xd[kI2] = (a.v.V2 - m.R * a.i2 - a.emf2) / m.L;
  }
}

/// Time derivative of the driven state x (N = DrivenStateSize(m): 11 with L > 0, 9 with L = 0)
/// under terminal voltages v [V]: the mechanics of twip::CalcTimeDerivatives driven by the motor
/// torques, and for L > 0 the current rates di_i/dt = (V_i - R i_i - emf_i) / L [A/s].
/// One template for both cases (the state size is the template parameter N) so that callers such
/// as the ODE solver and the autodiff linearisation work on fixed-size vectors without dead
/// current states. Throws std::invalid_argument if N does not match L.
template <class S, int N>
Eigen::Matrix<S, N, 1> CalcDrivenTimeDerivatives(const Params& p, const MotorParams& m,
                                                 Variant variant, const Eigen::Matrix<S, N, 1>& x,
                                                 const VoltageInputT<S>& v,
                                                 const GeneralizedForcesT<S>& q_ext = {}) {
  detail::CheckStateSize<N>(m);
  const ModelConstants k(p);
  const MotorConstants mc(m);
  const ArmatureT<S> a = CalcArmature(k, mc, x, ApplyVoltageLimit(m, v));
  Eigen::Matrix<S, N, 1> xd;
  WriteDrivenTimeDerivatives(k, mc, variant, x, a, q_ext, xd);
  return xd;
}

/// Voltages that make the motors deliver wheel torques `tau` [N m] at state x in steady current
/// (the inductance ignored): V_i = R tau_i / (n1 K_t) + emf_i(x), before clamping [V]. The static
/// inverse of (A1)-(A2) with which torque-designed controllers drive a voltage-driven robot.
inline VoltageInput CalcVoltageForTorque(const Params& p, const MotorParams& m, const State& x,
                                         const Input& tau) {
  MotorParams no_l = m;
  no_l.L = 0;
  const ArmatureT<double> a =
      CalcArmature<double, kStateSize>(p, no_l, x, VoltageInput{});  // for the back-EMF only
  return {m.R * tau.tau1 / (m.n1 * m.K_t) + a.emf1, m.R * tau.tau2 / (m.n1 * m.K_t) + a.emf2};
}

/// What each motor does at one instant (index 1 = left motor / wheel 1, 2 = right / wheel 2).
struct MotorOutputs {
  double V1, V2;          ///< applied voltages after clamping [V]
  double i1, i2;          ///< armature currents [A]
  double omega1, omega2;  ///< motor shaft speeds n1 (phi_i' - gamma') [rad/s]
  double tau1, tau2;      ///< motor torques on the wheels n1 K_t i_i [N m]
  double P1, P2;          ///< electrical input power V_i i_i [W] (negative: regenerating)
};

/// The larger magnitude of the two voltages [V] and of the two currents [A].
inline double PeakVoltage(const MotorOutputs& o) {
  return std::max(std::abs(o.V1), std::abs(o.V2));
}
inline double PeakCurrent(const MotorOutputs& o) {
  return std::max(std::abs(o.i1), std::abs(o.i2));
}

/// Motor outputs at driven state x (N = DrivenStateSize(m)) under voltages v [V].
template <int N>
MotorOutputs CalcMotorOutputs(const Params& p, const MotorParams& m,
                              const Eigen::Matrix<double, N, 1>& x, const VoltageInput& v) {
  const ArmatureT<double> a = CalcArmature(p, m, x, v);
  const InputT<double> tau = CalcMotorTorques(m, a);
  const WheelRatesT<double> w = CalcWheelRates(p, State(x.template head<kStateSize>()));
  const double gd = x[kGammaDot];
  return {a.v.V1,
          a.v.V2,
          a.i1,
          a.i2,
          m.n1 * (w.phi1_dot - gd),
          m.n1 * (w.phi2_dot - gd),
          tau.tau1,
          tau.tau2,
          a.v.V1 * a.i1,
          a.v.V2 * a.i2};
}

/// The same for a dynamic-size state (9 or 11 components, matching L); throws
/// std::invalid_argument for any other size.
MotorOutputs CalcMotorOutputs(const Params& p, const MotorParams& m, const Eigen::VectorXd& x,
                              const VoltageInput& v);

}  // namespace twip::drive
