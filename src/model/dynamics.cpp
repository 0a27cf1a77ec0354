#include "twip/model/dynamics.hpp"

#include <Eigen/Geometry>
#include <limits>

namespace twip {

std::string_view VariantName(Variant v) {
  return v == Variant::kModified ? "modified" : "conventional";
}

std::optional<Variant> ParseVariant(std::string_view name) {
  if (name == "modified") return Variant::kModified;
  if (name == "conventional") return Variant::kConventional;
  return std::nullopt;
}

ContactForces CalcContactForces(const Params& p, Variant variant, const State& x, const Input& in,
                                std::span<const AppliedForce> loads) {
  GeneralizedForces q_ext;
  double load_fy = 0, load_fz = 0, load_roll = 0;  // sums over the loads, frame 1
  for (const AppliedForce& f : loads) {
    q_ext += CalcGeneralizedForces(x, f);
    load_fy += f.Fy;
    load_fz += f.Fz;
    // Roll moment about the floor point under the axle of a force at height r + d cos(gamma).
    load_roll -= (p.r_w + f.d * std::cos(x.gamma())) * f.Fy;
  }
  const AccelerationsT<double> a = CalcAccelerations(p, variant, x, in, q_ext);
  const WheelRatesT<double> w = CalcWheelRates(p, x);
  const InputT<double> t = CalcAxleTorques(p, x, in);
  const double s = std::sin(x.gamma()), c = std::cos(x.gamma());
  const double u = x.u(), td = x.theta_dot(), gd = x.gamma_dot();
  const double r = p.r_w, h = p.h;

  // Chassis CoM acceleration in frame 1 (frame 1 turns at theta_dot about Z).
  const Eigen::Vector3d a_G(a.u_dot + h * c * a.gamma_ddot - h * s * (gd * gd + td * td),
                            h * s * a.theta_ddot + 2 * h * c * gd * td + u * td,
                            -h * c * gd * gd - h * s * a.gamma_ddot);
  // Chassis rate of angular momentum about its CoM: Euler's equations in frame 3ch, rotated to
  // frame 1 by the pitch rotation R_y(gamma).
  const Eigen::Vector3d I(p.I_xx, p.I_yy, p.I_zz);
  const Eigen::Vector3d w3(-td * s, gd, td * c);
  const Eigen::Vector3d al3(-a.theta_ddot * s - td * gd * c, a.gamma_ddot,
                            a.theta_ddot * c - td * gd * s);
  const Eigen::Vector3d Hd3 = I.cwiseProduct(al3) + w3.cross(I.cwiseProduct(w3));
  const double Hd1_x = c * Hd3.x() + s * Hd3.z();

  // Roll moment about the floor point under the axle midpoint: contact forces give l (N1 - N2);
  // gravity on the wheels cancels; the wheels add their centripetal and gyroscopic terms.
  const double roll = -(r + h * c) * p.m_ch * a_G.y() - 2 * r * p.m_w * u * td + Hd1_x -
                      p.I1w * td * (w.phi1_dot + w.phi2_dot);
  const double n_sum = (p.m_ch + 2 * p.m_w) * p.g + p.m_ch * a_G.z() - load_fz;
  const double n_diff = (roll - load_roll) / p.l;

  ContactForces f{};
  f.N1 = 0.5 * (n_sum + n_diff);
  f.N2 = 0.5 * (n_sum - n_diff);
  // Spin equation of each wheel: I1w phi_i'' = tau_i - J_rotor (phi_i'' - gamma'') - r_w Fx_i
  // (the rotor's inertia takes its share of the motor torque, (A3)).
  const double phi1_dd = (a.u_dot - p.l * a.theta_ddot) / r;
  const double phi2_dd = (a.u_dot + p.l * a.theta_ddot) / r;
  f.Fx1 = (t.tau1 - p.J_rotor * (phi1_dd - a.gamma_ddot) - p.I1w * phi1_dd) / r;
  f.Fx2 = (t.tau2 - p.J_rotor * (phi2_dd - a.gamma_ddot) - p.I1w * phi2_dd) / r;
  const double fy_sum = p.m_ch * a_G.y() + 2 * p.m_w * u * td - load_fy;
  const double split = n_sum != 0 ? f.N1 / n_sum : 0.5;
  f.Fy1 = fy_sum * split;
  f.Fy2 = fy_sum - f.Fy1;
  const auto mu = [](double fx, double fy, double n) {
    return n > 0 ? std::hypot(fx, fy) / n : std::numeric_limits<double>::infinity();
  };
  f.mu1 = mu(f.Fx1, f.Fy1, f.N1);
  f.mu2 = mu(f.Fx2, f.Fy2, f.N2);
  return f;
}

ContactPoints CalcContactPoints(const Params& p, const State& x) {
  const double s = std::sin(x.theta()), c = std::cos(x.theta());
  return {x.x() - p.l * s, x.y() + p.l * c, x.x() + p.l * s, x.y() - p.l * c};
}

}  // namespace twip
