// Transitional: src/io/output.cpp still spells the status twip::sim::OdeStatus, the namespace
// the solvers had before they moved to twip::numerics. Delete this file (and its include in
// twip/numerics/ode.hpp) once src/io says numerics::OdeStatus.
#pragma once

#include "twip/numerics/ode/types.hpp"

namespace twip::sim {
using numerics::OdeStatus;
}  // namespace twip::sim
