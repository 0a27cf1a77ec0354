// The torque-driven plant of the closed loop: the robot's 9 states plus the actuator energy drawn
// as a 10th, under held wheel torques and external generalized forces. One implementation for a
// run integrated on its own (closed_loop.cpp, S = double) and for runs integrated together in
// SIMD lanes (batch.cpp, S = Lanes<W>).
#pragma once

#include <Eigen/Core>

#include "twip/model/dynamics.hpp"

namespace twip::sim {

/// Size of the torque plant's state: StateIndex order, then the energy drawn [J].
inline constexpr int kTorquePlantSize = kStateSize + 1;

template <class S>
using TorquePlantVec = Eigen::Matrix<S, kTorquePlantSize, 1>;

/// dz/dt: CalcTimeDerivatives for the first 9, and the mechanical power the two wheel torques
/// deliver against the chassis, tau1 (phi1' - gamma') + tau2 (phi2' - gamma') [W], for the 10th.
template <class S, class K>
inline void CalcTorquePlantTimeDerivatives(const ModelConstantsT<K>& k, Variant variant,
                                           const InputT<S>& tau, const GeneralizedForcesT<S>& q_ext,
                                           const TorquePlantVec<S>& z, TorquePlantVec<S>& dz) {
  const StateT<S> q = z.template head<kStateSize>();
  const WheelRatesT<S> w = CalcWheelRates(k, q);
  WriteTimeDerivatives(k, variant, q, tau, q_ext, dz.template head<kStateSize>());
  dz[kStateSize] =
      tau.tau1 * (w.phi1_dot - q.gamma_dot()) + tau.tau2 * (w.phi2_dot - q.gamma_dot());
}

}  // namespace twip::sim
