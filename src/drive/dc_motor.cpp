#include "twip/drive/dc_motor.hpp"

#include <cmath>

namespace twip::drive {
namespace {

constexpr std::array<MotorParamField, 6> kMotorFields{{
    {"L", &MotorParams::L, "H", "armature inductance (0: current algebraic)", true, false},
    {"R", &MotorParams::R, "Ohm", "armature resistance", false, false},
    {"K_t", &MotorParams::K_t, "N*m/A", "torque constant, motor side (wheel torque n1*K_t*i)",
     false, false},
    {"K_e", &MotorParams::K_e, "V*s/rad", "back-EMF constant (see back_emf_side)", false, false},
    {"n1", &MotorParams::n1, "-", "gear ratio, motor turns per wheel-chassis turn", false, false},
    {"V_max", &MotorParams::V_max, "V", "supply limit, voltages clamped to +-V_max (inf: none)",
     false, true},
}};

constexpr double kInf = std::numeric_limits<double>::infinity();

// The names match the robot presets of src/model/params.cpp, which hold the mechanics
// (including J_rotor = n1^2 J_m and b_axle = f_bw / f_m).
const std::array<MotorPreset, 2> kMotorPresets{{
    // Table 1 of the appendix. The back-EMF is applied on the wheel side, as (A1) prints it:
    // only that reproduces the printed (A45)-(A47) (the motor-shaft EMF, K_e n1, gives
    // denominators s^4 + 474.0 s^3 + 1.324e5 s^2 - 5994 s - 1.027e6 and s^3 + 474.0 s^2 +
    // 8.865e4 s instead of the printed ... + 4402 s^2 ... - 3.423e4 and ... + 2955 s; see
    // tests/appendix_a_transfer_test.cpp). No supply limit is given.
    {"appendix-a",
     "TWIP motor model, appendix A, Table 1 (DC motor with inductance, gear n1 = 30); back-EMF on "
     "the wheel side as printed in (A1), which reproduces (A45)-(A47)",
     MotorParams{.L = 0.001690708828,
                 .R = 0.8013959581,
                 .K_t = 0.0569872414,
                 .K_e = 0.0569872414,
                 .n1 = 30,
                 .V_max = kInf,
                 .back_emf_side = BackEmfSide::kWheelSide}},
    // Yamamoto's NXT motor: no inductance, gear n = 1 (so the EMF side does not matter). The PWM
    // drive of the source scales the duty by the battery voltage; no fixed supply limit is part of
    // its parameter table, so none is set here.
    {"nxtway-gs",
     "Y. Yamamoto, NXTway-GS Model-Based Design, 2008 (MathWorks File Exchange 19147): "
     "R_m = 6.69 Ohm, K_t = 0.317 N m/A, K_b = 0.468 V s/rad, n = 1, L neglected",
     MotorParams{.L = 0,
                 .R = 6.69,
                 .K_t = 0.317,
                 .K_e = 0.468,
                 .n1 = 1,
                 .V_max = kInf,
                 .back_emf_side = BackEmfSide::kMotorShaft}},
}};

}  // namespace

std::string_view BackEmfSideName(BackEmfSide side) {
  return side == BackEmfSide::kMotorShaft ? "motor_shaft" : "wheel_side";
}

std::optional<BackEmfSide> ParseBackEmfSide(std::string_view name) {
  if (name == "motor_shaft") return BackEmfSide::kMotorShaft;
  if (name == "wheel_side") return BackEmfSide::kWheelSide;
  return std::nullopt;
}

std::span<const MotorParamField> MotorParamFields() { return kMotorFields; }

std::vector<ParamError> Validate(const MotorParams& m) {
  std::vector<ParamError> errors;
  for (const MotorParamField& f : kMotorFields) {
    const double v = m.*f.member;
    if (std::isnan(v) || (std::isinf(v) && !(f.may_be_infinite && v > 0))) {
      errors.push_back({std::string(f.name), f.may_be_infinite ? "must be a positive number or inf"
                                                               : "must be a finite number"});
    } else if (v < 0 || (v == 0 && !f.may_be_zero)) {
      errors.push_back(
          {std::string(f.name), f.may_be_zero ? "must not be negative" : "must be positive"});
    }
  }
  if (m.back_emf_side != BackEmfSide::kMotorShaft && m.back_emf_side != BackEmfSide::kWheelSide)
    errors.push_back({"back_emf_side", "must be motor_shaft or wheel_side"});
  return errors;
}

MotorOutputs CalcMotorOutputs(const Params& p, const MotorParams& m, const Eigen::VectorXd& x,
                              const VoltageInput& v) {
  if (x.size() == kDrivenStateSize)
    return CalcMotorOutputs(p, m, Eigen::Matrix<double, kDrivenStateSize, 1>(x), v);
  if (x.size() == kStateSize)
    return CalcMotorOutputs(p, m, Eigen::Matrix<double, kStateSize, 1>(x), v);
  throw std::invalid_argument("CalcMotorOutputs: the driven state has 9 or 11 components, got " +
                              std::to_string(x.size()));
}

std::span<const MotorPreset> MotorPresets() { return kMotorPresets; }

const MotorPreset* FindMotorPreset(std::string_view name) {
  for (const MotorPreset& p : kMotorPresets) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace twip::drive
