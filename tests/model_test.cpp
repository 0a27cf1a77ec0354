// Closed-form checks of the equations of motion, energies and contact forces.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "support/robots.hpp"
#include "twip/model/dynamics.hpp"

namespace twip {
namespace {

using namespace twip::test;

TEST(Params, PresetsAreValid) {
  for (const Preset& p : Presets()) EXPECT_TRUE(Validate(p.params).empty()) << p.name;
}

TEST(Params, Eq14PresetUsesUniformDiscSpinInertia) {
  const Params& p = FindPreset("ghaffari2015-eq14")->params;
  EXPECT_DOUBLE_EQ(p.I1w, 1.064 * 0.3 * 0.3 / 2);  // 0.04788 kg m^2
  EXPECT_DOUBLE_EQ(Table5().I1w, 0.009);           // Table 5 as printed
}

TEST(Params, ValidateRejectsEachNonPhysicalKind) {
  Params p = Table5();
  p.m_ch = 0;
  ASSERT_EQ(Validate(p).size(), 1u);
  EXPECT_EQ(Validate(p)[0].field, "m_ch");
  p = Table5();
  p.r_w = std::nan("");
  EXPECT_EQ(Validate(p).at(0).field, "r_w");
  p = Table5();
  p.I_xx = p.I_yy + p.I_zz + 1e-3;  // triangle inequality
  EXPECT_EQ(Validate(p).at(0).field, "I_xx");
  p = Table5();
  p.I1w = 2 * p.I2w + 1e-3;
  EXPECT_EQ(Validate(p).at(0).field, "I1w");
  p = Table5();
  p.b_axle = -1;
  EXPECT_EQ(Validate(p).at(0).field, "b_axle");
}

// Upright at rest with no torque is an equilibrium; so is hanging straight down.
TEST(Dynamics, EquilibriaHaveZeroAcceleration) {
  for (double gamma : {0.0, std::numbers::pi}) {
    const auto a =
        CalcAccelerations(Table5(), Variant::kModified, MakeState(gamma, 0, 0, 0), Input{});
    // sin(pi) is 1.2e-16 in doubles, times omega^2 ~ 80 1/s^2: allow 1e-13.
    EXPECT_NEAR(a.u_dot, 0, 1e-13);
    EXPECT_NEAR(a.theta_ddot, 0, 1e-13);
    EXPECT_NEAR(a.gamma_ddot, 0, 1e-13);
  }
}

// Small pitch about the hanging position with free wheels: eliminating u' from the linearised
// (a),(c) gives gamma'' = -omega^2 gamma with omega^2 = m_ch g h m_u / (m_u J - (m_ch h)^2),
// where m_u = m_ch + 2 m_w + 2 I1w / r^2 and J = I_yy + m_ch h^2.
TEST(Dynamics, HangingPendulumFrequencyMatchesClosedForm) {
  const Params& p = Table5();
  const double m_u = p.m_ch + 2 * p.m_w + 2 * p.I1w / (p.r_w * p.r_w);
  const double J = p.I_yy + p.m_ch * p.h * p.h;
  const double mh = p.m_ch * p.h;
  const double omega2 = mh * p.g * m_u / (m_u * J - mh * mh);
  const double eps = 1e-7;
  const auto a =
      CalcAccelerations(p, Variant::kModified, MakeState(std::numbers::pi + eps, 0, 0, 0), Input{});
  EXPECT_NEAR(a.gamma_ddot / (-eps), omega2, omega2 * 1e-6);  // O(eps^2) linearisation error
}

// Pure spin on the spot (u = 0, upright, gamma' = 0) with a torque difference: the heading
// inertia about Z is 2 I2w + 2 m_w l^2 + 2 I1w l^2/r^2 + I_zz.
TEST(Dynamics, TurnOnTheSpotInertia) {
  const Params& p = Table5();
  const Input in{-0.5, 0.5};
  const auto a = CalcAccelerations(p, Variant::kModified, MakeState(0, 0, 0, 0), in);
  const double J =
      2 * p.I2w + 2 * p.m_w * p.l * p.l + 2 * p.I1w * p.l * p.l / (p.r_w * p.r_w) + p.I_zz;
  EXPECT_NEAR(a.theta_ddot, (p.l / p.r_w) * 1.0 / J, 1e-14);
  EXPECT_NEAR(a.u_dot, 0, 1e-15);
  EXPECT_NEAR(a.gamma_ddot, 0, 1e-15);
}

// Work-energy theorem along the flow, at random states: dE/dt equals the power of the axle
// torques on the wheel-chassis relative rates (MM). The CM adds the power of the dropped term,
// m_ch h sin(gamma) theta'^2 u. dE/dt is taken by a central difference along x' (error ~1e-9).
TEST(Dynamics, EnergyRateEqualsInputPower) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  Params p = Table5();
  p.b_axle = 0.05;
  p.J_rotor = 0.01;  // reflected rotors: still conservative apart from the friction
  for (int k = 0; k < 200; ++k) {
    State x = MakeState(std::numbers::pi * U(rng), 3 * U(rng), 2 * U(rng), 2 * U(rng));
    const Input in{U(rng), U(rng)};
    for (Variant v : {Variant::kModified, Variant::kConventional}) {
      const State xd = CalcTimeDerivatives(p, v, x, in);
      const double e = 1e-6;
      const double dE =
          (CalcEnergy(p, State(x + e * xd)).total() - CalcEnergy(p, State(x - e * xd)).total()) /
          (2 * e);
      const auto w = CalcWheelRates(p, x);
      const auto t = CalcAxleTorques(p, x, in);
      double power = t.tau1 * (w.phi1_dot - x.gamma_dot()) + t.tau2 * (w.phi2_dot - x.gamma_dot());
      if (v == Variant::kConventional)
        power += p.m_ch * p.h * std::sin(x.gamma()) * x.theta_dot() * x.theta_dot() * x.u();
      EXPECT_NEAR(dE, power, 1e-6 * (1 + std::abs(power))) << "case " << k;
    }
  }
}

// The power of an external force equals F . v of its point, with v from finite differences of
// the point's inertial position (independent of CalcGeneralizedForces).
TEST(Dynamics, EnergyRateEqualsAppliedForcePower) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  const Params& p = Table5();
  for (int k = 0; k < 200; ++k) {
    const State x = MakeState(std::numbers::pi * U(rng), 3 * U(rng), 2 * U(rng), 2 * U(rng),
                              std::numbers::pi * U(rng));
    const AppliedForce f{5 * U(rng), 5 * U(rng), 5 * U(rng), 0.5 * (1 + U(rng))};
    const State xd =
        CalcTimeDerivatives(p, Variant::kModified, x, Input{}, CalcGeneralizedForces(x, f));
    const auto point = [&](const State& z) {
      const double s = std::sin(z.gamma()), c = std::cos(z.gamma());
      return Eigen::Vector3d(z.x() + f.d * s * std::cos(z.theta()),
                             z.y() + f.d * s * std::sin(z.theta()), p.r_w + f.d * c);
    };
    const double e = 1e-6;
    const Eigen::Vector3d v = (point(State(x + e * xd)) - point(State(x - e * xd))) / (2 * e);
    const double ct = std::cos(x.theta()), st = std::sin(x.theta());
    const Eigen::Vector3d F0(f.Fx * ct - f.Fy * st, f.Fx * st + f.Fy * ct, f.Fz);
    const double dE =
        (CalcEnergy(p, State(x + e * xd)).total() - CalcEnergy(p, State(x - e * xd)).total()) /
        (2 * e);
    EXPECT_NEAR(dE, F0.dot(v), 1e-6 * (1 + std::abs(dE))) << "case " << k;
  }
}

