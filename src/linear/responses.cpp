#include "twip/linear/responses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "checks.hpp"

namespace twip::linear {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using detail::Fail;
void CheckInput(const StateSpace& sys, int input) {
  sys.Validate();
  if (input < 0 || input >= sys.inputs()) {
    Fail("input index " + std::to_string(input) + " out of range [0, " +
         std::to_string(sys.inputs()) + ")");
  }
}

// Number of samples k = 0..K with K = floor(t_end/dt) (+1e-9 so that t_end = K dt is kept
// despite the rounding of t_end/dt).
int SampleCount(double t_end, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) Fail("time step dt must be finite and > 0");
  if (!(t_end >= 0) || !std::isfinite(t_end)) Fail("t_end must be finite and >= 0");
  const double k = std::floor(t_end / dt + 1e-9);
  if (k >= 1e8) Fail("t_end/dt gives more than 1e8 samples");
  return static_cast<int>(k) + 1;
}

MatrixXd Expm(const MatrixXd& M) { return M.size() == 0 ? M : MatrixXd(M.exp()); }

// x_{k+1} = Ad x_k + bd, y_k = C x_k + feed; bd and feed are constant.
TimeResponse Propagate(const StateSpace& sys, const MatrixXd& Ad, const VectorXd& bd, VectorXd x,
                       const VectorXd& feed, int samples, double dt) {
  TimeResponse r;
  r.t.resize(static_cast<std::size_t>(samples));
  r.x.resize(samples, sys.states());
  r.y.resize(samples, sys.outputs());
  for (int k = 0; k < samples; ++k) {
    r.t[static_cast<std::size_t>(k)] = k * dt;  // not accumulated, so no drift in t
    r.x.row(k) = x.transpose();
    r.y.row(k) = (sys.C * x + feed).transpose();
    x = Ad * x + bd;
  }
  return r;
}

// First time z crosses `level` upwards, linearly interpolated; z(0) = 0 < level.
double Crossing(const std::vector<double>& t, const std::vector<double>& z, double level) {
  for (std::size_t k = 1; k < z.size(); ++k) {
    if (z[k] >= level) return t[k - 1] + (t[k] - t[k - 1]) * (level - z[k - 1]) / (z[k] - z[k - 1]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

StepInfo Characteristics(const TimeResponse& r, int output, double yf) {
  if (output < 0 || output >= r.y.cols()) Fail("StepCharacteristics: output index out of range");
  const auto n = static_cast<std::size_t>(r.y.rows());
  if (n < 2 || r.t.size() != n)
    Fail("StepCharacteristics: need at least 2 samples and one time per row");
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const StepInfo unsettled{kNaN, kNaN, kNaN, kNaN, false, kNaN, kNaN};

  const auto e = [&](std::size_t k) { return r.y(static_cast<Eigen::Index>(k), output); };
  const double y0 = e(0);
  const double span = yf - y0;
  if (!std::isfinite(span) || span == 0) return unsettled;
  const double band = 0.02 * std::abs(span);

  // Settling: the last sample outside the band, then interpolate the band crossing after it.
  std::size_t last_out = n;  // n: none
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(e(k) - yf) > band) last_out = k;
  }
  double ts = r.t[0];
  if (last_out == n - 1) return unsettled;
  if (last_out < n) {
    const double e0 = std::abs(e(last_out) - yf) - band;      // > 0
    const double e1 = std::abs(e(last_out + 1) - yf) - band;  // <= 0
    ts = r.t[last_out] + (r.t[last_out + 1] - r.t[last_out]) * e0 / (e0 - e1);
  }
  if (ts > r.t[0] + 0.8 * (r.t[n - 1] - r.t[0])) return unsettled;

  std::vector<double> z(n);  // normalised: 0 at the start, 1 at the final value
  for (std::size_t k = 0; k < n; ++k) z[k] = (e(k) - y0) / span;
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  StepInfo info;
  info.final_value = yf;
  info.rise_time = Crossing(r.t, z, 0.9) - Crossing(r.t, z, 0.1);
  info.settling_time = ts;
  info.overshoot_percent = 100 * std::max(0.0, *hi - 1);
  info.settles = true;
  info.peak_time = r.t[static_cast<std::size_t>(hi - z.begin())];
  info.undershoot_percent = 100 * std::max(0.0, -*lo);
  return info;
}

}  // namespace

