// The robot's dynamics on arrays of states: many robots of one model, evaluated kLaneCount at a
// time in the SIMD lane kernels of twip/sim/batch.hpp (the Python package's array functions).
// Arrays are row-major: n states of 9 components (StateIndex order) and n inputs of 2 wheel
// torques [N m]. Every result equals the scalar function's for that row, bit for bit.
#pragma once

#include <span>

#include "twip/model/dynamics.hpp"

namespace twip::sim {

/// xdot[i] = CalcTimeDerivatives(p, variant, x[i], u[i]) for the n = x.size() / 9 rows (x and
/// xdot 9 n values, u 2 n). Throws std::invalid_argument for sizes that do not match or invalid
/// params (twip::Validate).
void CalcTimeDerivativesMany(const Params& p, Variant variant, std::span<const double> x,
                             std::span<const double> u, std::span<double> xdot);

/// `steps` classic RK4 steps of size h [s] of every row of x (in place) under its held torques
/// u: row i ends where Rk4Step would take it from x[i], step after step (the closed loop's RK4 on
/// the torque plant). Rows that become non-finite stay so; nothing is checked during the steps.
/// Throws std::invalid_argument for sizes that do not match, invalid params, h not finite and
/// positive, or steps < 0.
void Rk4StepsMany(const Params& p, Variant variant, std::span<double> x, std::span<const double> u,
                  double h, long steps);

/// The scalar reference of Rk4StepsMany for one state: `steps` numerics::Rk4Step of
/// CalcTimeDerivatives from x [9 values, in place] under torques u [N m].
void Rk4Steps(const Params& p, Variant variant, State& x, const Input& u, double h, long steps);

}  // namespace twip::sim
