// The external loads on a closed loop's plant between two instants: a push on the chassis axis
// and the along-floor gravity of a slope. One implementation for a run integrated on its own
// (loop_run.hpp, K = double) and for runs integrated together in SIMD lanes (batch.cpp,
// K = Lanes), so that both give the same generalized forces to the bit.
#pragma once

#include <array>

#include "twip/model/dynamics.hpp"
#include "twip/numerics/trig.hpp"

namespace twip::sim {

/// The loads' parameters at one instant. A run without a push (or between pushes) has a zero
/// push force, one on flat floor a zero slope_accel; the forces are then zero.
template <class K>
struct PlantLoadsT {
  AppliedForceT<K> push;     ///< the push, frame 1 [N] at d [m] on the chassis axis
  K slope_accel = K(0);      ///< along-floor gravity g_full sin(slope) [m/s^2]
  K slope_direction = K(0);  ///< azimuth towards which the floor rises [rad]
  K m_ch = K(0);             ///< chassis mass the slope pulls at its centre of mass [kg]
  K h = K(0);                ///< chassis centre-of-mass height above the axle [m]
  K m_wheels = K(0);         ///< both wheels' mass, pulled at the axle [kg]

  /// Every member but the push (AppliedForceT::kMembers), for code that copies them one by one
  /// (the lanes of a batch).
  static constexpr std::array kMembers{&PlantLoadsT::slope_accel, &PlantLoadsT::slope_direction,
                                       &PlantLoadsT::m_ch, &PlantLoadsT::h, &PlantLoadsT::m_wheels};
};
using PlantLoads = PlantLoadsT<double>;

/// The slope's pull at state x, frame 1 [N]: on the chassis at its centre of mass and on the
/// wheels at the axle (downhill along-floor gravity, seen from heading theta).
template <class S, class K>
std::array<AppliedForceT<S>, 2> CalcSlopeLoads(const PlantLoadsT<K>& l, const StateT<S>& x) {
  using numerics::SinCos;  // and, by ADL, the one of numerics::Lanes
  const numerics::SinCosT<S> dir = SinCos(S(l.slope_direction - x.theta()));
  return {AppliedForceT<S>{-l.m_ch * l.slope_accel * dir.c, -l.m_ch * l.slope_accel * dir.s, S(0),
                           S(l.h)},
          AppliedForceT<S>{-l.m_wheels * l.slope_accel * dir.c, -l.m_wheels * l.slope_accel * dir.s,
                           S(0), S(0)}};
}

/// Generalized forces of all loads at state x: the push's, then the slope's on the chassis and on
/// the wheels, summed in this order from zero. A zero load adds zeros, which change no sum (x +
/// +-0 = x, and +0 + -0 = +0), so this equals the sum over the active loads alone, to the bit.
template <class S, class K>
GeneralizedForcesT<S> CalcLoadForces(const PlantLoadsT<K>& l, const StateT<S>& x) {
  GeneralizedForcesT<S> q;
  q += CalcGeneralizedForces(x, l.push);
  for (const AppliedForceT<S>& f : CalcSlopeLoads(l, x)) q += CalcGeneralizedForces(x, f);
  return q;
}

}  // namespace twip::sim
