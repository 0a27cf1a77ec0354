#include "twip/control/reference.hpp"

#include <algorithm>
#include <cmath>

namespace twip::control {
namespace {

struct Projection {
  double distance;  // from the point to the segment [m]
  double along;     // position of the foot point along the segment, 0..length [m]
  double length;    // [m]
};

Projection Project(std::pair<double, double> a, std::pair<double, double> b, double px, double py) {
  const double dx = b.first - a.first, dy = b.second - a.second;
  const double len = std::hypot(dx, dy);
  if (len == 0) return {std::hypot(px - a.first, py - a.second), 0, 0};
  const double s = std::clamp(((px - a.first) * dx + (py - a.second) * dy) / len, 0.0, len);
  return {std::hypot(a.first + s * dx / len - px, a.second + s * dy / len - py), s, len};
}

}  // namespace

Reference::Reference(const ReferenceSpec& spec, const Params& p, const State& x0)
    : spec_(spec), p_(p), xi0_(Xi(p, x0)), theta0_(x0.theta()), xi_(xi0_), theta_(theta0_) {
  // The path starts where the robot starts, so a single waypoint is a target to drive to.
  if (!spec_.waypoints.empty()) {
    path_.push_back({x0.x(), x0.y()});
    path_.insert(path_.end(), spec_.waypoints.begin(), spec_.waypoints.end());
  }
}

ReferenceValues Reference::At(double t, const State& x_hat) {
  ReferenceValues r;
  if (t < spec_.t_step) {
    r.xi = xi0_;
    r.theta = theta0_;
    return r;
  }
  const double since = t - spec_.t_step;
  r.gamma = spec_.gamma;

  if (spec_.waypoints.empty()) {
    if (spec_.position) {
      r.xi = xi0_ + *spec_.position;
    } else {
      r.u = spec_.u;
      r.xi = xi0_ + spec_.u * since;
    }
    if (spec_.theta) {
      r.theta = *spec_.theta;
    } else {
      r.theta_dot = spec_.theta_dot;
      r.theta = theta0_ + spec_.theta_dot * since;
    }
    return r;
  }

  // Path mode: pure pursuit (Coulter 1992) commands the speed and the heading rate; the position
  // and heading channels follow the estimate, so a controller only acts on u and theta_dot.
  const std::vector<std::pair<double, double>>& path = path_;
  const double px = x_hat.x(), py = x_hat.y();
  const std::pair<double, double> end = path.back();
  const double to_end = std::hypot(end.first - px, end.second - py);
  // Advance the segment once the foot point reaches its end.
  while (segment_ + 2 < path.size()) {
    const Projection pr = Project(path[segment_], path[segment_ + 1], px, py);
    if (pr.along < pr.length) break;
    ++segment_;
  }
  // Arrived: on the last segment (a closed path ends where it starts) and near its end.
  if (!arrived_ && segment_ + 2 == path.size() && to_end < spec_.arrive_radius) {
    arrived_ = true;
    xi_ = Xi(p_, x_hat);
    theta_ = x_hat.theta();
  }
  if (arrived_) {  // stop and hold where the robot arrived
    r.xi = xi_;
    r.theta = theta_;
    r.cross_track = to_end;
    return r;
  }
  const Projection pr = Project(path[segment_], path[segment_ + 1], px, py);
  r.cross_track = pr.distance;
  // The target: `lookahead` along the path from the foot point (the path's end if it is nearer).
  double remaining = spec_.lookahead;
  double along = pr.along;
  std::pair<double, double> target = end;
  for (std::size_t k = segment_; k + 1 < path.size(); ++k) {
    const double dx = path[k + 1].first - path[k].first, dy = path[k + 1].second - path[k].second;
    const double len = std::hypot(dx, dy);
    if (len > 0 && along + remaining <= len) {
      const double s = along + remaining;
      target = {path[k].first + s * dx / len, path[k].second + s * dy / len};
      break;
    }
    remaining -= std::max(0.0, len - along);
    along = 0;
  }
  const double alpha = std::atan2(target.second - py, target.first - px) - x_hat.theta();
  const double ld = std::max(std::hypot(target.first - px, target.second - py), 1e-9);
  r.u = spec_.speed;
  r.theta_dot = 2 * spec_.speed * std::sin(alpha) / ld;
  r.xi = Xi(p_, x_hat);
  r.theta = x_hat.theta();
  return r;
}

}  // namespace twip::control
