// Load-independent cost of the plant kernels: run one kernel N times, so that callgrind's
// instruction count (bench/count_instructions.sh: the difference of two N) gives instructions
// per operation. Not a benchmark by itself (no timing); not part of the test run.
//   twip_count KERNEL N     KERNEL = rhs | rk4 | dopri5 | lanes (one RK4 step of 8 robots)
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "twip/model/dynamics.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/sim/batch.hpp"

namespace {

using namespace twip;
using V9 = numerics::Vec<kStateSize>;

// Keeps the compiler from dropping or hoisting the work (as benchmark::DoNotOptimize).
template <class T>
inline void Escape(T& v) {
  asm volatile("" : : "r"(&v) : "memory");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: twip_count rhs|rk4|dopri5|lanes N\n");
    return 2;
  }
  const char* kernel = argv[1];
  const long n = std::atol(argv[2]);
  const Params& p = FindPreset("ghaffari2015")->params;
  const ModelConstants k(p);
  const Input in{0.1, -0.1};
  auto f = [&](double, const V9& x, V9& dx) {
    dx = CalcTimeDerivatives(k, Variant::kModified, State(x), in);
  };
  V9 x = Table6InitialState();
  if (std::strcmp(kernel, "rhs") == 0) {
    V9 dx;
    for (long i = 0; i < n; ++i) {
      Escape(x);
      f(0.0, x, dx);
      Escape(dx);
    }
  } else if (std::strcmp(kernel, "rk4") == 0) {
    double t = 0;
    for (long i = 0; i < n; ++i) {
      numerics::Rk4Step<kStateSize>(f, t, x, 1e-3, x);
      t += 1e-3;
      Escape(x);
    }
  } else if (std::strcmp(kernel, "dopri5") == 0) {
    numerics::DormandPrince54<kStateSize> dp(1e-10, 1e-12);
    dp.Reset(f, 0.0, x);
    for (long i = 0; i < n; ++i) {
      double err = dp.TryStep(f, 1e-3);
      Escape(err);
      dp.Accept();
    }
    x = dp.x();
  } else if (std::strcmp(kernel, "lanes") == 0) {
    sim::TorquePlantLanes plant;
    sim::LaneVec z, dz, z1, dz1;
    for (int i = 0; i < sim::kLaneCount; ++i) {
      Params pi = p;
      pi.m_ch *= 1 + 0.05 * i;
      plant.SetLane(i, ModelConstants(pi), in);
      numerics::Vec<sim::kTorquePlantSize> zi = numerics::Vec<sim::kTorquePlantSize>::Zero();
      zi.head<kStateSize>() = x;
      sim::SetLane(z, i, zi);
    }
    sim::CalcPlantLanes(plant, z, dz);
    sim::LaneScalar bad;
    for (long i = 0; i < n; ++i) {
      sim::Rk4StepPlantLanes(plant, z, dz, 1e-3, z1, dz1, bad);
      z = z1;
      dz = dz1;
      Escape(z);
    }
    x[0] = z[0][0];
  } else {
    std::fprintf(stderr, "twip_count: unknown kernel '%s'\n", kernel);
    return 2;
  }
  std::printf("%.17g\n", x[0]);
  return 0;
}
