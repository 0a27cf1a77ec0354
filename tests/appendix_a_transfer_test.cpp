// The transfer functions of appendix A from twip's linear models of the appendix-a robot: the
// printed (A45)-(A47) of the motor-driven plant, which back-EMF convention they use, the
// symmetry between the motors, and the loop transfer functions H_c, G_m, H_v, H_d and G_t of the
// torque plant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip {
namespace {

using namespace twip::test;
using drive::BackEmfSide;
using drive::MotorParams;
using linear::Complex;
using linear::StateSpace;

// Coordinates z = T x that separate the forward/pitch and the yaw subsystems: the mean and the
// half-difference (2 - 1) of the wheel angles and, if present, of the currents, in the rows of
// phi1/phi2 and i1/i2. T and its inverse are both exact in binary.
struct Coordinates {
  Eigen::MatrixXd T, Ti;
};

Coordinates MeanDifference(int n) {
  Coordinates c{Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n)};
  for (auto [a, b] :
       {std::pair{int(kPhi1), int(kPhi2)}, std::pair{int(drive::kI1), int(drive::kI2)}}) {
    if (b >= n) continue;
    c.T(a, a) = 0.5, c.T(a, b) = 0.5;   // mean
    c.T(b, a) = -0.5, c.T(b, b) = 0.5;  // half difference
    c.Ti(a, a) = 1, c.Ti(a, b) = -1;    // x_a = mean - half difference
    c.Ti(b, a) = 1, c.Ti(b, b) = 1;     // x_b = mean + half difference
  }
  return c;
}

// The SISO system from input combination b_in (of sys's inputs) to the output row c_out (over
// sys's states), restricted to the z coordinates `keep` after checking that they form an
// invariant subsystem (no z_keep' depends on another z) that the output sees alone. Its transfer
// function is the channel's with the modes it cannot see cancelled: the form the appendix prints.
StateSpace Restrict(const StateSpace& sys, const Coordinates& z, const std::vector<int>& keep,
                    const Eigen::VectorXd& b_in, const Eigen::RowVectorXd& c_out) {
  const Eigen::MatrixXd Az = z.T * sys.A * z.Ti;
  const Eigen::VectorXd bz = z.T * sys.B * b_in;
  const Eigen::RowVectorXd cz = c_out * z.Ti;
  const double round_off = 1e-14 * Az.cwiseAbs().maxCoeff();
  const int n = static_cast<int>(keep.size());
  StateSpace r;
  r.A.resize(n, n);
  r.B.resize(n, 1);
  r.C.resize(1, n);
  r.D = Eigen::MatrixXd::Zero(1, 1);
  std::vector<bool> kept(sys.states(), false);
  for (int k : keep) kept[k] = true;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < sys.states(); ++j) {
      if (!kept[j]) {
        EXPECT_LE(std::abs(Az(keep[i], j)), round_off) << keep[i] << " depends on " << j;
      }
    }
    for (int j = 0; j < n; ++j) r.A(i, j) = Az(keep[i], keep[j]);
    r.B(i, 0) = bz[keep[i]];
    r.C(0, i) = cz[keep[i]];
  }
  for (int j = 0; j < sys.states(); ++j) {
    if (!kept[j]) {
      EXPECT_EQ(cz[j], 0.0) << "output sees state " << j;
    }
  }
  return r;
}

Eigen::RowVectorXd Row(const StateSpace& sys, int output) { return sys.C.row(output); }

Eigen::VectorXd Unit(int n, int i) { return Eigen::VectorXd::Unit(n, i); }

// Four significant digits of a printed coefficient: half a unit in its 4th digit.
double FourDigits(double printed) {
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(printed))) - 3);
}

