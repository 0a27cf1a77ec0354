// twip's side of the peer comparison (bench/compare_peers.sh), on the Table 5 robot:
//   twip_peer rhs                      reads "x0..x8 tau1 tau2 [variant]" lines, prints x' (%.17g)
//   twip_peer solve rk4 H T            Table 6 initial state, zero torque, RK4 step H for T [s]
//   twip_peer solve dopri5 RTOL T      the same with DOPRI5, rtol RTOL, atol min(1e-12, RTOL/100)
//   twip_peer solve ... T WALL         repeat for WALL [s] of wall time instead of 1 (0: solve 3
//   times) twip_peer fall GAMMA0 GAMMA1       zero torque from rest at pitch GAMMA0: time to reach
//   GAMMA1
// `solve` repeats the solve until 1 s (or WALL) of wall time has passed and prints one JSON object:
// the best wall time of one solve, steps, evaluations and the final state.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>

#include "twip/model/dynamics.hpp"
#include "twip/numerics/ode.hpp"

namespace {

using namespace twip;
using V9 = numerics::Vec<kStateSize>;

const Params& Table5() { return FindPreset("ghaffari2015")->params; }

struct Rhs {
  ModelConstants k;
  void operator()(double, const V9& x, V9& dx) const {
    dx = CalcTimeDerivatives(k, Variant::kModified, State(x), Input{});
  }
};

int PrintRhs() {
  const Params& p = Table5();
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    State x;
    Input u;
    for (int i = 0; i < kStateSize; ++i) in >> x[i];
    in >> u.tau1 >> u.tau2;
    std::string v = "modified";
    in >> v;
    if (!in && !in.eof()) return 2;
    const State xd = CalcTimeDerivatives(p, ParseVariant(v).value_or(Variant::kModified), x, u);
    for (int i = 0; i < kStateSize; ++i) std::printf("%s%.17g", i ? " " : "", xd[i]);
    std::printf("\n");
  }
  return 0;
}

int Solve(const std::string& method, double param, double t_end, double min_wall) {
  const Rhs f{ModelConstants(Table5())};
  numerics::OdeOptions opt;
  if (method == "rk4") {
    opt.method = numerics::Method::kRk4;
    opt.step = param;
  } else {
    opt.method = numerics::Method::kDormandPrince54;
    opt.rtol = param;
    opt.atol = std::min(1e-12, 1e-2 * param);  // 1e-12 as SciPy's runs; tighter for references
    opt.step = 0;                              // automatic initial step, as SciPy
  }
  double best = 1e300;
  int runs = 0;
  numerics::OdeResult<kStateSize> r;
  const auto start = std::chrono::steady_clock::now();
  do {
    const auto t0 = std::chrono::steady_clock::now();
    r = numerics::SolveOde<kStateSize>(f, 0.0, t_end, V9(Table6InitialState()), opt);
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
    ++runs;
  } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() <
               min_wall ||
           runs < 3);
  std::printf(
      "{\"method\": \"%s\", \"param\": %.17g, \"t_end\": %.17g, \"wall_s\": %.9g, "
      "\"runs\": %d, \"status\": \"%s\", \"steps\": %ld, \"rejected\": %ld, "
      "\"rhs_evaluations\": %ld, \"x_final\": [",
      method.c_str(), param, t_end, best, runs,
      std::string(numerics::OdeStatusName(r.status)).c_str(), r.stats.steps_accepted,
      r.stats.steps_rejected, r.stats.rhs_evaluations);
  for (int i = 0; i < kStateSize; ++i) std::printf("%s%.17g", i ? ", " : "", r.x_final[i]);
  std::printf("]}\n");
  return r.status == numerics::OdeStatus::kCompleted ? 0 : 1;
}

int Fall(double gamma0, double gamma1) {
  const Rhs f{ModelConstants(Table5())};
  State x;
  x.gamma() = gamma0;
  numerics::OdeOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.max_step = 1e-2;
  numerics::OdeEvent<kStateSize> e{
      "reach", [gamma1](double, const V9& y) { return y[kGamma] - gamma1; }, 0, true};
  const auto r = numerics::SolveOde<kStateSize>(f, 0.0, 60.0, V9(x), opt, std::span(&e, 1));
  if (r.status != numerics::OdeStatus::kTerminalEvent) return 1;
  std::printf("{\"gamma0\": %.17g, \"gamma1\": %.17g, \"t\": %.17g, \"x\": %.17g, \"u\": %.17g}\n",
              gamma0, gamma1, r.t_final, r.x_final[kX], r.x_final[kU]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "rhs") == 0) return PrintRhs();
  if ((argc == 5 || argc == 6) && std::strcmp(argv[1], "solve") == 0)
    return Solve(argv[2], std::atof(argv[3]), std::atof(argv[4]),
                 argc == 6 ? std::atof(argv[5]) : 1.0);
  if (argc == 4 && std::strcmp(argv[1], "fall") == 0)
    return Fall(std::atof(argv[2]), std::atof(argv[3]));
  std::fprintf(stderr,
               "usage: twip_peer rhs | solve rk4|dopri5 H|RTOL T [WALL] | fall GAMMA0 GAMMA1\n");
  return 2;
}
