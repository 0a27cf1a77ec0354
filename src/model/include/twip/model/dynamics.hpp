// Equations of motion of the two-wheeled robot and the quantities derived from them.
//
// One implementation of each equation, templated on the scalar type so that the same code serves
// plain doubles and automatic differentiation. Derivation and every symbol: docs/model.md.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <span>
#include <string_view>

#include "twip/model/params.hpp"
#include "twip/model/state.hpp"
#include "twip/numerics/trig.hpp"

namespace twip {

/// Which equations to integrate.
enum class Variant {
  kModified,      ///< complete dynamics: the paper's "modified model" (MM), eqs. (14)/(29)
  kConventional,  ///< the same without m_ch*h*theta_dot*u*sin(gamma) in (14b): the paper's CM
};

/// The names of Variant, in enum order.
inline constexpr std::string_view kVariantNames[] = {"modified", "conventional"};
std::string_view VariantName(Variant v);                     ///< "modified" / "conventional"
std::optional<Variant> ParseVariant(std::string_view name);  ///< inverse of VariantName

/// [model] of a scenario: the variant.
template <class V>
void VisitFields(Variant& variant, V& v) {
  v.Choice({.key = "variant",
            .doc = "equations: the paper's MM (complete) or CM (without "
                   "m_ch h theta' u sin(gamma))",
            .choices = kVariantNames,
            .choice_what = "variant"},
           variant);
}

/// The three independent accelerations (time derivatives of the generalized speeds (17)).
template <class S>
struct AccelerationsT {
  S u_dot;       ///< forward acceleration of the axle midpoint [m/s^2]
  S theta_ddot;  ///< heading acceleration [rad/s^2]
  S gamma_ddot;  ///< pitch acceleration [rad/s^2]
};

/// Wheel spin rates implied by rolling without slip, (8b)-(8c) [rad/s].
template <class S>
struct WheelRatesT {
  S phi1_dot;
  S phi2_dot;
};

/// The constant combinations of the parameters that the equations of motion use (masses and
/// inertias of the mass matrix, 1/r_w, ...), computed once from Params. The equations below take
/// either Params (they build this on the fly; cheap, and what autodiff and one-off callers use)
/// or a ModelConstants built once (what the integrators use in their inner loop). Same values:
/// the Params overloads forward to the ModelConstants ones, so each equation exists once.
template <class K>
struct ModelConstantsT {
  K r_w;       ///< wheel radius [m]
  K inv_r_w;   ///< 1 / r_w [1/m]
  K l;         ///< half track [m]
  K b_axle;    ///< axle friction [N m s/rad]
  K mh;        ///< m_ch h [kg m]
  K mhg;       ///< m_ch h g [N m]
  K m_u;       ///< translational mass m_ch + 2 m_w + 2 (I1w + J_rotor)/r_w^2 [kg]
  K j_g;       ///< pitch inertia about the axle I_yy + m_ch h^2 + 2 J_rotor [kg m^2]
  K b_rotor;   ///< rotor part of the u'/gamma'' coupling, 2 J_rotor / r_w [kg m]
  K d_xz;      ///< I_xx + m_ch h^2 - I_zz [kg m^2]
  K j_t0;      ///< constant heading inertia 2 (I2w + m_w l^2 + (I1w + J_rotor) l^2/r_w^2)
  K j_xh;      ///< I_xx + m_ch h^2 [kg m^2]
  K I_zz;      ///< [kg m^2]
  K l_over_r;  ///< l / r_w [-]

  /// Every member, for code that copies them one by one (the lanes of a batch, sim/batch.hpp).
  static constexpr std::array kMembers{
      &ModelConstantsT::r_w,    &ModelConstantsT::inv_r_w, &ModelConstantsT::l,
      &ModelConstantsT::b_axle, &ModelConstantsT::mh,      &ModelConstantsT::mhg,
      &ModelConstantsT::m_u,    &ModelConstantsT::j_g,     &ModelConstantsT::b_rotor,
      &ModelConstantsT::d_xz,   &ModelConstantsT::j_t0,    &ModelConstantsT::j_xh,
      &ModelConstantsT::I_zz,   &ModelConstantsT::l_over_r};