void ExpectPrinted(const linear::Polynomial& p, const std::vector<double>& printed,
                   const char* what) {
  ASSERT_EQ(p.coeffs.size(), printed.size()) << what;
  for (std::size_t k = 0; k < printed.size(); ++k) {
    if (printed[k] == 0) {
      EXPECT_EQ(p.coeffs[k], 0.0) << what << " coefficient " << k;
    } else {
      EXPECT_NEAR(p.coeffs[k], printed[k], FourDigits(printed[k])) << what << " coefficient " << k;
    }
  }
}

class AppendixTransferFunctions : public ::testing::Test {
 protected:
  void SetUp() override {
    const linear::VoltageOperatingPoint op =
        linear::FindEquilibrium(RobotA(), MotorA(), Variant::kModified);
    sys = linear::LinearizeVoltagePlant(RobotA(), MotorA(), Variant::kModified, op.x, op.v);
    T = MeanDifference(11);
  }
  static constexpr int kVl = 0, kVr = 1;  // V1 = V_l drives wheel 1 (left), V2 = V_r wheel 2
  StateSpace sys;
  Coordinates T;
  // Forward/pitch subsystem: gamma, mean wheel angle, u, gamma', mean current (in z = T x).
  const std::vector<int> forward{kGamma, kPhi1, kU, kGammaDot, drive::kI1};
  const std::vector<int> pitch{kGamma, kU, kGammaDot, drive::kI1};
  // Yaw subsystem: theta, theta', half-difference current.
  const std::vector<int> yaw{kTheta, kThetaDot, drive::kI2};
};

// (A45)-(A47) with the back-EMF on the wheel side (the preset; the motor-shaft EMF would give
// s^4 + 474.0 s^3 + 1.324e5 s^2 - 5994 s - 1.027e6 and s^3 + 474.0 s^2 + 8.865e4 s).
//
// Every printed coefficient is matched to four significant digits except the second of each
// denominator: printed 473.8 in (A45)/(A46) and 474.2 in (A47), where the plant gives
// 473.99998 = R/L exactly (with f_bw = 0 it is minus the trace of A). No single friction value
// explains both: f_bw = -0.0026 (negative) would give 473.8 but move 4402 to 4307, f_bw = +0.0039
// would give 474.2 but move 2955 to 3050. Both printed values are 474 to three significant
// digits, so each is tested against its own value to +-0.25 (the data allow no more), and the
// coefficient against R/L to 1e-10. The printed "-7.894e-11 s" in (A45) is round-off of a zero
// coefficient: ours is exactly 0 after ToTransferFunction's clean-up.
TEST_F(AppendixTransferFunctions, ReproduceA45ToA47) {
  using namespace tab1;
  const int wheel = linear::OutputIndex(sys, "wheel_angle");
  const int gamma = linear::OutputIndex(sys, "gamma");
  const int theta = linear::OutputIndex(sys, "theta");
  const auto g11 =
      linear::ToTransferFunction(Restrict(sys, T, forward, Unit(2, kVr), Row(sys, wheel)), 0, 0);
  const auto g21 =
      linear::ToTransferFunction(Restrict(sys, T, pitch, Unit(2, kVr), Row(sys, gamma)), 0, 0);
  const auto g31 =
      linear::ToTransferFunction(Restrict(sys, T, yaw, Unit(2, kVr), Row(sys, theta)), 0, 0);
  RecordProperty("G11", linear::FormatTransferFunction(g11, 8));
  RecordProperty("G21", linear::FormatTransferFunction(g21, 8));
  RecordProperty("G31", linear::FormatTransferFunction(g31, 8));

  ExpectPrinted(g11.num, {2.963e4, 0, -3.003e5}, "G11 num");  // printed -7.894e-11 s: round-off
  ExpectPrinted(g21.num, {-9106, 0}, "G21 num");
  ExpectPrinted(g31.num, {2.117e4}, "G31 num");
  const double R_over_L = R / L;
  ASSERT_EQ(g11.den.coeffs.size(), 6u);
  ASSERT_EQ(g21.den.coeffs.size(), 5u);
  ASSERT_EQ(g31.den.coeffs.size(), 4u);
  for (const auto* den : {&g11.den, &g21.den}) {
    EXPECT_NEAR(den->coeffs[1], 473.8, 0.25);
    EXPECT_NEAR(den->coeffs[1], R_over_L, 1e-10 * R_over_L);
  }
  EXPECT_NEAR(g31.den.coeffs[1], 474.2, 0.25);
  EXPECT_NEAR(g31.den.coeffs[1], R_over_L, 1e-10 * R_over_L);
  // The other coefficients to four digits (the 2nd is replaced by its measured value).
  ExpectPrinted(g11.den, {1, g11.den.coeffs[1], 4402, -5994, -3.423e4, 0}, "G11 den");
  ExpectPrinted(g21.den, {1, g21.den.coeffs[1], 4402, -5994, -3.423e4}, "G21 den");
  ExpectPrinted(g31.den, {1, g31.den.coeffs[1], 2955, 0}, "G31 den");
}

