// Dense output: the solution between the ends of an accepted step, for output times and events.
//
// Order. RK4: the cubic Hermite interpolant below, through (x, f) at both step ends
// (interpolation error O(h^4), the same order as RK4's global error). DP54: the 4th-order
// continuous extension of DOPRI5 (DormandPrince54::Interpolate, ode/dopri54.hpp; local
// interpolation error O(h^5), exact for polynomial solutions up to degree 4), one order below the
// step values but at the size of the tolerance. Sampling never alters the step sequence, so
// values on an output grid do not depend on the other grid points.
#pragma once

#include "twip/numerics/ode/types.hpp"

namespace twip::numerics {

/// The cubic Hermite interpolant through (t0, x0, f0) and (t1, x1, f1) at t [s] (exact end values
/// at the ends). X is a Vec<N>, or a fixed-size vector of Lanes (numerics/lanes.hpp).
template <class X>
void HermiteValue(double t0, double t1, const X& x0, const X& f0, const X& x1, const X& f1,
                  double t, X& out) {
  if (t == t1) {
    out = x1;
    return;
  }
  if (t == t0) {
    out = x0;
    return;
  }
  const double h = t1 - t0;
  const double th = (t - t0) / h;
  // (1-th) x0 + th x1 + th (th-1) [(1-2th)(x1-x0) + (th-1) h f0 + th h f1]
  out = (1.0 - th) * x0 + th * x1 +
        (th * (th - 1.0)) * ((1.0 - 2.0 * th) * (x1 - x0) + ((th - 1.0) * h) * f0 + (th * h) * f1);
}

/// HermiteValue of a step whose ends it holds (times [s]).
template <class X>
struct HermiteInterpolant {
  double t0 = 0, t1 = 0;
  X x0, f0, x1, f1;

  void operator()(double t, X& out) const { HermiteValue(t0, t1, x0, f0, x1, f1, t, out); }
};
template <int N>
using HermiteStep = HermiteInterpolant<Vec<N>>;

}  // namespace twip::numerics
