// The DC motors (drive::MotorParams, the motor-driven plant): presets, validation, the algebraic
// and the inductive current, checked against the closed forms of appendix A, Table 1.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/robots.hpp"
#include "twip/drive/dc_motor.hpp"

namespace twip {
namespace {

using namespace twip::test;
using drive::BackEmfSide;
using drive::MotorParams;
using drive::VoltageInput;

// ---- parameters ----

TEST(MotorParams, PresetsAreValidAndPairedWithRobotPresets) {
  ASSERT_EQ(drive::MotorPresets().size(), 2u);
  for (const drive::MotorPreset& mp : drive::MotorPresets()) {
    EXPECT_TRUE(drive::Validate(mp.params).empty()) << mp.name;
    const Preset* robot = FindPreset(mp.name);
    ASSERT_NE(robot, nullptr) << mp.name;
    EXPECT_TRUE(Validate(robot->params).empty()) << mp.name;
  }
  EXPECT_EQ(drive::FindMotorPreset("nosuch"), nullptr);
  // Table 1 mapped: W = 2 l, J_m n1^2 = J_rotor, J_phi = I_zz + 2 I2w.
  EXPECT_DOUBLE_EQ(2 * RobotA().l, tab1::W);
  EXPECT_DOUBLE_EQ(RobotA().J_rotor, tab1::Jr);
  EXPECT_NEAR(RobotA().I_zz + 2 * RobotA().I2w, tab1::J_phi, 1e-17);
  EXPECT_EQ(MotorA().back_emf_side, BackEmfSide::kWheelSide);
  EXPECT_EQ(MotorNxt().L, 0.0);
}

// The appendix's M l^2 sin^2(psi) in (A31)/(A32) is twip's (I_xx + m_ch h^2 - I_zz) sin^2(gamma):
// it assumes I_xx = I_zz, which with Table 1's J_psi and J_phi breaks the triangle inequality
// I_yy <= I_xx + I_zz. That is why the preset's I_xx is a documented choice.
TEST(MotorParams, AppendixImpliedRollInertiaIsNotPhysical) {
  Params p = RobotA();
  p.I_xx = p.I_zz;
  const std::vector<ParamError> errors = Validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "I_yy");
}

TEST(MotorParams, ValidateRejectsEachNonPhysicalKind) {
  const auto first_error = [](MotorParams m) {
    const std::vector<ParamError> e = drive::Validate(m);
    return e.empty() ? std::string("none") : e[0].field + ": " + e[0].message;
  };
  MotorParams m = MotorA();
  EXPECT_EQ(first_error(m), "none");
  m.R = 0;
  EXPECT_EQ(first_error(m), "R: must be positive");
  m = MotorA();
  m.R = -1;
  EXPECT_EQ(first_error(m), "R: must be positive");
  m = MotorA();
  m.L = -1e-3;
  EXPECT_EQ(first_error(m), "L: must not be negative");
  m = MotorA();
  m.K_t = std::nan("");
  EXPECT_EQ(first_error(m), "K_t: must be a finite number");
  m = MotorA();
  m.K_e = std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_error(m), "K_e: must be a finite number");
  m = MotorA();
  m.n1 = 0;
  EXPECT_EQ(first_error(m), "n1: must be positive");
  m = MotorA();
  m.V_max = 0;
  EXPECT_EQ(first_error(m), "V_max: must be positive");
  m.V_max = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_error(m), "V_max: must be a positive number or inf");
  m.V_max = 12;  // a finite supply is fine, as is the default infinity
  EXPECT_EQ(first_error(m), "none");
  m.L = 0;  // no inductance: currents algebraic
  EXPECT_EQ(first_error(m), "none");
}

TEST(MotorParams, FieldTableAndEmfSideNames) {
  std::vector<std::string> names;
  for (const drive::MotorParamField& f : drive::MotorParamFields()) names.emplace_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"L", "R", "K_t", "K_e", "n1", "V_max"}));
  MotorParams m;
  for (const drive::MotorParamField& f : drive::MotorParamFields())
    m.*f.member = 7;  // each distinct
  EXPECT_EQ(m.L + m.R + m.K_t + m.K_e + m.n1 + m.V_max, 42);
  for (BackEmfSide s : {BackEmfSide::kMotorShaft, BackEmfSide::kWheelSide})
    EXPECT_EQ(drive::ParseBackEmfSide(drive::BackEmfSideName(s)), s);
  EXPECT_FALSE(drive::ParseBackEmfSide("shaft").has_value());
}