std::vector<double> LogSpace(double lo, double hi, int n) {
  if (!(lo > 0) || !(hi >= lo) || !std::isfinite(hi)) Fail("LogSpace: needs 0 < lo <= hi < inf");
  if (n < 1) Fail("LogSpace: n must be >= 1");
  if (n == 1) return {lo};
  const double a = std::log10(lo);
  const double b = std::log10(hi);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    v[static_cast<std::size_t>(i)] = std::pow(10.0, a + (b - a) * i / (n - 1));
  v.front() = lo;
  v.back() = hi;
  return v;
}

Bode BodeResponse(const StateSpace& sys, int input, int output, std::span<const double> omega) {
  CheckInput(sys, input);
  if (output < 0 || output >= sys.outputs()) {
    Fail("output index " + std::to_string(output) + " out of range [0, " +
         std::to_string(sys.outputs()) + ")");
  }
  const Eigen::VectorXcd b = sys.B.col(input).cast<Complex>();
  const Eigen::RowVectorXcd c = sys.C.row(output).cast<Complex>();
  const double d = sys.D(output, input);
  Bode bode;
  double prev_raw = 0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const double w = omega[k];
    if (!std::isfinite(w)) Fail("BodeResponse: frequencies must be finite");
    Complex g = d;
    if (sys.states() > 0) {
      Eigen::MatrixXcd M = -sys.A.cast<Complex>();
      M.diagonal().array() += Complex(0, w);
      g += (c * M.partialPivLu().solve(b)).value();
    }
    double raw = std::arg(g) * 180 / std::numbers::pi;  // (-180, 180] except -180 for -1-0i
    if (raw <= -180) raw += 360;
    double phase = raw;
    if (k > 0) {
      // Continue from the previous point by the principal difference.
      double delta = raw - prev_raw;
      if (delta > 180) delta -= 360;
      if (delta <= -180) delta += 360;
      phase = bode.phase_deg.back() + delta;
    }
    prev_raw = raw;
    bode.omega.push_back(w);
    bode.magnitude.push_back(std::abs(g));
    bode.magnitude_db.push_back(20 * std::log10(std::abs(g)));
    bode.phase_deg.push_back(phase);
  }
  return bode;
}

TimeResponse StepResponse(const StateSpace& sys, int input, double t_end, double dt) {
  CheckInput(sys, input);
  const int samples = SampleCount(t_end, dt);
  const Eigen::Index n = sys.states();
  // exp([[A, b], [0, 0]] dt) = [[Ad, bd], [0, 1]] with Ad = e^(A dt), bd = int_0^dt e^(A s) ds b.
  MatrixXd M = MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = sys.A * dt;
  M.topRightCorner(n, 1) = sys.B.col(input) * dt;
  const MatrixXd E = Expm(M);
  return Propagate(sys, E.topLeftCorner(n, n), E.topRightCorner(n, 1), VectorXd::Zero(n),
                   sys.D.col(input), samples, dt);
}

TimeResponse ImpulseResponse(const StateSpace& sys, int input, double t_end, double dt) {
  CheckInput(sys, input);
  const int samples = SampleCount(t_end, dt);
  const Eigen::Index n = sys.states();
  return Propagate(sys, Expm(sys.A * dt), VectorXd::Zero(n), sys.B.col(input),
                   VectorXd::Zero(sys.outputs()), samples, dt);
}

TimeResponse InitialResponse(const StateSpace& sys, const Eigen::VectorXd& x0, double t_end,
                             double dt) {
  sys.Validate();
  if (x0.size() != sys.states())
    Fail("InitialResponse: x0 has " + std::to_string(x0.size()) + " entries, expected " +
         std::to_string(sys.states()));
  if (!x0.allFinite()) Fail("InitialResponse: x0 must be finite");
  const int samples = SampleCount(t_end, dt);
  const Eigen::Index n = sys.states();
  return Propagate(sys, Expm(sys.A * dt), VectorXd::Zero(n), x0, VectorXd::Zero(sys.outputs()),
                   samples, dt);
}

StepInfo StepCharacteristics(const TimeResponse& r, int output) {
  if (r.y.rows() == 0) Fail("StepCharacteristics: empty response");
  if (output < 0 || output >= r.y.cols()) Fail("StepCharacteristics: output index out of range");
  return Characteristics(r, output, r.y(r.y.rows() - 1, output));
}

StepInfo StepCharacteristics(const TimeResponse& r, int output, double final_value) {
  return Characteristics(r, output, final_value);
}

}  // namespace twip::linear