  ModelConstantsT() = default;
  // One division (1/r_w), so that building it on the fly for one evaluation stays cheap.
  constexpr explicit ModelConstantsT(const Params& p)
      : r_w(p.r_w),
        inv_r_w(1.0 / p.r_w),
        l(p.l),
        b_axle(p.b_axle),
        mh(p.m_ch * p.h),
        mhg(p.m_ch * p.h * p.g),
        m_u(p.m_ch + 2 * p.m_w + 2 * (p.I1w + p.J_rotor) * (inv_r_w * inv_r_w)),
        j_g(p.I_yy + p.m_ch * p.h * p.h + 2 * p.J_rotor),
        b_rotor(2 * p.J_rotor * inv_r_w),
        d_xz(p.I_xx + p.m_ch * p.h * p.h - p.I_zz),
        j_t0(2 *
             (p.I2w + p.m_w * p.l * p.l + (p.I1w + p.J_rotor) * p.l * p.l * (inv_r_w * inv_r_w))),
        j_xh(p.I_xx + p.m_ch * p.h * p.h),
        I_zz(p.I_zz),
        l_over_r(p.l * inv_r_w) {}
};
/// The constants of one robot (K = Lanes<W>: of W robots, sim/batch.hpp).
using ModelConstants = ModelConstantsT<double>;

/// x == 0, for the test that skips a term (lanes.hpp has the all-lanes version).
inline bool AllZero(double x) { return x == 0; }

template <class S, class K>
WheelRatesT<S> CalcWheelRates(const ModelConstantsT<K>& k, const StateT<S>& x) {
  return {(x.u() - k.l * x.theta_dot()) * k.inv_r_w, (x.u() + k.l * x.theta_dot()) * k.inv_r_w};
}
template <class S>
WheelRatesT<S> CalcWheelRates(const Params& p, const StateT<S>& x) {
  return CalcWheelRates(ModelConstants(p), x);
}

/// Net torques that act between each wheel and the chassis: motor torque minus axle friction
/// on the wheel-chassis relative rate [N m].
template <class S, class K>
InputT<S> CalcAxleTorques(const ModelConstantsT<K>& k, const StateT<S>& x, const InputT<S>& in) {
  // Ideal torque sources (b_axle = 0): the torques as given, exactly what the formula below gives,
  // without its long chain of dependent operations on the critical path of every evaluation.
  if (AllZero(k.b_axle)) return in;
  const WheelRatesT<S> w = CalcWheelRates(k, x);
  return {in.tau1 - k.b_axle * (w.phi1_dot - x.gamma_dot()),
          in.tau2 - k.b_axle * (w.phi2_dot - x.gamma_dot())};
}
template <class S>
InputT<S> CalcAxleTorques(const Params& p, const StateT<S>& x, const InputT<S>& in) {
  return CalcAxleTorques(ModelConstants(p), x, in);
}

/// Generalized forces of external loads (pushes, slopes), conjugate to the generalized speeds
/// (u, theta_dot, gamma_dot): they add to the right-hand sides of (14a)-(14c).
template <class S>
struct GeneralizedForcesT {
  S Q_u = S(0);      ///< along the forward speed [N]
  S Q_theta = S(0);  ///< about the heading axis Z1 [N m]
  S Q_gamma = S(0);  ///< about the pitch axis Y1 [N m]
  GeneralizedForcesT& operator+=(const GeneralizedForcesT& o) {
    Q_u += o.Q_u;
    Q_theta += o.Q_theta;
    Q_gamma += o.Q_gamma;
    return *this;
  }
};
using GeneralizedForces = GeneralizedForcesT<double>;

/// An external force on the robot, given in frame 1 (X1 forward, Y1 left, Z1 up) [N], applied at
/// the point of the chassis axis at distance d [m] from the axle midpoint (d = 0: at the axle,
/// d = h: at the chassis centre of mass). A force at the axle acts on the wheel centres.
/// S = double, or Lanes (one force per robot in SIMD lanes).
template <class S>
struct AppliedForceT {
  S Fx = S(0), Fy = S(0), Fz = S(0);  ///< [N], frame 1
  S d = S(0);                         ///< [m] along the chassis axis from the axle