// The measured claim above for the one physical sign: f_bw = b_axle = 0.0039 lifts the yaw's
// R/L to the printed 474.2 but moves 2955 to 3050 and pushes the pitch's 474.0 further from its
// printed 473.8 (a negative f_bw, which Validate rejects, would be needed for that one).
TEST_F(AppendixTransferFunctions, NoFrictionValueExplainsBoth4738And4742) {
  Params p = RobotA();
  p.b_axle = 0.0039;
  const StateSpace s =
      linear::LinearizeVoltagePlant(p, MotorA(), Variant::kModified, Eigen::VectorXd::Zero(11), {});
  const auto g31 =
      linear::ToTransferFunction(Restrict(s, T, yaw, Unit(2, kVr), Row(s, kTheta)), 0, 0);
  const auto g21 =
      linear::ToTransferFunction(Restrict(s, T, pitch, Unit(2, kVr), Row(s, kGamma)), 0, 0);
  EXPECT_NEAR(g31.den.coeffs[1], 474.2, FourDigits(474.2));
  EXPECT_NEAR(g31.den.coeffs[2], 3050, 1);  // printed: 2955
  EXPECT_GT(g21.den.coeffs[1], 474.2);      // printed: 473.8
}

// Which back-EMF convention the printed TFs use. The yaw channel has a closed form: with the
// half-difference current i_h = (i2 - i1)/2, J_yaw theta'' = (W/r) n1 K_t i_h and
// L i_h' = V_h - R i_h - k_e (W/2r) theta', so its denominator is
// s^3 + (R/L) s^2 + W^2 n1 K_t k_e / (2 r^2 J_yaw L) s, with k_e = K_e (wheel side) or K_e n1
// (motor shaft). Only the wheel side gives the printed 2955; the motor shaft gives n1 times that,
// and its pitch denominator s^4 + 474.0 s^3 + 1.324e5 s^2 - 5994 s - 1.027e6 misses (A46) too.
TEST_F(AppendixTransferFunctions, OnlyTheWheelSideBackEmfReproducesThePrintedDenominators) {
  using namespace tab1;
  for (BackEmfSide side : {BackEmfSide::kWheelSide, BackEmfSide::kMotorShaft}) {
    MotorParams m = MotorA();
    m.back_emf_side = side;
    const StateSpace s = linear::LinearizeVoltagePlant(RobotA(), m, Variant::kModified,
                                                       Eigen::VectorXd::Zero(11), {});
    const auto g31 =
        linear::ToTransferFunction(Restrict(s, T, yaw, Unit(2, kVr), Row(s, kTheta)), 0, 0);
    const auto g21 =
        linear::ToTransferFunction(Restrict(s, T, pitch, Unit(2, kVr), Row(s, kGamma)), 0, 0);
    const double k_e = side == BackEmfSide::kWheelSide ? K_e : K_e * n1;
    const double c = W * W * n1 * K_t * k_e / (2 * r * r * J_yaw * L);
    EXPECT_NEAR(g31.den.coeffs[2], c, 1e-10 * c);  // round-off of a 3x3 eigen-decomposition
    const bool printed = std::abs(g31.den.coeffs[2] - 2955) <= FourDigits(2955) &&
                         std::abs(g21.den.coeffs[2] - 4402) <= FourDigits(4402) &&
                         std::abs(g21.den.coeffs[4] + 3.423e4) <= FourDigits(3.423e4);
    EXPECT_EQ(printed, side == BackEmfSide::kWheelSide) << drive::BackEmfSideName(side);
    const std::string emf(drive::BackEmfSideName(side));
    RecordProperty(emf + "_G21", linear::FormatTransferFunction(g21));
    RecordProperty(emf + "_G31", linear::FormatTransferFunction(g31));
  }
}

