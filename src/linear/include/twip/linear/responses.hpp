// Frequency and time responses of state-space systems: Bode data, step/impulse/initial-condition
// responses by exact discretisation, and step-response characteristics.
#pragma once

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "twip/linear/state_space.hpp"

namespace twip::linear {

/// n points from lo to hi inclusive, equally spaced in log10 (lo and hi are the values themselves,
/// not decades as in MATLAB's logspace). Needs 0 < lo, lo <= hi, n >= 2 (n == 1 gives {lo});
/// the end points are exact.
std::vector<double> LogSpace(double lo, double hi, int n);

/// Bode data of one channel at the frequencies omega [rad/s].
struct Bode {
  std::vector<double> omega;         ///< [rad/s]
  std::vector<double> magnitude;     ///< |G(j omega)| [output unit / input unit]
  std::vector<double> magnitude_db;  ///< 20 log10 |G| [dB]
  std::vector<double> phase_deg;  ///< arg G, unwrapped (continuous), starting in (-180, 180] [deg]
};

/// G(j omega) of input -> output at each omega [rad/s] (any order; the phase is unwrapped along
/// the given sequence, so successive points must be close enough that the true phase changes by
/// less than 180 deg between them).
Bode BodeResponse(const StateSpace& sys, int input, int output, std::span<const double> omega);

/// Sampled response: row k of y and x is time t[k].
struct TimeResponse {
  std::vector<double> t;  ///< t[k] = k dt [s]
  Eigen::MatrixXd y;      ///< rows: times; cols: outputs
  Eigen::MatrixXd x;      ///< rows: times; cols: states
};

/// Unit step on `input` (others zero), x(0) = 0, exact zero-order-hold discretisation (matrix
/// exponential of the augmented matrix [[A,B],[0,0]]*dt), samples at k*dt up to t_end.
///
/// The samples are exact for a step (the input is constant): the only errors are those of the
/// matrix exponential and of the recursion, O(k eps). y includes the feedthrough, y(0) = D e_input.
/// Samples are k = 0 .. floor(t_end/dt + 1e-9); dt > 0, t_end >= 0 [s].
TimeResponse StepResponse(const StateSpace& sys, int input, double t_end, double dt);
/// Unit impulse on `input`: x(0+) = B e_input, then the free response; the D delta term of y is
/// not representable and is left out (y = C x).
TimeResponse ImpulseResponse(const StateSpace& sys, int input, double t_end, double dt);
/// Free response from x(0) = x0 (all inputs zero).
TimeResponse InitialResponse(const StateSpace& sys, const Eigen::VectorXd& x0, double t_end,
                             double dt);

/// Step-response characteristics of one output: final value (if it settles), rise time 10-90 %,
/// settling time (2 %), overshoot %.
///
/// Percentages are of the step's amplitude, final_value - y(0). Rise, settling and peak times
/// are linearly interpolated between samples; the peak itself is the extreme sample, so the
/// overshoot is low by O(dt^2).
struct StepInfo {
  double final_value;        ///< [output unit]
  double rise_time;          ///< first 10 % crossing to first 90 % crossing [s]
  double settling_time;      ///< from then on within 2 % of the amplitude of final_value [s]
  double overshoot_percent;  ///< max(0, peak beyond final_value) [%]
  bool settles;              ///< false: the four numbers above (and the two below) are NaN
  double peak_time = 0;      ///< time of the extreme sample in the step's direction [s]
  double undershoot_percent =
      0;  ///< max(0, excursion opposite to the step), e.g. non-minimum phase [%]
};

/// From a sampled step response. The final value is the last sample, and the response counts as
/// settled when it is within the 2 % band for at least the last 20 % of the record (a record that
/// ends while still moving, e.g. an integrator's ramp or a slow or unstable mode, does not settle;
/// choose t_end several settling times long). A zero step amplitude does not settle.
StepInfo StepCharacteristics(const TimeResponse& r, int output);
/// The same with a known final value (e.g. from DcGain) instead of the last sample.
StepInfo StepCharacteristics(const TimeResponse& r, int output, double final_value);

}  // namespace twip::linear
