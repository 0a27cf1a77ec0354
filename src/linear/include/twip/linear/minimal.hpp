// Minimal realisation of one input -> output channel: the part of the system that the input
// reaches and the output sees (Kalman decomposition), so its transfer function has the
// cancellations done — the form the papers print (e.g. the appendix's (A45)-(A47) of the
// voltage-driven robot, whose full model has 11 states).
#pragma once

#include "twip/linear/state_space.hpp"

namespace twip::linear {

/// SISO system (A_m, b_m, c_m, d) of the channel `input` -> `output`, restricted to its
/// controllable and observable subspace: orthonormal Krylov (Arnoldi) bases with full
/// re-orthogonalisation, on the balanced system, first of span{b, A b, ...} and then, within it,
/// of span{c^T, A^T c^T, ...}. A direction counts when its residual exceeds
/// `rtol` times the norm of the balanced A (or of b, c for the first vector). The result's state
/// names are "z1", "z2", ...; input and output keep their names and units.
StateSpace MinimalChannel(const StateSpace& sys, int input, int output, double rtol = 1e-9);

}  // namespace twip::linear
