// The inputs of an open-loop run (sim::InputSignal): constant, step and series channels, their
// breakpoints, and the time they spend beyond a limit, against values worked out by hand.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "twip/sim/input.hpp"

namespace twip {
namespace {

TEST(InputSignal, Constant) {
  sim::InputSignal in;
  in.value1 = 0.5;
  in.value2 = -0.25;
  EXPECT_EQ(in.At(-1).ch1, 0.5);
  EXPECT_EQ(in.At(7).ch2, -0.25);
  EXPECT_TRUE(in.Breakpoints(0, 10).empty());
}

TEST(InputSignal, Step) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kStep;
  in.t_step = 1.0;
  in.before1 = 0.1;
  in.before2 = 0.2;
  in.value1 = 1.1;
  in.value2 = 1.2;
  EXPECT_EQ(in.At(0.999).ch1, 0.1);
  EXPECT_EQ(in.At(0.999).ch2, 0.2);
  EXPECT_EQ(in.At(1.0).ch1, 1.1);  // the new value from t_step on
  EXPECT_EQ(in.At(5.0).ch2, 1.2);
  EXPECT_EQ(in.Breakpoints(0, 2), std::vector<double>{1.0});
  EXPECT_TRUE(in.Breakpoints(1, 2).empty());  // open interval
  EXPECT_TRUE(in.Breakpoints(0, 1).empty());
}

sim::InputSignal Series(bool hold) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kSeries;
  in.times = {0, 1, 3};
  in.series1 = {0, 2, -2};
  in.series2 = {1, 1, 5};
  in.hold = hold;
  return in;
}

TEST(InputSignal, SeriesLinear) {
  const sim::InputSignal in = Series(false);
  EXPECT_EQ(in.At(0.5).ch1, 1.0);  // midpoints
  EXPECT_EQ(in.At(2.0).ch1, 0.0);
  EXPECT_EQ(in.At(2.0).ch2, 3.0);
  EXPECT_EQ(in.At(1.5).ch2, 2.0);
  EXPECT_EQ(in.At(1.0).ch1, 2.0);  // samples exactly
  EXPECT_EQ(in.At(3.0).ch2, 5.0);
  EXPECT_EQ(in.At(-4.0).ch1, 0.0);  // clamped to the end values
  EXPECT_EQ(in.At(-4.0).ch2, 1.0);
  EXPECT_EQ(in.At(99.0).ch1, -2.0);
  EXPECT_EQ(in.At(99.0).ch2, 5.0);
}

TEST(InputSignal, SeriesHold) {
  const sim::InputSignal in = Series(true);
  EXPECT_EQ(in.At(0.0).ch1, 0.0);
  EXPECT_EQ(in.At(0.999).ch1, 0.0);
  EXPECT_EQ(in.At(1.0).ch1, 2.0);
  EXPECT_EQ(in.At(2.9).ch2, 1.0);
  EXPECT_EQ(in.At(3.0).ch2, 5.0);
  EXPECT_EQ(in.At(-1.0).ch2, 1.0);
  EXPECT_EQ(in.At(10.0).ch1, -2.0);
}

TEST(InputSignal, SeriesBreakpoints) {
  const sim::InputSignal in = Series(false);
  EXPECT_EQ(in.Breakpoints(-1, 10), (std::vector<double>{0, 1, 3}));
  EXPECT_EQ(in.Breakpoints(0, 3), std::vector<double>{1});  // open interval
  EXPECT_EQ(in.Breakpoints(0.5, 2), std::vector<double>{1});
  EXPECT_TRUE(in.Breakpoints(1.5, 2.5).empty());
  EXPECT_TRUE(in.Breakpoints(5, 1).empty());
  EXPECT_EQ(Series(true).Breakpoints(-1, 10), (std::vector<double>{0, 1, 3}));
}

TEST(InputSignal, SingleSampleSeriesIsConstant) {
  sim::InputSignal in;
  in.kind = sim::InputSignal::Kind::kSeries;
  in.times = {2};
  in.series1 = {0.5};
  in.series2 = {0.7};
  EXPECT_EQ(in.At(0).ch1, 0.5);
  EXPECT_EQ(in.At(9).ch2, 0.7);
}

// The measure of {t : |ch1| > limit or |ch2| > limit}, worked out by hand from the piecewise
// linear (or constant) channels.
TEST(InputSignal, TimeBeyondALimit) {
  constexpr double kTol = 1e-14;
  sim::InputSignal c;
  c.value1 = 5;
  EXPECT_NEAR(c.TimeBeyond(2, 0, 0.5), 0.5, kTol);
  EXPECT_EQ(c.TimeBeyond(5, 0, 0.5), 0.0);  // strictly beyond, as the clamp
  EXPECT_EQ(c.TimeBeyond(std::numeric_limits<double>::infinity(), 0, 1), 0.0);
  EXPECT_EQ(c.TimeBeyond(2, 1, 1), 0.0);
  sim::InputSignal s;
  s.kind = sim::InputSignal::Kind::kStep;
  s.t_step = 1;
  s.value2 = -3;
  EXPECT_NEAR(s.TimeBeyond(2, 0, 5), 4.0, kTol);
  EXPECT_NEAR(s.TimeBeyond(2, 2, 5), 3.0, kTol);
  EXPECT_EQ(s.TimeBeyond(2, 0, 1), 0.0);
  // Linear: ch1 = 2t on [0, 1], 2 - 2(t - 1) on [1, 3], -2 after; ch2 = 1 on [0, 1],
  // 1 + 2(t - 1) on [1, 3], 5 after.
  //   limit 1:   ch1 on (0.5, 1.5) and (2.5, 4], ch2 on (1, 4]: union (0.5, 4], 3.5 s.
  //   limit 1.5: ch1 on (0.75, 1.25) and (2.75, 4], ch2 on (1.25, 4]: (0.75, 4] less the point
  //              1.25, 3.25 s.
  //   limit 4:   ch1 never, ch2 on (2.5, 4]: 1.5 s.
  const sim::InputSignal lin = Series(false);
  EXPECT_NEAR(lin.TimeBeyond(1, 0, 4), 3.5, kTol);
  EXPECT_NEAR(lin.TimeBeyond(1.5, 0, 4), 3.25, kTol);
  EXPECT_NEAR(lin.TimeBeyond(4, 0, 4), 1.5, kTol);
  EXPECT_NEAR(lin.TimeBeyond(1, 0, 1.2), 0.7, kTol);
  // Hold: ch1 = 0, 2, -2 from t = 0, 1, 3; ch2 = 1, 1, 5: beyond 1 from t = 1 on.
  EXPECT_NEAR(Series(true).TimeBeyond(1, 0, 4), 3.0, kTol);
  EXPECT_NEAR(Series(true).TimeBeyond(2, 0, 4), 1.0, kTol);
}

}  // namespace
}  // namespace twip
