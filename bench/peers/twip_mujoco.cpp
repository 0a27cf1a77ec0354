// The same robot in MuJoCo (Debian's libmujoco-dev, C API), for bench/compare_peers.sh:
//   twip_mujoco xml FILE             writes the MJCF model (Table 5 robot) to FILE
//   twip_mujoco run T [INTEGRATOR]   Table 6 initial state, zero torque, 1 ms steps for T [s] with
//                                    MuJoCo's Euler (semi-implicit, the default) or RK4
//   twip_mujoco fall GAMMA0 GAMMA1   zero torque from rest at pitch GAMMA0: time to reach GAMMA1
// The model is generated from twip's preset "ghaffari2015" (same numbers): a chassis body on a
// free joint with the Table 5 mass and principal inertias about its centre of mass at h above the
// axle (<inertial>; its box geom is for looks and collides with nothing, as in twip), two
// cylinder wheels (mass m_w, spin inertia I1w, diametral I2w) on hinge joints about the axle at
// +-l, a floor plane, wheel-floor contacts, and a torque motor on each hinge (torque between
// wheel and chassis, as twip's tau1, tau2).
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "twip/model/params.hpp"
#include "twip/model/state.hpp"

namespace {

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string RobotXml(const twip::Params& p) {
  const std::string wheel_inertia = Num(p.I2w) + " " + Num(p.I1w) + " " + Num(p.I2w);
  auto wheel = [&](const char* name, double y) {
    return std::string("      <body name=\"") + name + "\" pos=\"0 " + Num(y) + " 0\">\n" +
           "        <joint name=\"" + name + "\" type=\"hinge\" axis=\"0 1 0\"/>\n" +
           "        <inertial pos=\"0 0 0\" mass=\"" + Num(p.m_w) + "\" diaginertia=\"" +
           wheel_inertia + "\"/>\n" + "        <geom type=\"cylinder\" size=\"" + Num(p.r_w) +
           " 0.01\" zaxis=\"0 1 0\" friction=\"1 0.005 0.0001\"/>\n" + "      </body>\n";
  };
  return "<mujoco model=\"twip-ghaffari2015\">\n"
         "  <option timestep=\"0.001\" integrator=\"Euler\" gravity=\"0 0 " +
         Num(-p.g) +
         "\"/>\n"
         "  <worldbody>\n"
         "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" friction=\"1 0.005 0.0001\"/>\n"
         "    <body name=\"chassis\" pos=\"0 0 " +
         Num(p.r_w) +
         "\">\n"
         "      <freejoint name=\"root\"/>\n"
         "      <inertial pos=\"0 0 " +
         Num(p.h) + "\" mass=\"" + Num(p.m_ch) + "\" diaginertia=\"" + Num(p.I_xx) + " " +
         Num(p.I_yy) + " " + Num(p.I_zz) +
         "\"/>\n"
         "      <geom name=\"chassis\" type=\"box\" size=\"0.05 0.15 " +
         Num(p.chassis_extent / 2) + "\" pos=\"0 0 " + Num(p.chassis_extent / 2) +
         "\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n" + wheel("wheel1", p.l) +
         wheel("wheel2", -p.l) +
         "    </body>\n"
         "  </worldbody>\n"
         "  <actuator>\n"
         "    <motor joint=\"wheel1\" gear=\"1\"/>\n"
         "    <motor joint=\"wheel2\" gear=\"1\"/>\n"
         "  </actuator>\n"
         "</mujoco>\n";
}

mjModel* Load(const std::string& xml) {
  const std::string path = "/tmp/twip_mujoco_" + std::to_string(::getpid()) + ".xml";
  std::ofstream(path) << xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  std::remove(path.c_str());
  if (!m) {
    std::fprintf(stderr, "twip_mujoco: %s\n", err);
    std::exit(1);
  }
  return m;
}

// twip state (x, y, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot) -> MuJoCo qpos, qvel.
void SetState(const mjModel* m, mjData* d, const twip::Params& p, double theta, double gamma,
              double u, double td, double gd) {
  mj_resetData(m, d);
  // Free joint: position of the axle midpoint, orientation R_z(theta) R_y(gamma).
  d->qpos[0] = 0;
  d->qpos[1] = 0;
  d->qpos[2] = p.r_w;
  const double qz[4] = {std::cos(theta / 2), 0, 0, std::sin(theta / 2)};
  const double qy[4] = {std::cos(gamma / 2), 0, std::sin(gamma / 2), 0};
  mju_mulQuat(d->qpos + 3, qz, qy);
  // Linear velocity of the body origin (world frame), angular velocity in the body frame:
  // R^T (theta' z + gamma' y1) = (-theta' sin gamma, gamma', theta' cos gamma).
  d->qvel[0] = u * std::cos(theta);
  d->qvel[1] = u * std::sin(theta);
  d->qvel[2] = 0;
  d->qvel[3] = -td * std::sin(gamma);
  d->qvel[4] = gd;
  d->qvel[5] = td * std::cos(gamma);
  // Hinges measure the wheel relative to the chassis: phi_i' - gamma'.
  d->qvel[6] = (u - p.l * td) / p.r_w - gd;
  d->qvel[7] = (u + p.l * td) / p.r_w - gd;
  mj_forward(m, d);
}

int Run(double t_end, const std::string& integrator) {
  const twip::Params& p = twip::FindPreset("ghaffari2015")->params;
  mjModel* m = Load(RobotXml(p));
  if (integrator == "RK4") {
    m->opt.integrator = mjINT_RK4;
  } else if (integrator != "Euler") {
    std::fprintf(stderr, "twip_mujoco: integrator must be Euler or RK4, not '%s'\n",
                 integrator.c_str());
    return 2;
  }
  mjData* d = mj_makeData(m);
  const long n = std::lround(t_end / m->opt.timestep);
  double best = 1e300;
  int runs = 0;
  long contacts = 0;
  const twip::State x0 = twip::Table6InitialState();
  const auto start = std::chrono::steady_clock::now();
  do {
    SetState(m, d, p, x0.theta(), x0.gamma(), x0.u(), x0.theta_dot(), x0.gamma_dot());
    d->ctrl[0] = d->ctrl[1] = 0;
    contacts = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < n; ++i) {
      mj_step(m, d);
      contacts += d->ncon;
    }
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
    ++runs;
  } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 1.0 ||
           runs < 3);
  std::printf(
      "{\"integrator\": \"%s\", \"timestep\": %.17g, \"t_end\": %.17g, \"steps\": %ld, "
      "\"wall_s\": %.9g, \"runs\": %d, \"mean_contacts\": %.6g, \"mujoco_version\": %d, "
      "\"x_final\": [%.9g, %.9g, %.9g]}\n",
      integrator.c_str(), m->opt.timestep, t_end, n, best, runs, static_cast<double>(contacts) / n,
      mj_version(), d->qpos[0], d->qpos[1], d->qpos[2]);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}

