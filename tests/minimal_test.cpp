// Minimal realisation of a channel, and the appendix's transfer functions through that generic
// path (the one `twip tf` prints).
#include "twip/linear/minimal.hpp"

#include <gtest/gtest.h>

#include "support/robots.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::linear {
namespace {

// diag(-1, -2, -3), b = (1, 1, 0), c = (1, 0, 1): mode -2 is unobservable, -3 uncontrollable, so
// the channel is 1/(s + 1), hidden in a random orthogonal change of coordinates.
TEST(MinimalChannel, RemovesUncontrollableAndUnobservableModes) {
  StateSpace d;
  d.A = Eigen::Vector3d(-1, -2, -3).asDiagonal();
  d.B = Eigen::Vector3d(1, 1, 0);
  d.C = Eigen::RowVector3d(1, 0, 1);
  d.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::Matrix3d Q =
      Eigen::Matrix3d(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  StateSpace s = d;
  s.A = Q * d.A * Q.transpose();
  s.B = Q * d.B;
  s.C = d.C * Q.transpose();
  const StateSpace m = MinimalChannel(s, 0, 0);
  ASSERT_EQ(m.states(), 1);
  EXPECT_NEAR(m.A(0, 0), -1.0, 1e-14);
  const TransferFunction tf = ToTransferFunction(m, 0, 0);
  ASSERT_EQ(tf.den.coeffs.size(), 2u);
  EXPECT_NEAR(tf.den.coeffs[1], 1.0, 1e-14);
  EXPECT_NEAR(tf.num.coeffs.back(), 1.0, 1e-14);
}

TEST(MinimalChannel, KeepsAMinimalSystem) {
  StateSpace s;  // double integrator with position output: already minimal
  s.A = (Eigen::Matrix2d() << 0, 1, 0, 0).finished();
  s.B = Eigen::Vector2d(0, 1);
  s.C = Eigen::RowVector2d(1, 0);
  s.D = Eigen::MatrixXd::Zero(1, 1);
  EXPECT_EQ(MinimalChannel(s, 0, 0).states(), 2);
}

// The full voltage-driven model of preset appendix-a has 11 states; its V_r channels reduce to
// the printed orders 5, 4, 3 and coefficients (A45)-(A47) to four significant digits. The
// second denominator coefficient is R/L = 474.0 for both (printed 473.8 and 474.2: no friction
// value gives both, see docs/appendix-a-audit.md).
TEST(MinimalChannel, AppendixTransferFunctionsFromTheFullModel) {
  const Params& p = test::RobotA();
  const drive::MotorParams& m = test::MotorA();
  const auto op = FindEquilibrium(p, m, Variant::kModified);
  const StateSpace sys = LinearizeVoltagePlant(p, m, Variant::kModified, op.x, op.v);
  ASSERT_EQ(sys.states(), 11);
  const int vr = InputIndex(sys, "V2");
  auto tf = [&](const char* out) {
    return ToTransferFunction(MinimalChannel(sys, vr, OutputIndex(sys, out)), 0, 0);
  };
  auto expect4 = [](const std::vector<double>& got, const std::vector<double>& printed) {
    ASSERT_EQ(got.size(), printed.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (printed[i] == 0) {
        EXPECT_EQ(got[i], 0.0) << i;
      } else {
        EXPECT_NEAR(got[i], printed[i], 5e-4 * std::abs(printed[i])) << i;  // 4 digits
      }
    }
  };
  const double rl = m.R / m.L;
  const TransferFunction g11 = tf("wheel_angle"), g21 = tf("gamma"), g31 = tf("theta");
  expect4(g11.num.coeffs, {2.963e4, 0, -3.003e5});
  expect4(g11.den.coeffs, {1, rl, 4402, -5994, -3.423e4, 0});
  expect4(g21.num.coeffs, {-9106, 0});
  expect4(g21.den.coeffs, {1, rl, 4402, -5994, -3.423e4});
  expect4(g31.num.coeffs, {2.117e4});
  expect4(g31.den.coeffs, {1, rl, 2955, 0});
}

}  // namespace
}  // namespace twip::linear
