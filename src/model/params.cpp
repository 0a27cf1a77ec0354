#include "twip/model/params.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace twip {
namespace {

constexpr std::array<ParamField, 14> kFields{{
    {"m_ch", &Params::m_ch, "kg", "chassis mass", false},
    {"m_w", &Params::m_w, "kg", "mass of one wheel", false},
    {"I_xx", &Params::I_xx, "kg*m^2", "chassis inertia about X3ch (roll) through its CoM", false},
    {"I_yy", &Params::I_yy, "kg*m^2", "chassis inertia about Y3ch (pitch) through its CoM", false},
    {"I_zz", &Params::I_zz, "kg*m^2",
     "chassis inertia about Z3ch (yaw when upright) through its CoM", false},
    {"I1w", &Params::I1w, "kg*m^2", "wheel spin inertia about the axle", false},
    {"I2w", &Params::I2w, "kg*m^2", "wheel diametral inertia", false},
    {"r_w", &Params::r_w, "m", "wheel radius", false},
    {"l", &Params::l, "m", "half the distance between the wheels", false},
    {"h", &Params::h, "m", "axle midpoint to chassis CoM", false},
    {"g", &Params::g, "m/s^2", "gravitational acceleration", true},
    {"chassis_extent", &Params::chassis_extent, "m",
     "axle to the farthest chassis point along Z3ch (paper's h + h')", false},
    {"b_axle", &Params::b_axle, "N*m*s/rad", "viscous friction between each wheel and the chassis",
     true},
    {"J_rotor", &Params::J_rotor, "kg*m^2",
     "motor rotor inertia reflected to each wheel (n1^2 J_m), on the wheel-chassis angle", true},
}};

// Table 5 of Ghaffari et al. (2015), as printed. The paper gives no chassis extent; it only states
// h + h' < r_w, so 0.25 m (between h = 0.2 and r_w = 0.3) is our assumption.
constexpr Params kGhaffari2015{.m_ch = 3.99,
                               .m_w = 1.064,
                               .I_xx = 0.068,
                               .I_yy = 0.043,
                               .I_zz = 0.044,
                               .I1w = 0.009,
                               .I2w = 0.043,
                               .r_w = 0.3,
                               .l = 0.2,
                               .h = 0.2,
                               .g = 9.81,
                               .chassis_extent = 0.25,
                               .b_axle = 0,
                               .J_rotor = 0};

// What the printed equations (14)/(29) assume: the factor (3 m_w + m_ch) in (14a) and the extra
// m_w l^2 in (14b) both equal 2*I1w/r_w^2 = m_w, i.e. I1w = m_w r_w^2 / 2 (a uniform disc).
constexpr Params Ghaffari2015Eq14() {
  Params p = kGhaffari2015;
  p.I1w = p.m_w * p.r_w * p.r_w / 2;
  return p;
}

const std::array<Preset, 4> kPresets{{
    {"ghaffari2015",
     "Ghaffari, Shariati, Shamekhi (2015), Nonlinear Dyn., Table 5 exactly as printed "
     "(chassis_extent assumed 0.25 m)",
     kGhaffari2015},
    {"ghaffari2015-eq14",
     "Table 5 with I1w = m_w*r_w^2/2 = 0.04788 kg m^2, the wheel spin inertia that the printed "
     "equations (14)/(29) assume",
     Ghaffari2015Eq14()},
    // Appendix A, Table 1 (m, M, r, l, W, J_w, J_psi, J_phi, J_m, n1, f_bw). J_phi lumps the
    // wheels' diametral inertia into the body's yaw inertia: we split it as I2w = m r^2/4 (uniform
    // disc, consistent with J_w = m r^2/2) and I_zz = J_phi - 2 I2w. The appendix gives no roll
    // inertia; its M l^2 sin^2(psi) in (A31)/(A32) is twip's (I_xx + m_ch h^2 - I_zz) sin^2, i.e.
    // it assumes I_xx = I_zz = 0.03994, which violates I_yy <= I_xx + I_zz (0.1708 > 0.0799). We
    // take I_xx = 0.131, the nearest 3-digit value allowed (I_xx >= I_yy - I_zz = 0.13086). I_xx
    // does not enter the linearisation at upright rest. chassis_extent (not given) assumed 2 h.
    {"appendix-a",
     "TWIP motor model, appendix A, Table 1 (l = W/2, h = appendix l, J_rotor = n1^2 J_m); "
     "I2w = m r^2/4, I_zz = J_phi - 2 I2w, I_xx = 0.131 and chassis_extent = 2 h assumed",
     Params{.m_ch = 2.0,
            .m_w = 0.2,
            .I_xx = 0.131,
            .I_yy = 0.1708021397,
            .I_zz = 0.04150646975 - 2 * (0.2 * 0.125 * 0.125 / 4),
            .I1w = 0.0015625,
            .I2w = 0.2 * 0.125 * 0.125 / 4,
            .r_w = 0.125,
            .l = 0.3061744919 / 2,
            .h = 0.1177868819,
            .g = 9.81,
            .chassis_extent = 2 * 0.1177868819,
            .b_axle = 0,
            .J_rotor = 30.0 * 30.0 * 1.08516786e-06}},
    // Yamamoto's LEGO robot: m = 0.03, R = 0.04, J_w = m R^2/2, M = 0.6, W = 0.14, D = 0.04,
    // H = 0.144, L = H/2, J_psi = M L^2/3, J_phi = M (W^2 + D^2)/12, J_m = 1e-5, n = 1,
    // f_m = 0.0022 (body-motor friction = b_axle). f_w = 0 (wheel-floor friction) is not modelled
    // in twip. As for appendix-a: I2w = m R^2/4, I_zz = J_phi - 2 I2w; I_xx = M (H^2 + W^2)/12
    // (the roll inertia of the H x W body, D neglected as in J_psi); chassis_extent = H.
    {"nxtway-gs",
     "Y. Yamamoto, NXTway-GS Model-Based Design, 2008 (LEGO NXT); I2w = m R^2/4, "
     "I_zz = J_phi - 2 I2w, I_xx = M (H^2 + W^2)/12 assumed; f_w (wheel-floor friction) not "
     "modelled",
     Params{.m_ch = 0.6,
            .m_w = 0.03,
            .I_xx = 0.6 * (0.144 * 0.144 + 0.14 * 0.14) / 12,
            .I_yy = 0.6 * 0.072 * 0.072 / 3,
            .I_zz = 0.6 * (0.14 * 0.14 + 0.04 * 0.04) / 12 - 2 * (0.03 * 0.04 * 0.04 / 4),
            .I1w = 0.03 * 0.04 * 0.04 / 2,
            .I2w = 0.03 * 0.04 * 0.04 / 4,
            .r_w = 0.04,
            .l = 0.07,
            .h = 0.072,
            .g = 9.81,
            .chassis_extent = 0.144,
            .b_axle = 0.0022,
            .J_rotor = 1e-5}},
}};

}  // namespace