// G11 = G12, G21 = G22, G31 = -G32 on the full 11-state model (no reduction): the two motors act
// symmetrically on the forward/pitch motion and antisymmetrically on the yaw.
TEST_F(AppendixTransferFunctions, SymmetryBetweenTheMotors) {
  for (const char* out : {"wheel_angle", "gamma", "theta"}) {
    const int o = linear::OutputIndex(sys, out);
    const auto right = linear::ToTransferFunction(sys, kVr, o);
    const auto left = linear::ToTransferFunction(sys, kVl, o);
    const double sign = std::string(out) == "theta" ? -1 : 1;
    ASSERT_EQ(right.num.coeffs.size(), left.num.coeffs.size()) << out;
    double scale = 0;
    for (double c : right.num.coeffs) scale = std::max(scale, std::abs(c));
    double worst = 0;
    for (std::size_t k = 0; k < right.num.coeffs.size(); ++k) {
      EXPECT_NEAR(right.num.coeffs[k], sign * left.num.coeffs[k], 1e-10 * scale) << out << " " << k;
      worst = std::max(worst, std::abs(right.num.coeffs[k] - sign * left.num.coeffs[k]) / scale);
    }
    // How far V_r's numerator is from V_l's, relative to its largest coefficient.
    RecordProperty(std::string(out) + "_numerator_difference", Sci(worst));
    EXPECT_EQ(right.den.coeffs, left.den.coeffs) << out;  // det(sI - A): one computation
  }
}

