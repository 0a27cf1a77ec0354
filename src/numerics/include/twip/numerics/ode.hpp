// Generic ODE integration: classic RK4 (fixed step) and Dormand-Prince 5(4) (adaptive), with
// dense output, zero-crossing events and breakpoints at discontinuities of the right-hand side.
// One include for SolveOde and everything it takes and returns; the pieces, one concern each:
//   ode/types.hpp         Vec, OdeOptions, OdeStats, OdeEvent, OdeResult, OdeStatus
//   ode/rk4.hpp           the RK4 step and the rules of an RK4 solve (shared with sim's lanes)
//   ode/dopri54.hpp       the Dormand-Prince 5(4) stepper and its tolerance semantics
//   ode/dense_output.hpp  the Hermite interpolant of RK4 steps; the order of both dense outputs
//   ode/events.hpp        StepSampler: output times and events on accepted steps
//   ode/solve.hpp         SolveOde, dispatching to detail::SolveRk4 and detail::SolveDopri54
//   fpu.hpp               ScopedFlushDenormals, which SolveOde holds for the whole solve
//
// Header-only and allocation-free inside a step: states are fixed-size Eigen vectors and the
// right-hand side is a template callable f(double t, const Vec<N>& x, Vec<N>& dxdt), so the
// compiler can inline it. Only the cold paths (events, the result) use std::function/std::vector.
// Nothing here knows about the robot; time is in whatever unit f uses (the robot uses [s]).
#pragma once

#include "twip/numerics/fpu.hpp"
#include "twip/numerics/ode/solve.hpp"
