// The voltage-driven plant of the closed loop: the driven state (9 components with L = 0, 11 with
// the armature currents when L > 0) plus the electrical energy drawn as the last, under held motor
// voltages and external generalized forces. One implementation for a run integrated on its own
// (loop_run.hpp, S = double) and for runs integrated together in SIMD lanes (batch.cpp,
// S = Lanes<W>), as torque_plant.hpp for torques.
#pragma once

#include <Eigen/Core>

#include "twip/drive/dc_motor.hpp"

namespace twip::sim {

/// The driven plant's state for driven-state size N (9 or 11): drive::DrivenStateIndex order,
/// then the energy drawn [J].
template <class S, int N>
using DrivenPlantVec = Eigen::Matrix<S, N + 1, 1>;

/// dz/dt: drive::WriteDrivenTimeDerivatives for the first N, and the electrical power the two
/// motors draw, V1 i1 + V2 i2 [W], for the last. v_applied: the voltages within the supply limit
/// (drive::ApplyVoltageLimit) [V].
template <class S, class K, int N>
inline void CalcDrivenPlantTimeDerivatives(const ModelConstantsT<K>& k,
                                           const drive::MotorConstantsT<K>& m, Variant variant,
                                           const drive::VoltageInputT<S>& v_applied,
                                           const GeneralizedForcesT<S>& q_ext,
                                           const DrivenPlantVec<S, N>& z,
                                           DrivenPlantVec<S, N>& dz) {
  const Eigen::Matrix<S, N, 1> x = z.template head<N>();
  const drive::ArmatureT<S> a = drive::CalcArmature(k, m, x, v_applied);
  drive::WriteDrivenTimeDerivatives(k, m, variant, x, a, q_ext, dz.template head<N>());
  dz[N] = a.v.V1 * a.i1 + a.v.V2 * a.i2;
}

}  // namespace twip::sim
