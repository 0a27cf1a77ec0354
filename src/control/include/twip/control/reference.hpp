// What a closed loop is asked to do: pitch, speed, position, heading, yaw-rate references or a
// path of waypoints, as functions of time (and, for a path, of where the robot thinks it is).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "twip/common/fields.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace twip::control {

/// The scenario's [reference] table. Absent entries keep the robot still and upright: u = 0,
/// theta_dot = 0, gamma = 0, position and heading held at their initial values.
struct ReferenceSpec {
  double t_step = 0;               ///< [s] the references below apply from t_step on (before: 0)
  double gamma = 0;                ///< desired pitch [rad]
  double u = 0;                    ///< desired forward speed [m/s]
  std::optional<double> position;  ///< desired travelled distance xi [m] (then u_ref = 0)
  double theta_dot = 0;            ///< desired heading rate [rad/s]
  std::optional<double> theta;     ///< desired heading [rad] (then theta_dot_ref = 0)
  /// Path to follow (inertial X0, Y0 [m]) from the start position; followed by pure pursuit at
  /// `speed` with `lookahead`, stopping within `arrive_radius` of the last point.
  std::vector<std::pair<double, double>> waypoints;
  double speed = 0.5;          ///< [m/s] cruise speed along the waypoints
  double lookahead = 0.5;      ///< [m] pure-pursuit look-ahead distance
  double arrive_radius = 0.1;  ///< [m] the last waypoint counts as reached within this
};

/// [reference]: a pitch, speed or position, yaw-rate or heading reference from t_step on, or a
/// path of waypoints. position replaces u, theta replaces theta_dot, and waypoints replace all
/// four (a file may give only one of each pair).
template <class V>
void VisitFields(ReferenceSpec& r, V& v) {
  v.Number({.key = "t_step",
            .unit = "s",
            .doc = "the references apply from this time on",
            .bound = common::Bound::kNonNegative},
           r.t_step);
  v.Number({.key = "gamma", .unit = "rad", .doc = "pitch reference", .angle = true}, r.gamma);
  v.Points({.key = "waypoints",
            .unit = "m",
            .doc = "path [[x, y], ...] from the start, followed "
                   "by pure pursuit",
            .default_text = "none"},
           r.waypoints);
  v.When(r.waypoints.empty(), "no waypoints", [&] {
    v.OptionalNumber({.key = "position",
                      .unit = "m",
                      .doc = "travelled-distance reference "
                             "(instead of u)",
                      .default_text = "none"},
                     r.position, std::nullopt);
    v.When(!r.position, "no position",
           [&] { v.Number({.key = "u", .unit = "m/s", .doc = "speed reference"}, r.u); });
    v.OptionalNumber({.key = "theta",
                      .unit = "rad",
                      .doc = "heading reference (instead of "
                             "theta_dot)",
                      .angle = true,
                      .default_text = "none"},
                     r.theta, std::nullopt);
    v.When(!r.theta, "no theta", [&] {
      v.Number(
          {.key = "theta_dot", .unit = "rad/s", .doc = "heading-rate reference", .angle = true},
          r.theta_dot);
    });
  });
  v.Number({.key = "speed", .unit = "m/s", .doc = "cruise speed along the waypoints"}, r.speed);
  v.Number({.key = "lookahead",
            .unit = "m",
            .doc = "pure-pursuit look-ahead distance",
            .bound = common::Bound::kPositive},
           r.lookahead);
  v.Number({.key = "arrive_radius",
            .unit = "m",
            .doc = "the last waypoint counts as reached "
                   "within this",
            .bound = common::Bound::kPositive},
           r.arrive_radius);
}

/// Travelled distance along the heading, xi = r_w (phi1 + phi2) / 2 [m] (xi' = u exactly, by the
/// rolling constraints (8)), the longitudinal coordinate of the paper's e3 = xi - xi_d (33).
inline double Xi(const Params& p, const State& x) { return 0.5 * p.r_w * (x.phi1() + x.phi2()); }

/// The references at one controller tick: every channel defined, consistent with each other
/// (xi_ref' = u_ref, theta_ref' = theta_dot_ref).
struct ReferenceValues {
  double gamma = 0;        ///< [rad]
  double gamma_dot = 0;    ///< [rad/s]
  double xi = 0;           ///< [m]
  double u = 0;            ///< [m/s]
  double theta = 0;        ///< [rad]
  double theta_dot = 0;    ///< [rad/s]
  double cross_track = 0;  ///< distance of the estimated position from the path [m] (waypoints)
};

/// Generates ReferenceValues over a run. Deterministic; the only state is the path follower's
/// current segment and whether (and where) it arrived.
class Reference {
 public:
  /// `x0` is the initial state (the references start from its xi and heading).
  Reference(const ReferenceSpec& spec, const Params& p, const State& x0);

  /// References at tick time t [s] (non-decreasing between calls) given the controller's state
  /// estimate (used by the path follower only).
  ReferenceValues At(double t, const State& x_hat);

  const ReferenceSpec& spec() const { return spec_; }

 private:
  ReferenceSpec spec_;
  Params p_;
  double xi0_, theta0_;
  double xi_ = 0, theta_ = 0;                    // where the path follower arrived
  std::vector<std::pair<double, double>> path_;  // the start point, then the waypoints
  std::size_t segment_ = 0;
  bool arrived_ = false;
};

}  // namespace twip::control