// Upright at rest, a lateral push at height r_w + d is balanced statically: the floor takes -Fy
// and the normal forces differ by (r_w + d) Fy / l; a downward force at the axle adds to their sum.
TEST(ContactForces, StaticLateralAndVerticalLoads) {
  const Params& p = Table5();
  const State x = MakeState(0, 0, 0, 0);
  const AppliedForce push{0, 3.0, 0, 0.4};
  const AppliedForce press{0, 0, -10.0, 0};
  const std::array<AppliedForce, 2> loads{push, press};
  const ContactForces f = CalcContactForces(p, Variant::kModified, x, Input{}, loads);
  const double weight = (p.m_ch + 2 * p.m_w) * p.g;
  EXPECT_NEAR(f.N1 + f.N2, weight + 10.0, 1e-12 * weight);
  EXPECT_NEAR(f.N1 - f.N2, (p.r_w + 0.4) * 3.0 / p.l, 1e-12 * weight);
  EXPECT_NEAR(f.Fy1 + f.Fy2, -3.0, 1e-12);
  EXPECT_NEAR(f.Fx1 + f.Fx2, 0.0, 1e-12);
}

TEST(Dynamics, VariantsAgreeWithoutTurning) {
  const State x = MakeState(0.7, 2.0, 0.0, 0.4);
  const Input in{0.3, 0.1};
  const State a = CalcTimeDerivatives(Table5(), Variant::kModified, x, in);
  const State b = CalcTimeDerivatives(Table5(), Variant::kConventional, x, in);
  EXPECT_EQ(a, b);
}