// The appendix's loop transfer functions, from twip's torque-driven linear model at upright, as
// ratios of channels N_a(s)/N_b(s) of one subsystem (the denominators are the same), evaluated
// at test frequencies and compared with the closed forms. Table 1 symbols; s_k off the poles.
TEST(AppendixLoopTransferFunctions, HcGmHvGtAndHd) {
  using namespace tab1;
  const StateSpace sys = linear::LinearizeTorquePlant(RobotA(), Variant::kModified, State(), {});
  const Coordinates T = MeanDifference(9);
  // gamma, mean wheel angle, u, gamma'
  const std::vector<int> forward{kGamma, kPhi1, kU, kGammaDot};
  const int wheel = linear::OutputIndex(sys, "wheel_angle");
  const Eigen::RowVectorXd c_wheel = Row(sys, wheel);
  const Eigen::RowVectorXd c_gamma = Row(sys, kGamma);
  const Eigen::RowVectorXd c_motor = c_wheel - c_gamma;  // theta_m = theta - psi, (A5)-(A7)
  const Eigen::VectorXd tau1 = Unit(2, 0);
  const auto num = [&](const Eigen::RowVectorXd& c, const Eigen::VectorXd& b,
                       const std::vector<int>& keep) {
    return linear::ToTransferFunction(Restrict(sys, T, keep, b, c), 0, 0).num;
  };
  const linear::Polynomial n_wheel = num(c_wheel, tau1, forward);
  const linear::Polynomial n_gamma = num(c_gamma, tau1, forward);
  const linear::Polynomial n_motor = num(c_motor, tau1, forward);
  const linear::Polynomial den =
      linear::ToTransferFunction(Restrict(sys, T, forward, tau1, c_gamma), 0, 0).den;

  const double B = (2 * m + M) * r * r + M * r * ell + 2 * J_w;  // a11 + a12
  const double A_c = (2 * m + M) * r * r + 2 * J_w + 2 * M * r * ell + M * ell * ell + J_psi;
  for (Complex s :
       {Complex(0, 0.7), Complex(0, 3.1), Complex(1.3, 0), Complex(-0.4, 2.2), Complex(0, 25)}) {
    const auto close = [&](Complex got, Complex want, const char* what) {
      // 1e-10: both sides are round-off-exact rational functions of the same data.
      EXPECT_LT(std::abs(got - want), 1e-10 * std::abs(want)) << what << " at s = " << s;
    };
    // H_c = s theta_m / (s psi), theta_m the wheel-chassis angle of (A5) (the motor shaft turns
    // n1 times as fast): correct as printed.
    close(n_motor(s) / n_gamma(s), (-A_c * s * s + Mgl) / (B * s * s), "H_c");
    // G_m = s psi / T_psi with T_psi = -(tau1 + tau2) = -tau1 here: correct as printed.
    close(-s * n_gamma(s) / den(s), B * s / (a11 * (a22 * s * s - Mgl) - a12 * a12 * s * s), "G_m");
    // H_v = r s theta / psi: correct as printed.
    close(r * s * n_wheel(s) / n_gamma(s),
          r * (-(J_psi + M * ell * ell + M * r * ell) * s * s + Mgl) / (B * s), "H_v");
    // (A43) H_d as printed, [(2m+M)r^2 + 2J_w + 2Mrl + Ml^2 + J_w] s^2 - Mgl over
    // (Mrl + Ml^2 + J_w) s^2 - Mgl, is the forward-motion ratio theta_m/theta with J_psi
    // misprinted as J_w (twice). Corrected, it holds in forward motion:
    close(n_motor(s) / n_wheel(s),
          (A_c * s * s - Mgl) / ((M * r * ell + M * ell * ell + J_psi) * s * s - Mgl),
          "H_d corrected (forward motion)");
  }
  // The printed (A43) is not the model's: at high frequency it tends to 2.19, the model to 1.31.
  const Complex s_hi(0, 25);
  const Complex printed_hd =
      (((2 * m + M) * r * r + 2 * J_w + 2 * M * r * ell + M * ell * ell + J_w) * s_hi * s_hi -
       Mgl) /
      ((M * r * ell + M * ell * ell + J_w) * s_hi * s_hi - Mgl);
  EXPECT_GT(std::abs(n_motor(s_hi) / n_wheel(s_hi) - printed_hd), 0.3 * std::abs(printed_hd));
  // In steering (tau2 = -tau1, the situation (A42)-(A43) describe) the linear pitch is not
  // excited at all, so theta_m^l / theta_l = 1 rather than (A43).
  const Eigen::VectorXd steer(Eigen::Vector2d(-1, 1));
  StateSpace steered = sys;
  steered.B = sys.B * steer;
  steered.D = sys.D.col(0);
  steered.input_names = {"steer"};
  steered.input_units = {"N*m"};
  EXPECT_EQ(linear::ToTransferFunction(steered, 0, kGamma).num.coeffs, std::vector<double>{0.0});

  // G_t = s phi / T_phi with T_phi = (W/2r) tau2: correct as printed, 1/(J_yaw s).
  const std::vector<int> yaw{kTheta, kThetaDot};
  const auto gt =
      linear::ToTransferFunction(Restrict(sys, T, yaw, Unit(2, 1), Row(sys, kTheta)), 0, 0);
  for (Complex s : {Complex(0, 0.5), Complex(2.0, 1.0)}) {
    const Complex got = s * gt.num(s) / gt.den(s) / (W / (2 * r));
    EXPECT_LT(std::abs(got - 1.0 / (J_yaw * s)), 1e-12 * std::abs(1.0 / (J_yaw * s))) << s;
  }
}

}  // namespace
}  // namespace twip
