// Open-loop inputs as functions of time: two channels (wheel 1 / left, wheel 2 / right), each
// constant, a step, or a sampled series. What the channels carry (wheel torques or motor
// voltages) is the InputQuantity that goes with the signal.
#pragma once

#include <vector>

#include "twip/model/input.hpp"

namespace twip::sim {

/// A two-channel signal of time t [s]; values in the unit of its quantity (N*m or V).
///
/// A plain value: the scenario parser fills it, the simulator only calls At() and Breakpoints().
struct InputSignal {
  enum class Kind { kConstant, kStep, kSeries } kind = Kind::kConstant;
  double value1 = 0, value2 = 0;    ///< constant value, or the value from t_step on
  double before1 = 0, before2 = 0;  ///< step: value before t_step
  double t_step = 0;                ///< step: time of the step [s]
  /// Series: sample times [s] (strictly increasing, not empty) and the channel values there.
  std::vector<double> times, series1, series2;
  /// Series: zero-order hold (each sample holds until the next) instead of linear
  /// interpolation. Either way, outside [times.front(), times.back()] the end values are held.
  bool hold = false;

  /// Values at time t [s]. Constant time per call for constant/step, O(log n) for a series
  /// (binary search); never allocates, so it is safe in the integrator's inner loop.
  /// A step takes its new value at t == t_step; a held series takes sample i at t == times[i].
  InputValues At(double t) const;

  /// Times in the open interval (t0, t1) [s], ascending, where the signal is not smooth: the step
  /// time, or every sample time of a series (a kink for linear, a jump for hold). Integrators
  /// should end a step on each so that error control never straddles a discontinuity.
  std::vector<double> Breakpoints(double t0, double t1) const;

  /// Total time within [t0, t1] [s] during which |ch1| > limit or |ch2| > limit (limit in the
  /// signal's unit; e.g. how long a voltage command is clamped to V_max). Exact up to rounding:
  /// between breakpoints every kind is affine in t, so the crossings are solved for, not sampled.
  /// 0 for an infinite limit or t1 <= t0.
  double TimeBeyond(double limit, double t0, double t1) const;
};

}  // namespace twip::sim