std::span<const ParamField> ParamFields() { return kFields; }

std::vector<ParamError> Validate(const Params& p) {
  std::vector<ParamError> errors;
  for (const ParamField& f : kFields) {
    const double v = p.*f.member;
    if (!std::isfinite(v)) {
      errors.push_back({std::string(f.name), "must be a finite number"});
    } else if (v < 0 || (v == 0 && !f.may_be_zero)) {
      errors.push_back(
          {std::string(f.name), f.may_be_zero ? "must not be negative" : "must be positive"});
    }
  }
  if (!errors.empty()) return errors;
  // A rigid body's principal moments satisfy each <= sum of the other two.
  const struct {
    const char* name;
    double a, b, c;
  } tri[] = {{"I_xx", p.I_xx, p.I_yy, p.I_zz},
             {"I_yy", p.I_yy, p.I_zz, p.I_xx},
             {"I_zz", p.I_zz, p.I_xx, p.I_yy}};
  for (const auto& t : tri) {
    if (t.a > t.b + t.c) {
      errors.push_back({t.name, "violates the triangle inequality of principal inertias (" +
                                    std::to_string(t.a) + " > " + std::to_string(t.b) + " + " +
                                    std::to_string(t.c) + ")"});
    }
  }
  // Wheel: principal moments (I1w, I2w, I2w).
  if (p.I1w > 2 * p.I2w) {
    errors.push_back({"I1w",
                      "violates the triangle inequality of the wheel's principal inertias "
                      "(I1w must be <= 2*I2w)"});
  }
  return errors;
}

std::span<const Preset> Presets() { return kPresets; }

const Preset* FindPreset(std::string_view name) {
  for (const Preset& p : kPresets) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

Params WithPayload(const Params& p, double mass, double d) {
  Params q = p;
  q.m_ch = p.m_ch + mass;
  if (!(q.m_ch > 0)) throw std::invalid_argument("payload: the chassis mass would be <= 0");
  q.h = (p.m_ch * p.h + mass * d) / q.m_ch;
  const double shift = p.m_ch * (p.h - q.h) * (p.h - q.h) + mass * (d - q.h) * (d - q.h);
  q.I_xx = p.I_xx + shift;
  q.I_yy = p.I_yy + shift;
  if (const auto errors = Validate(q); !errors.empty())
    throw std::invalid_argument("payload: " + errors.front().field + " " + errors.front().message);
  return q;
}

}  // namespace twip
