// The speed-related guarantees of the fixed-size path: no heap allocation inside an integration
// step, subnormals flushed during a solve, and the inline sin/cos used by the equations of motion
// agreeing with the C library's to 1 ulp. (The timings themselves are in bench/, not here.) The
// allocation counter (support/allocation_counter.cpp) is compiled into this executable alone, so
// every no-allocation test is here.
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "support/allocation_counter.hpp"
#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/numerics/trig.hpp"

namespace twip {
namespace {

using namespace twip::test;
using V9 = numerics::Vec<kStateSize>;

struct RobotRhs {
  ModelConstants k;
  void operator()(double, const V9& x, V9& dx) const {
    dx = CalcTimeDerivatives(k, Variant::kModified, State(x), Input{0.1, -0.1});
  }
};

TEST(NoAllocation, CountingWorks) {
  const long before = AllocationCount();
  auto* p = new int(3);
  void* m = std::malloc(16);
  // The pointers escape, so that the compiler may not leave the allocations out (it may omit a
  // new-expression or a malloc whose memory is never used).
  asm volatile("" : : "r"(p), "r"(m) : "memory");
  const long after = AllocationCount();
  delete p;
  std::free(m);
#ifdef __GLIBC__
  EXPECT_GE(after - before, 2);
#else
  EXPECT_GE(after - before, 1);
#endif
}

TEST(NoAllocation, Rk4StepsOfTheRobot) {
  const RobotRhs f{ModelConstants(Table5())};
  V9 x = Table6InitialState();
  const long before = AllocationCount();
  for (int i = 0; i < 10'000; ++i) numerics::Rk4Step<kStateSize>(f, 1e-3 * i, x, 1e-3, x);
  EXPECT_EQ(AllocationCount() - before, 0);
  EXPECT_TRUE(x.allFinite());
}

TEST(NoAllocation, DormandPrinceStepsOfTheRobot) {
  const RobotRhs f{ModelConstants(Table5())};
  numerics::DormandPrince54<kStateSize> dp(1e-10, 1e-12);
  dp.Reset(f, 0.0, V9(Table6InitialState()));
  V9 out;
  const long before = AllocationCount();
  for (int i = 0; i < 10'000; ++i) {
    const double err = dp.TryStep(f, 1e-3);
    ASSERT_LE(err, 1.0);
    dp.Accept();
    dp.Interpolate(dp.t() - 5e-4, out);
  }
  EXPECT_EQ(AllocationCount() - before, 0);
}

// The whole solver allocates only for its result (a fixed amount), not per step.
TEST(NoAllocation, SolveOdeAllocationsDoNotGrowWithTheNumberOfSteps) {
  const RobotRhs f{ModelConstants(Table5())};
  numerics::OdeOptions opt;
  opt.method = numerics::Method::kRk4;
  opt.step = 1e-3;
  auto count = [&](double t1) {
    const long before = AllocationCount();
    const numerics::OdeResult<kStateSize> r =
        numerics::SolveOde<kStateSize>(f, 0.0, t1, V9(Table6InitialState()), opt);
    EXPECT_EQ(r.status, numerics::OdeStatus::kCompleted);
    return AllocationCount() - before;
  };
  EXPECT_EQ(count(1.0), count(20.0));
  opt.method = numerics::Method::kDormandPrince54;
  opt.rtol = 1e-10;
  EXPECT_EQ(count(1.0), count(20.0));
}

// x'' = -x as (x, v).
struct OscillatorRhs {
  void operator()(double, const numerics::Vec<2>& x, numerics::Vec<2>& d) const {
    d[0] = x[1];
    d[1] = -x[0];
  }
};

TEST(Steppers, DoNotAllocate) {
  // Fixed-size vectors and a template rhs: zero heap allocations, in the building blocks and in
  // whole solves without events (whatever the number of steps).
  const OscillatorRhs f;
  numerics::OdeOptions dp54;
  dp54.method = numerics::Method::kDormandPrince54;
  dp54.rtol = 1e-10;
  dp54.atol = 1e-14;
  dp54.step = 0;
  numerics::OdeOptions rk4;
  rk4.method = numerics::Method::kRk4;
  rk4.step = 1e-3;
  const long before = AllocationCount();
  numerics::Vec<2> x{1.0, 0.0};
  for (int i = 0; i < 100; ++i) numerics::Rk4Step<2>(f, 0.01 * i, x, 0.01, x);
  numerics::DormandPrince54<2> dp;
  dp.Reset(f, 0.0, x);
  for (int i = 0; i < 100; ++i) {
    if (dp.TryStep(f, 0.01) <= 1) dp.Accept();
  }
  numerics::OdeResult<2> r = numerics::SolveOde<2>(f, 0.0, 50.0, x, dp54);
  r = numerics::SolveOde<2>(f, 0.0, 50.0, x, rk4);
  EXPECT_EQ(AllocationCount() - before, 0);
  // With an event (cold path), the allocations are set-up only: independent of the step count.
  const std::vector<numerics::OdeEvent<2>> ev{
      {"never", [](double, const numerics::Vec<2>&) { return 1.0; }, 0, true}};
  auto count = [&](double t1) {
    const long b = AllocationCount();
    numerics::SolveOde<2>(f, 0.0, t1, x, dp54, ev);
    return AllocationCount() - b;
  };
  EXPECT_EQ(count(1.0), count(100.0));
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
      const numerics::SinCosT<double> sc = numerics::SinCos(x);
      worst_s = std::max(worst_s, UlpDistance(sc.s, std::sin(x)));
      worst_c = std::max(worst_c, UlpDistance(sc.c, std::cos(x)));
    }
  }
  EXPECT_LE(worst_s, 1.0);
  EXPECT_LE(worst_c, 1.0);
  RecordProperty("sin_ulp_to_libm", Sci(worst_s));
  RecordProperty("cos_ulp_to_libm", Sci(worst_c));
}

// Below numerics::kSinCosQuarterLimit SinCos skips the reduction; that must change no bit.
TEST(SinCos, SmallArgumentsSkipTheReductionBitForBit) {
  const auto bits = [](double d) { return std::bit_cast<std::uint64_t>(d); };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-numerics::kSinCosQuarterLimit,
                                           numerics::kSinCosQuarterLimit);
  std::vector<double> xs = {0.0,
                            -0.0,
                            5e-324,
                            -5e-324,
                            1e-300,
                            1e-160,
                            -1e-8,
                            numerics::kSinCosQuarterLimit,
                            -numerics::kSinCosQuarterLimit,
                            std::nextafter(numerics::kSinCosQuarterLimit, 0.0)};
  for (int i = 0; i < 1'000'000; ++i) xs.push_back(d(rng));
  for (const double x : xs) {
    double s_full, c_full, s_small, c_small;
    numerics::detail::SinCosKernel<double, std::uint64_t>(x, s_full, c_full);
    numerics::detail::SinCosSmall(x, s_small, c_small);
    ASSERT_EQ(bits(s_small), bits(s_full)) << x;
    ASSERT_EQ(bits(c_small), bits(c_full)) << x;
    // The public paths: one angle, and two in one pass (small with small, small with large).
    ASSERT_EQ(bits(numerics::SinCos(x).s), bits(s_full)) << x;
    const auto [a, b] = numerics::SinCos2(x, 3.0 + x);
    ASSERT_EQ(bits(a.s), bits(s_full)) << x;
    ASSERT_EQ(bits(a.c), bits(c_full)) << x;
    ASSERT_EQ(bits(b.s), bits(numerics::SinCos(3.0 + x).s)) << x;
    const auto [p, q] = numerics::SinCos2(x, -x);
    ASSERT_EQ(bits(p.c), bits(c_full)) << x;
    ASSERT_EQ(bits(q.s), bits(numerics::SinCos(-x).s)) << x;
  }
}