// ---- the motor ----

// With L = 0 the current is (V - emf)/R and the electrical power splits into the copper loss and
// the EMF's power: V i = R i^2 + emf i. On the motor shaft the EMF's power is exactly the
// mechanical power tau (phi' - gamma') delivered on the wheel-chassis angle; with the printed
// wheel-side EMF it is n1 times smaller (the inconsistency of (A1)).
TEST(DcMotor, AlgebraicCurrentAndPowerBalance) {
  const Params& p = RobotA();
  State q;
  q.gamma() = 0.2;
  q.u() = 0.7;
  q.theta_dot() = -0.4;
  q.gamma_dot() = 0.9;
  const VoltageInput v{3.0, -2.0};
  for (BackEmfSide side : {BackEmfSide::kMotorShaft, BackEmfSide::kWheelSide}) {
    MotorParams m = MotorA();
    m.L = 0;
    m.back_emf_side = side;
    const Eigen::Matrix<double, 9, 1> x = q;
    const drive::MotorOutputs o = drive::CalcMotorOutputs(p, m, x, v);
    const double rel1 = (q.u() - p.l * q.theta_dot()) / p.r_w - q.gamma_dot();  // phi1' - gamma'
    const double rel2 = (q.u() + p.l * q.theta_dot()) / p.r_w - q.gamma_dot();
    const double k = side == BackEmfSide::kMotorShaft ? tab1::K_e * tab1::n1 : tab1::K_e;
    EXPECT_NEAR(o.i1, (v.V1 - k * rel1) / tab1::R, 1e-13);
    EXPECT_NEAR(o.i2, (v.V2 - k * rel2) / tab1::R, 1e-13);
    EXPECT_NEAR(o.omega1, tab1::n1 * rel1, 1e-13);
    EXPECT_NEAR(o.tau1, tab1::n1 * tab1::K_t * o.i1, 1e-13);
    const double mech = o.tau1 * rel1 + o.tau2 * rel2;
    const double emf_power = o.P1 + o.P2 - tab1::R * (o.i1 * o.i1 + o.i2 * o.i2);
    EXPECT_NEAR(emf_power, side == BackEmfSide::kMotorShaft ? mech : mech / tab1::n1, 1e-12);
    // The driven plant is the torque plant under these torques.
    const Eigen::Matrix<double, 9, 1> xd =
        drive::CalcDrivenTimeDerivatives(p, m, Variant::kModified, x, v);
    const State xt = CalcTimeDerivatives(p, Variant::kModified, q, Input{o.tau1, o.tau2});
    EXPECT_EQ(xd, xt);
  }
}

// With inductance the currents are states, di/dt = (V - R i - emf)/L; voltages clamp at V_max.
TEST(DcMotor, CurrentRatesAndSaturation) {
  const Params& p = RobotA();
  MotorParams m = MotorA();
  m.V_max = 5;
  Eigen::Matrix<double, 11, 1> x = Eigen::Matrix<double, 11, 1>::Zero();
  x[kU] = 0.5;  // both wheels at phi' = u/r, chassis still
  x[drive::kI1] = 1.5;
  x[drive::kI2] = -0.5;
  const VoltageInput v{9.0, -3.0};  // V1 clamps to 5 V
  const auto xd = drive::CalcDrivenTimeDerivatives(p, m, Variant::kModified, x, v);
  const double emf = tab1::K_e * 0.5 / tab1::r;  // wheel side, as the preset
  EXPECT_NEAR(xd[drive::kI1], (5.0 - tab1::R * 1.5 - emf) / tab1::L, 1e-10);
  EXPECT_NEAR(xd[drive::kI2], (-3.0 + tab1::R * 0.5 - emf) / tab1::L, 1e-10);
  const drive::MotorOutputs o = drive::CalcMotorOutputs(p, m, x, v);
  EXPECT_EQ(o.V1, 5.0);
  EXPECT_EQ(o.i1, 1.5);
  EXPECT_DOUBLE_EQ(o.P1, 7.5);
  // The state size must match the inductance.
  EXPECT_THROW(drive::CalcDrivenTimeDerivatives(p, MotorNxt(), Variant::kModified, x, v),
               std::invalid_argument);
}

}  // namespace
}  // namespace twip