TEST(Energy, PotentialIsZeroHangingDown) {
  const Params& p = Table5();
  EXPECT_NEAR(CalcEnergy(p, MakeState(std::numbers::pi, 0, 0, 0)).potential, 0, 1e-15);
  EXPECT_DOUBLE_EQ(CalcEnergy(p, MakeState(0, 0, 0, 0)).potential, 2 * p.m_ch * p.g * p.h);
}

// Straight rolling at speed u, upright: kinetic energy 1/2 (m_ch + 2 m_w + 2 I1w/r^2) u^2.
TEST(Energy, StraightRolling) {
  const Params& p = Table5();
  const double u = 1.7;
  EXPECT_NEAR(CalcEnergy(p, MakeState(0, u, 0, 0)).kinetic,
              0.5 * (p.m_ch + 2 * p.m_w + 2 * p.I1w / (p.r_w * p.r_w)) * u * u, 1e-13);
}

TEST(ContactForces, AtRestEachWheelCarriesHalfTheWeight) {
  const Params& p = Table5();
  const ContactForces f = CalcContactForces(p, Variant::kModified, MakeState(0, 0, 0, 0), Input{});
  const double half = 0.5 * (p.m_ch + 2 * p.m_w) * p.g;
  EXPECT_NEAR(f.N1, half, 1e-12);
  EXPECT_NEAR(f.N2, half, 1e-12);
  EXPECT_NEAR(f.Fx1, 0, 1e-12);
  EXPECT_NEAR(f.Fy1 + f.Fy2, 0, 1e-12);
  EXPECT_NEAR(f.mu1, 0, 1e-12);
}

// Steady turn, chassis held upright (gamma = 0, gamma' = 0 needs no torque there... only at
// gamma = 0 is the pitch equation balanced with u' = 0): the floor supplies the centripetal force
// (m_ch + 2 m_w) u theta', and the load moves to the outer wheel by the roll moment balance.
TEST(ContactForces, SteadyTurnCentripetalForceAndLoadTransfer) {
  Params p = Table5();
  p.I1w = 0;  // no gyroscopic moment, so the load transfer has the textbook form
  p.I2w = 1e-3;
  const double u = 2.0, td = 0.5;
  const State x = MakeState(0, u, td, 0);
  const auto a = CalcAccelerations(p, Variant::kModified, x, Input{});
  ASSERT_NEAR(a.u_dot, 0, 1e-14);
  ASSERT_NEAR(a.gamma_ddot, 0, 1e-14);
  const ContactForces f = CalcContactForces(p, Variant::kModified, x, Input{});
  const double m = p.m_ch + 2 * p.m_w;
  EXPECT_NEAR(f.Fy1 + f.Fy2, m * u * td, 1e-12);
  EXPECT_NEAR(f.N1 + f.N2, m * p.g, 1e-12);
  // Roll balance about the floor midpoint: l (N2 - N1) = centripetal force times CoM heights, less
  // the chassis gyroscopic term (I_zz - I_yy)*0 (no pitch rate) -> heights only.
  const double moment = p.m_ch * u * td * (p.r_w + p.h) + 2 * p.m_w * u * td * p.r_w;
  EXPECT_NEAR(f.N2 - f.N1, moment / p.l, 1e-12);
  EXPECT_GT(f.N2, f.N1);  // a left turn loads the right (outer) wheel
}

}  // namespace
}  // namespace twip
