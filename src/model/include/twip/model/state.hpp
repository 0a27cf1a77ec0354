// The robot's state: a plain 9-vector with named accessors.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <numbers>
#include <string_view>

#include "twip/common/fields.hpp"

namespace twip {

/// Index of each state component. Configuration first, then the three independent speeds
/// (the paper's generalized speeds (17): u1 = u, u2 = theta_dot, u3 = gamma_dot).
enum StateIndex : int {
  kX = 0,         ///< axle-midpoint position along the inertial X0 axis [m]
  kY = 1,         ///< axle-midpoint position along the inertial Y0 axis [m]
  kTheta = 2,     ///< heading (steering angle) from X0 about Z0 [rad]
  kGamma = 3,     ///< chassis pitch from the upward vertical about Y1; 0 = upright [rad]
  kPhi1 = 4,      ///< absolute spin angle of wheel 1 (at +l on Y1, "left") about Y1 [rad]
  kPhi2 = 5,      ///< absolute spin angle of wheel 2 (at -l on Y1, "right") about Y1 [rad]
  kU = 6,         ///< forward speed of the axle midpoint along X1 [m/s]
  kThetaDot = 7,  ///< heading rate [rad/s]
  kGammaDot = 8,  ///< pitch rate [rad/s]
  kStateSize = 9
};

/// Column names of the state components, in StateIndex order.
inline constexpr std::array<std::string_view, kStateSize> kStateNames{
    "x", "y", "theta", "gamma", "phi1", "phi2", "u", "theta_dot", "gamma_dot"};
inline constexpr std::array<std::string_view, kStateSize> kStateUnits{
    "m", "m", "rad", "rad", "rad", "rad", "m/s", "rad/s", "rad/s"};
/// One line of meaning per state component, in StateIndex order.
inline constexpr std::array<std::string_view, kStateSize> kStateDescriptions{
    "axle midpoint along the inertial X0 axis",
    "axle midpoint along the inertial Y0 axis",
    "heading, from X0 about Z0",
    "chassis pitch from the upward vertical (0 = upright)",
    "spin angle of wheel 1 (left)",
    "spin angle of wheel 2 (right)",
    "forward speed of the axle midpoint",
    "heading rate",
    "pitch rate"};

/// State vector; an Eigen vector (so integrators treat it as plain numbers) with named accessors.
template <class Scalar>
class StateT : public Eigen::Matrix<Scalar, kStateSize, 1> {
 public:
  using Base = Eigen::Matrix<Scalar, kStateSize, 1>;
  StateT() : Base(Base::Zero()) {}
  /// Tag of the constructor that leaves the entries uninitialised, for code that writes every
  /// entry next (CalcTimeDerivatives, also for states of SIMD lanes).
  struct NoInit {};
  explicit StateT(NoInit) {}
  template <class Other>
  StateT(const Eigen::MatrixBase<Other>& other) : Base(other) {}  // NOLINT: implicit by design
  template <class Other>
  StateT& operator=(const Eigen::MatrixBase<Other>& other) {
    Base::operator=(other);
    return *this;
  }

  Scalar& x() { return (*this)[kX]; }
  Scalar& y() { return (*this)[kY]; }
  Scalar& theta() { return (*this)[kTheta]; }
  Scalar& gamma() { return (*this)[kGamma]; }
  Scalar& phi1() { return (*this)[kPhi1]; }
  Scalar& phi2() { return (*this)[kPhi2]; }
  Scalar& u() { return (*this)[kU]; }
  Scalar& theta_dot() { return (*this)[kThetaDot]; }
  Scalar& gamma_dot() { return (*this)[kGammaDot]; }
  const Scalar& x() const { return (*this)[kX]; }
  const Scalar& y() const { return (*this)[kY]; }
  const Scalar& theta() const { return (*this)[kTheta]; }
  const Scalar& gamma() const { return (*this)[kGamma]; }
  const Scalar& phi1() const { return (*this)[kPhi1]; }
  const Scalar& phi2() const { return (*this)[kPhi2]; }
  const Scalar& u() const { return (*this)[kU]; }
  const Scalar& theta_dot() const { return (*this)[kThetaDot]; }
  const Scalar& gamma_dot() const { return (*this)[kGammaDot]; }
};

using State = StateT<double>;

/// The angle a [rad] wrapped to (-pi, pi], as atan2(sin a, cos a).
inline double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Initial state of the paper's open-loop case (Ghaffari et al. 2015, Table 6): pitch gamma =
/// pi/2 rad (chassis horizontal), forward speed u = 4 m/s, heading rate theta' = pi/5 rad/s, pitch
/// rate gamma' = pi/10 rad/s, everything else zero. The benchmarks and peer comparisons start here.
inline State Table6InitialState() {
  State x;
  x.gamma() = std::numbers::pi / 2;
  x.u() = 4;
  x.theta_dot() = std::numbers::pi / 5;
  x.gamma_dot() = std::numbers::pi / 10;
  return x;
}

/// Wheel torques from the motors [N m]: tau1 on wheel 1 (left), tau2 on wheel 2 (right), each
/// positive when it drives its wheel forward; the reaction of each acts on the chassis.
template <class Scalar>
struct InputT {
  Scalar tau1 = 0;
  Scalar tau2 = 0;
};
using Input = InputT<double>;

/// [initial] of a scenario: the nine components by kStateNames; angles and rates also as "pi/5".
template <class V>
void VisitFields(State& x, V& v) {
  for (int i = 0; i < kStateSize; ++i) {
    const std::string_view name = kStateNames[i];
    const bool angle = name != "x" && name != "y" && name != "u";
    v.Number({.key = name, .unit = kStateUnits[i], .doc = kStateDescriptions[i], .angle = angle},
             x[i]);
  }
}

}  // namespace twip