int Fall(double gamma0, double gamma1) {
  const twip::Params& p = twip::FindPreset("ghaffari2015")->params;
  mjModel* m = Load(RobotXml(p));
  mjData* d = mj_makeData(m);
  SetState(m, d, p, 0, gamma0, 0, 0, 0);
  // Let the contacts settle (the wheels start exactly on the floor), then measure the pitch,
  // 2 atan2(q_y, q_w) of the chassis (the heading stays 0 in this symmetric motion).
  const int chassis = mj_name2id(m, mjOBJ_BODY, "chassis");
  double prev = gamma0, t_prev = 0;
  for (long i = 0; i < 60000; ++i) {
    mj_step(m, d);
    const double* q = d->xquat + 4 * chassis;
    const double pitch = 2 * std::atan2(q[2], q[0]);
    if (pitch >= gamma1) {
      const double t = t_prev + (d->time - t_prev) * (gamma1 - prev) / (pitch - prev);
      std::printf("{\"gamma0\": %.17g, \"gamma1\": %.17g, \"t\": %.9g, \"x\": %.9g}\n", gamma0,
                  gamma1, t, d->qpos[0]);
      mj_deleteData(d);
      mj_deleteModel(m);
      return 0;
    }
    prev = pitch;
    t_prev = d->time;
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "xml") == 0) {
    std::ofstream(argv[2]) << RobotXml(twip::FindPreset("ghaffari2015")->params);
    return 0;
  }
  if ((argc == 3 || argc == 4) && std::strcmp(argv[1], "run") == 0)
    return Run(std::atof(argv[2]), argc == 4 ? argv[3] : "Euler");
  if (argc == 4 && std::strcmp(argv[1], "fall") == 0)
    return Fall(std::atof(argv[2]), std::atof(argv[3]));
  std::fprintf(stderr, "usage: twip_mujoco xml FILE | run T [Euler|RK4] | fall GAMMA0 GAMMA1\n");
  return 2;
}