TEST(SinCos, SpecialArguments) {
  const double pi = std::numbers::pi;
  // Near multiples of pi/2 (where the reduction cancels) the absolute error stays at 1e-16 scale.
  for (int k = -64; k <= 64; ++k) {
    for (const double dx : {0.0, 1e-12, -1e-9, 3e-7}) {
      const double x = k * (pi / 4) + dx;
      const numerics::SinCosT<double> sc = numerics::SinCos(x);
      EXPECT_NEAR(sc.s, std::sin(x), 2.3e-16) << x;
      EXPECT_NEAR(sc.c, std::cos(x), 2.3e-16) << x;
    }
  }
  for (const double x : {0.0, 1e-300, -1e-20, 1e-8, 0.5, -0.785398, 2.0}) {
    EXPECT_LE(UlpDistance(numerics::SinCos(x).s, std::sin(x)), 1.0) << x;
    EXPECT_LE(UlpDistance(numerics::SinCos(x).c, std::cos(x)), 1.0) << x;
  }
  EXPECT_EQ(numerics::SinCos(0.0).s, 0.0);
  EXPECT_EQ(numerics::SinCos(0.0).c, 1.0);
  // Beyond the fast range and at non-finite arguments it is the library's sin/cos.
  for (const double x : {numerics::kSinCosFastLimit * 1.5, -3e7, 1e300}) {
    EXPECT_EQ(numerics::SinCos(x).s, std::sin(x));
    EXPECT_EQ(numerics::SinCos(x).c, std::cos(x));
  }
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(numerics::SinCos(inf).s));
  EXPECT_TRUE(std::isnan(numerics::SinCos(-inf).c));
  EXPECT_TRUE(std::isnan(numerics::SinCos(std::nan("")).s));
  // sin^2 + cos^2 = 1 to round-off.
  for (double x = -20; x < 20; x += 0.0123) {
    const numerics::SinCosT<double> sc = numerics::SinCos(x);
    EXPECT_NEAR(sc.s * sc.s + sc.c * sc.c, 1.0, 4e-16) << x;
  }
}

}  // namespace
}  // namespace twip
