#include "twip/sim/arrays.hpp"

#include <stdexcept>
#include <string>

#include "twip/numerics/ode/rk4.hpp"
#include "twip/sim/batch.hpp"

namespace twip::sim {
namespace {

// The number of rows of an (n, 9) state array with its (n, 2) inputs.
std::size_t Rows(const Params& p, std::size_t x_size, std::size_t u_size, const char* what) {
  ThrowIfErrors(Validate(p));
  if (x_size % kStateSize != 0 || u_size != x_size / kStateSize * 2)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(x_size) +
                                " state values and " + std::to_string(u_size) +
                                " input values are not n rows of 9 and n rows of 2");
  return x_size / kStateSize;
}

// Lane j of the plant and its state from row `row` (rows past the end repeat the last one, so a
// partial batch computes nothing undefined; their results are not copied out).
void Load(TorquePlantLanes& plant, LaneVec& z, std::span<const double> x, std::span<const double> u,
          std::size_t row0, std::size_t n) {
  for (int j = 0; j < kLaneCount; ++j) {
    const std::size_t r = std::min(row0 + static_cast<std::size_t>(j), n - 1);
    for (int c = 0; c < kStateSize; ++c) z[c].set(j, x[r * kStateSize + c]);
    z[kStateSize].set(j, 0.0);
    plant.SetInput(j, Input{u[2 * r], u[2 * r + 1]});
  }
}

void Store(const LaneVec& z, std::span<double> out, std::size_t row0, std::size_t n) {
  for (int j = 0; j < kLaneCount && row0 + static_cast<std::size_t>(j) < n; ++j)
    for (int c = 0; c < kStateSize; ++c) out[(row0 + j) * kStateSize + c] = z[c][j];
}

TorquePlantLanes Plant(const Params& p, Variant variant) {
  TorquePlantLanes plant;
  plant.variant = variant;
  const ModelConstants k(p);
  for (int j = 0; j < kLaneCount; ++j) plant.SetLane(j, k, Input{});
  return plant;
}

}  // namespace

void CalcTimeDerivativesMany(const Params& p, Variant variant, std::span<const double> x,
                             std::span<const double> u, std::span<double> xdot) {
  const std::size_t n = Rows(p, x.size(), u.size(), "CalcTimeDerivativesMany");
  if (xdot.size() != x.size())
    throw std::invalid_argument("CalcTimeDerivativesMany: output size does not match the states");
  TorquePlantLanes plant = Plant(p, variant);
  LaneVec z, dz;
  for (std::size_t row0 = 0; row0 < n; row0 += kLaneCount) {
    Load(plant, z, x, u, row0, n);
    CalcPlantLanes(plant, z, dz);
    Store(dz, xdot, row0, n);
  }
}

void Rk4StepsMany(const Params& p, Variant variant, std::span<double> x, std::span<const double> u,
                  double h, long steps) {
  const std::size_t n = Rows(p, x.size(), u.size(), "Rk4StepsMany");
  if (!(h > 0 && std::isfinite(h)) || steps < 0)
    throw std::invalid_argument("Rk4StepsMany: need a finite step h > 0 and steps >= 0");
  if (steps == 0) return;
  TorquePlantLanes plant = Plant(p, variant);
  std::array<LaneVec, 2> xb, fb;
  LaneScalar non_finite;
  for (std::size_t row0 = 0; row0 < n; row0 += kLaneCount) {
    Load(plant, xb[0], x, u, row0, n);
    CalcPlantLanes(plant, xb[0], fb[0]);
    int cur = 0;
    for (long k = 0; k < steps; ++k) {
      Rk4StepPlantLanes(plant, xb[cur], fb[cur], h, xb[1 - cur], fb[1 - cur], non_finite);
      cur = 1 - cur;
    }
    Store(xb[cur], x, row0, n);
  }
}

void Rk4Steps(const Params& p, Variant variant, State& x, const Input& u, double h, long steps) {
  ThrowIfErrors(Validate(p));
  const ModelConstants k(p);
  auto f = [&](double, const numerics::Vec<kStateSize>& s, numerics::Vec<kStateSize>& ds) {
    WriteTimeDerivatives(k, variant, StateT<double>(s), u, GeneralizedForces{}, ds);
  };
  numerics::Vec<kStateSize> z = x;
  for (long i = 0; i < steps; ++i) numerics::Rk4Step<kStateSize>(f, 0.0, z, h, z);
  x = z;
}

}  // namespace twip::sim
