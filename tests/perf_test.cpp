// The speed-related guarantees of the fixed-size path: no heap allocation inside an integration
// step, subnormals flushed during a solve, and the inline sin/cos used by the equations of motion
// agreeing with the C library's to 1 ulp. (The timings themselves are in bench/, not here.)
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <vector>

#include "twip/model/dynamics.hpp"
#include "twip/numerics/trig.hpp"
#include "twip/numerics/ode.hpp"

// ---- allocation counting: every global operator new, and (glibc) every malloc ----
// The replacements below allocate with malloc, so free is the matching release.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#ifdef __GLIBC__
// Eigen's dynamic-size storage calls malloc, not operator new: count malloc as well.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
#endif

namespace twip {
namespace {

using numerics::SinCos;
using numerics::SinCos2;
using numerics::SinCosT;
using numerics::kSinCosFastLimit;
using numerics::kSinCosQuarterLimit;
using V9 = numerics::Vec<kStateSize>;

struct RobotRhs {
  ModelConstants k;
  void operator()(double, const V9& x, V9& dx) const {
    dx = CalcTimeDerivatives(k, Variant::kModified, State(x), Input{0.1, -0.1});
  }
};

TEST(NoAllocation, CountingWorks) {
  const long before = g_allocations.load();
  auto* p = new int(3);
  void* m = std::malloc(16);
  const long after = g_allocations.load();
  delete p;
  std::free(m);
#ifdef __GLIBC__
  EXPECT_GE(after - before, 2);
#else
  EXPECT_GE(after - before, 1);
#endif
}

TEST(NoAllocation, Rk4StepsOfTheRobot) {
  const RobotRhs f{ModelConstants(FindPreset("ghaffari2015")->params)};
  V9 x = Table6InitialState();
  const long before = g_allocations.load();
  for (int i = 0; i < 10'000; ++i) numerics::Rk4Step<kStateSize>(f, 1e-3 * i, x, 1e-3, x);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(x.allFinite());
}

TEST(NoAllocation, DormandPrinceStepsOfTheRobot) {
  const RobotRhs f{ModelConstants(FindPreset("ghaffari2015")->params)};
  numerics::DormandPrince54<kStateSize> dp(1e-10, 1e-12);
  dp.Reset(f, 0.0, V9(Table6InitialState()));
  V9 out;
  const long before = g_allocations.load();
  for (int i = 0; i < 10'000; ++i) {
    const double err = dp.TryStep(f, 1e-3);
    ASSERT_LE(err, 1.0);
    dp.Accept();
    dp.Interpolate(dp.t() - 5e-4, out);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

// The whole solver allocates only for its result (a fixed amount), not per step.
TEST(NoAllocation, SolveOdeAllocationsDoNotGrowWithTheNumberOfSteps) {
  const RobotRhs f{ModelConstants(FindPreset("ghaffari2015")->params)};
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kRk4;
  opt.step = 1e-3;
  auto count = [&](double t1) {
    const long before = g_allocations.load();
    const numerics::OdeResult<kStateSize> r =
        numerics::SolveOde<kStateSize>(f, 0.0, t1, V9(Table6InitialState()), opt);
    EXPECT_EQ(r.status, numerics::OdeStatus::kCompleted);
    return g_allocations.load() - before;
  };
  EXPECT_EQ(count(1.0), count(20.0));
  opt.method = numerics::Method::kDormandPrince54;
  opt.rtol = 1e-10;
  EXPECT_EQ(count(1.0), count(20.0));
}

// ---- subnormals ----
#ifdef __SSE__
TEST(Subnormals, FlushedInsideSolveOdeAndRestoredAfter) {
  const bool before = numerics::ScopedFlushDenormals::Active();
  bool active_inside = false;
  volatile double tiny = DBL_MIN;  // smallest normal; tiny / 4 is subnormal
  double product_inside = -1;
  auto f = [&](double, const numerics::Vec<1>& x, numerics::Vec<1>& dx) {
    active_inside = numerics::ScopedFlushDenormals::Active();
    product_inside = tiny / 4;
    dx = -x;
  };
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kRk4;
  opt.step = 0.1;
  numerics::SolveOde<1>(f, 0.0, 1.0, numerics::Vec<1>(1.0), opt);
  EXPECT_TRUE(active_inside);
  EXPECT_EQ(product_inside, 0.0);  // flushed, not the subnormal DBL_MIN / 4
  EXPECT_EQ(numerics::ScopedFlushDenormals::Active(), before);
  EXPECT_GT(tiny / 4, 0.0) << "the caller's mode (no flushing by default) is restored";
}

// A decaying state never becomes subnormal: with FTZ an increment below DBL_MIN is zero, so the
// state stops decaying at ~DBL_MIN/h (1e-306 here: zero for every purpose) instead of crawling
// through the slow subnormal range down to 0.
TEST(Subnormals, DecayingStateNeverBecomesSubnormal) {
  auto f = [](double, const numerics::Vec<2>& x, numerics::Vec<2>& dx) { dx = -x; };
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kRk4;
  opt.step = 0.01;
  std::vector<double> grid;
  for (int i = 0; i <= 760; ++i) grid.push_back(i);
  long subnormal = 0;
  auto observer = [&](double, const numerics::Vec<2>& x) {
    for (const double v : x) subnormal += std::fpclassify(v) == FP_SUBNORMAL;
  };
  // e^-760 = 1e-330 would be below the smallest subnormal.
  const auto r =
      numerics::SolveOde<2>(f, 0.0, 760.0, numerics::Vec<2>(1.0, -1.0), opt, grid, observer);
  EXPECT_EQ(r.status, numerics::OdeStatus::kCompleted);
  EXPECT_EQ(subnormal, 0);
  for (const double v : r.x_final) {
    EXPECT_NE(std::fpclassify(v), FP_SUBNORMAL);
    EXPECT_LT(std::abs(v), 1e-300);
  }
}
#endif

// ---- the inline sin/cos ----
double UlpDistance(double a, double b) {
  if (a == b) return 0;
  return std::abs(a - b) / std::abs(std::nextafter(b, 2 * b) - b);
}

TEST(SinCos, WithinOneUlpOfLibmOnRandomArguments) {
  std::mt19937_64 rng(20240611);
  double worst_s = 0, worst_c = 0;
  for (const double range : {1.0, 10.0, 1e3, 1e5}) {
    std::uniform_real_distribution<double> d(-range, range);
    for (int i = 0; i < 200'000; ++i) {
      const double x = d(rng);
      const SinCosT<double> sc = SinCos(x);
      worst_s = std::max(worst_s, UlpDistance(sc.s, std::sin(x)));
      worst_c = std::max(worst_c, UlpDistance(sc.c, std::cos(x)));
    }
  }
  EXPECT_LE(worst_s, 1.0);
  EXPECT_LE(worst_c, 1.0);
  std::cout << "max distance to libm: sin " << worst_s << " ulp, cos " << worst_c << " ulp\n";
}

// Below kSinCosQuarterLimit SinCos skips the reduction; that must change no bit.
TEST(SinCos, SmallArgumentsSkipTheReductionBitForBit) {
  const auto bits = [](double d) { return std::bit_cast<std::uint64_t>(d); };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-kSinCosQuarterLimit, kSinCosQuarterLimit);
  std::vector<double> xs = {0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-160, -1e-8, kSinCosQuarterLimit,
                            -kSinCosQuarterLimit, std::nextafter(kSinCosQuarterLimit, 0.0)};
  for (int i = 0; i < 1'000'000; ++i) xs.push_back(d(rng));
  for (const double x : xs) {
    double s_full, c_full, s_small, c_small;
    numerics::detail::SinCosKernel<double, std::uint64_t>(x, s_full, c_full);
    numerics::detail::SinCosSmall(x, s_small, c_small);
    ASSERT_EQ(bits(s_small), bits(s_full)) << x;
    ASSERT_EQ(bits(c_small), bits(c_full)) << x;
    // The public paths: one angle, and two in one pass (small with small, small with large).
    ASSERT_EQ(bits(SinCos(x).s), bits(s_full)) << x;
    const auto [a, b] = SinCos2(x, 3.0 + x);
    ASSERT_EQ(bits(a.s), bits(s_full)) << x;
    ASSERT_EQ(bits(a.c), bits(c_full)) << x;
    ASSERT_EQ(bits(b.s), bits(SinCos(3.0 + x).s)) << x;
    const auto [p, q] = SinCos2(x, -x);
    ASSERT_EQ(bits(p.c), bits(c_full)) << x;
    ASSERT_EQ(bits(q.s), bits(SinCos(-x).s)) << x;
  }
}

TEST(SinCos, SpecialArguments) {
  const double pi = std::numbers::pi;
  // Near multiples of pi/2 (where the reduction cancels) the absolute error stays at 1e-16 scale.
  for (int k = -64; k <= 64; ++k) {
    for (const double dx : {0.0, 1e-12, -1e-9, 3e-7}) {
      const double x = k * (pi / 4) + dx;
      const SinCosT<double> sc = SinCos(x);
      EXPECT_NEAR(sc.s, std::sin(x), 2.3e-16) << x;
      EXPECT_NEAR(sc.c, std::cos(x), 2.3e-16) << x;
    }
  }
  for (const double x : {0.0, 1e-300, -1e-20, 1e-8, 0.5, -0.785398, 2.0}) {
    EXPECT_LE(UlpDistance(SinCos(x).s, std::sin(x)), 1.0) << x;
    EXPECT_LE(UlpDistance(SinCos(x).c, std::cos(x)), 1.0) << x;
  }
  EXPECT_EQ(SinCos(0.0).s, 0.0);
  EXPECT_EQ(SinCos(0.0).c, 1.0);
  // Beyond the fast range and at non-finite arguments it is the library's sin/cos.
  for (const double x : {kSinCosFastLimit * 1.5, -3e7, 1e300}) {
    EXPECT_EQ(SinCos(x).s, std::sin(x));
    EXPECT_EQ(SinCos(x).c, std::cos(x));
  }
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(SinCos(inf).s));
  EXPECT_TRUE(std::isnan(SinCos(-inf).c));
  EXPECT_TRUE(std::isnan(SinCos(std::nan("")).s));
  // sin^2 + cos^2 = 1 to round-off.
  for (double x = -20; x < 20; x += 0.0123) {
    const SinCosT<double> sc = SinCos(x);
    EXPECT_NEAR(sc.s * sc.s + sc.c * sc.c, 1.0, 4e-16) << x;
  }
}

}  // namespace
}  // namespace twip