  /// Every member, for code that copies them one by one (the lanes of a batch).
  static constexpr std::array kMembers{&AppliedForceT::Fx, &AppliedForceT::Fy, &AppliedForceT::Fz,
                                       &AppliedForceT::d};
};
using AppliedForce = AppliedForceT<double>;

/// Generalized forces of f: the velocity of its point is (u + d c gamma', d s theta', -d s gamma')
/// in frame 1 (s, c of gamma), so Q_u = Fx, Q_theta = d s Fy, Q_gamma = d (c Fx - s Fz).
template <class S, class F>
GeneralizedForcesT<S> CalcGeneralizedForces(const StateT<S>& x, const AppliedForceT<F>& f) {
  using numerics::SinCos;  // and, by ADL, the one of numerics::Lanes
  const numerics::SinCosT<S> g = SinCos(x.gamma());
  const S& s = g.s;
  const S& c = g.c;
  return {S(f.Fx), f.d * s * f.Fy, f.d * (c * f.Fx - s * f.Fz)};
}

namespace detail {

/// The equations of motion solved for the accelerations, with sin/cos of gamma given (so that
/// CalcTimeDerivatives computes them once). See CalcAccelerations.
template <class S, class K>
AccelerationsT<S> Accelerations(const ModelConstantsT<K>& k, Variant variant, const StateT<S>& x,
                                const InputT<S>& in, const numerics::SinCosT<S>& sc_gamma,
                                const GeneralizedForcesT<S>& q_ext) {
  const S& s = sc_gamma.s;
  const S& c = sc_gamma.c;
  const S& u = x.u();
  const S& td = x.theta_dot();
  const S& gd = x.gamma_dot();
  const InputT<S> t = CalcAxleTorques(k, x, in);
  const S tau = t.tau1 + t.tau2;
  const K& mh = k.mh;

  // Longitudinal/pitch block: [m_u b; b j_g] [u'; gamma''] = [f_u; f_g], det > 0 for any gamma.
  const S b = mh * c - k.b_rotor;
  const S f_u = tau * k.inv_r_w + mh * s * (gd * gd + td * td) + q_ext.Q_u;
  const S f_g = -tau + k.d_xz * s * c * td * td + k.mhg * s + q_ext.Q_gamma;
  const S det = k.m_u * k.j_g - b * b;

  // Heading: decoupled from the block above in the mass matrix.
  const S j_t = k.j_t0 + k.j_xh * s * s + k.I_zz * c * c;
  S f_t = k.l_over_r * (t.tau2 - t.tau1) - 2 * k.d_xz * s * c * td * gd + q_ext.Q_theta;
  if (variant == Variant::kModified) f_t -= mh * s * td * u;

  // One division for the block (the two quotients share 1/det), one for the heading.
  const S inv_det = 1.0 / det;
  return {(k.j_g * f_u - b * f_g) * inv_det, f_t / j_t, (k.m_u * f_g - b * f_u) * inv_det};
}

}  // namespace detail

/// Solves the equations of motion for the accelerations.
///
/// With s = sin(gamma), c = cos(gamma), tau = tau1 + tau2 (after axle friction):
///   (m_ch + 2 m_w + 2 I1w/r_w^2) u' + m_ch h (c gamma'' - s (gamma'^2 + theta'^2)) = tau / r_w
///   (I_yy + m_ch h^2) gamma'' + m_ch h c u' - (I_xx + m_ch h^2 - I_zz) s c theta'^2
///       - m_ch g h s = -tau
///   [2 (I2w + m_w l^2 + I1w l^2/r_w^2) + (I_xx + m_ch h^2) s^2 + I_zz c^2] theta''
///       + 2 (I_xx + m_ch h^2 - I_zz) s c theta' gamma' + [MM only] m_ch h s theta' u
///       = (l/r_w) (tau2 - tau1)
/// These are (14a)-(14c) with the paper's implicit I1w = m_w r_w^2/2 made a free parameter.
/// A reflected rotor inertia J_r = J_rotor adds the kinetic energy
/// 1/2 J_r sum_i (phi_i' - gamma')^2, i.e. 2 J_r/r_w^2 to the u' coefficient, 2 J_r to gamma'',
/// -2 J_r/r_w to both couplings and 2 J_r l^2/r_w^2 to the heading inertia (constant terms, so no
/// velocity terms).
/// External generalized forces q_ext (CalcGeneralizedForces) add to the three right-hand sides.
template <class S, class K>
AccelerationsT<S> CalcAccelerations(const ModelConstantsT<K>& k, Variant variant,
                                    const StateT<S>& x, const InputT<S>& in,
                                    const GeneralizedForcesT<S>& q_ext = GeneralizedForcesT<S>{}) {
  using numerics::SinCos;
  return detail::Accelerations(k, variant, x, in, SinCos(x.gamma()), q_ext);
}
template <class S>
AccelerationsT<S> CalcAccelerations(const Params& p, Variant variant, const StateT<S>& x,
                                    const InputT<S>& in,
                                    const GeneralizedForcesT<S>& q_ext = GeneralizedForcesT<S>{}) {
  return CalcAccelerations(ModelConstants(p), variant, x, in, q_ext);
}

/// Time derivative of the state, x' = f(x, tau): kinematics (x' = u cos theta, y' = u sin theta,
/// rolling constraints (8)) and the accelerations of CalcAccelerations.
///
/// WriteTimeDerivatives writes the same into xd, any writable 9-vector expression (a segment of a
/// longer state), so that a caller with a bigger state does not copy a temporary.
template <class S, class K, class Out>
void WriteTimeDerivatives(const ModelConstantsT<K>& k, Variant variant, const StateT<S>& x,
                          const InputT<S>& in, const GeneralizedForcesT<S>& q_ext, Out&& xd) {
  using numerics::SinCos2;
  const auto [sc_gamma, sc_theta] = SinCos2(x.gamma(), x.theta());  // both in one pass
  const AccelerationsT<S> a = detail::Accelerations(k, variant, x, in, sc_gamma, q_ext);
  const WheelRatesT<S> w = CalcWheelRates(k, x);
  xd[kX] = x.u() * sc_theta.c;
  xd[kY] = x.u() * sc_theta.s;
  xd[kTheta] = x.theta_dot();
  xd[kGamma] = x.gamma_dot();
  xd[kPhi1] = w.phi1_dot;
  xd[kPhi2] = w.phi2_dot;
  xd[kU] = a.u_dot;
  xd[kThetaDot] = a.theta_ddot;
  xd[kGammaDot] = a.gamma_ddot;
}
template <class S, class K>
StateT<S> CalcTimeDerivatives(const ModelConstantsT<K>& k, Variant variant, const StateT<S>& x,
                              const InputT<S>& in,
                              const GeneralizedForcesT<S>& q_ext = GeneralizedForcesT<S>{}) {
  StateT<S> xd{typename StateT<S>::NoInit{}};
  WriteTimeDerivatives(k, variant, x, in, q_ext, xd);
  return xd;
}
template <class S>
StateT<S> CalcTimeDerivatives(const Params& p, Variant variant, const StateT<S>& x,
                              const InputT<S>& in,
                              const GeneralizedForcesT<S>& q_ext = GeneralizedForcesT<S>{}) {
  return CalcTimeDerivatives(ModelConstants(p), variant, x, in, q_ext);
}

/// Mechanical energy as the paper defines it: kinetic energy (11) on the constraint manifold (plus
/// the reflected rotors' 1/2 J_rotor (phi_i' - gamma')^2) and potential energy (12), zero with the
/// chassis hanging straight down [J].
template <class S>
struct EnergyT {
  S kinetic;
  S potential;
  S total() const { return kinetic + potential; }
};

template <class S>
EnergyT<S> CalcEnergy(const Params& p, const StateT<S>& x) {
  using numerics::SinCos;  // and, by ADL, the one of numerics::Lanes
  const numerics::SinCosT<S> g = SinCos(x.gamma());
  const S& s = g.s;
  const S& c = g.c;
  const S& u = x.u();
  const S& td = x.theta_dot();
  const S& gd = x.gamma_dot();
  const WheelRatesT<S> w = CalcWheelRates(p, x);
  const double mh = p.m_ch * p.h;
  const S kinetic =
      0.5 * (p.m_ch + 2 * p.m_w) * u * u +
      0.5 * p.I1w * (w.phi1_dot * w.phi1_dot + w.phi2_dot * w.phi2_dot) +
      (p.I2w + p.m_w * p.l * p.l) * td * td + 0.5 * (p.I_xx + mh * p.h) * s * s * td * td +
      0.5 * (p.I_yy + mh * p.h) * gd * gd + 0.5 * p.I_zz * c * c * td * td + mh * c * gd * u +
      0.5 * p.J_rotor *
          ((w.phi1_dot - gd) * (w.phi1_dot - gd) + (w.phi2_dot - gd) * (w.phi2_dot - gd));
  const S potential = mh * p.g * (c + 1.0);
  return {kinetic, potential};
}

/// Floor reaction on each wheel at its contact point, in frame 1 (X1 forward, Y1 left, Z1 up) [N].
struct ContactForces {
  double N1, N2;    ///< normal forces; negative means the wheel would lift off
  double Fx1, Fx2;  ///< longitudinal traction, from each wheel's spin equation
  double Fy1, Fy2;  ///< lateral forces; only their sum is determined by rigid-body mechanics, it
                    ///< is split in proportion to the normal forces (docs/model.md §5)
  /// Friction coefficient each wheel needs to roll without slipping, |F_horizontal|/N
  /// (infinity where N <= 0).
  double mu1, mu2;
};

/// Contact forces from the Newton-Euler equations of the whole robot, given its state, inputs,
/// external forces `loads` and the accelerations of `variant`.
ContactForces CalcContactForces(const Params& p, Variant variant, const State& x, const Input& in,
                                std::span<const AppliedForce> loads = {});

/// Contact point of each wheel on the floor, inertial frame [m].
struct ContactPoints {
  double x1, y1, x2, y2;
};
ContactPoints CalcContactPoints(const Params& p, const State& x);

/// Height of the farthest chassis point above the floor, r_w + chassis_extent*cos(gamma) [m];
/// the chassis touches the floor where this reaches zero.
inline double CalcChassisClearance(const Params& p, const State& x) {
  return p.r_w + p.chassis_extent * std::cos(x.gamma());
}

}  // namespace twip
