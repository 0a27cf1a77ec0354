// Robot parameters: a plain value, its field table, validation and named presets.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twip/common/errors.hpp"
#include "twip/common/fields.hpp"

namespace twip {

/// Physical parameters of the two-wheeled robot, all in SI units.
///
/// Frames (docs/model.md §1): frame 1 has its origin at the axle midpoint, X1 forward along the
/// heading theta, Y1 along the axle to wheel 1 ("left"), Z1 up. The chassis frame 3ch is frame 1
/// pitched by gamma about Y1 and moved by h along Z3ch to the chassis centre of mass.
struct Params {
  double m_ch = 0;  ///< chassis mass [kg]
  double m_w = 0;   ///< mass of one wheel [kg]
  double I_xx = 0;  ///< chassis principal inertia about X3ch (roll axis) through its CoM [kg m^2]
  double I_yy =
      0;  ///< chassis principal inertia about Y3ch (pitch axis, parallel to the axle) [kg m^2]
  double I_zz = 0;  ///< chassis principal inertia about Z3ch (axle-to-CoM axis) [kg m^2]
  double I1w = 0;   ///< wheel spin inertia about its axle (paper's I_1w, axis X4w) [kg m^2]
  double I2w = 0;   ///< wheel diametral inertia about a wheel diameter (paper's I_2w) [kg m^2]
  double r_w = 0;   ///< wheel radius [m]
  double l = 0;     ///< half the distance between the wheel mid-planes [m]
  double h = 0;     ///< distance from the axle midpoint to the chassis CoM [m]
  double g = 9.81;  ///< gravitational acceleration [m/s^2]
  /// Distance from the axle to the farthest point of the chassis along Z3ch, the paper's h + h'
  /// [m]. The chassis touches the floor when r_w + chassis_extent*cos(gamma) <= 0.
  double chassis_extent = 0;
  /// Viscous friction between each wheel and the chassis, on their relative rate [N m s/rad]
  /// (the appendix's f_bw).
  double b_axle = 0;
  /// Motor rotor inertia reflected through the gear to each wheel, n1^2 J_m [kg m^2], on the
  /// wheel-chassis relative angle (appendix (A3)-(A5), (A28)); 0 for ideal torque sources.
  double J_rotor = 0;
};

/// One row of the parameter table: the single list that the scenario parser, the JSON summary
/// and `twip presets` iterate over, so a new parameter is added in one place.
struct ParamField {
  std::string_view name;
  double Params::*member;
  std::string_view unit;
  std::string_view description;
  bool may_be_zero;  ///< false for masses, inertias, lengths that must be strictly positive
};

/// All parameter fields, in a fixed documented order.
std::span<const ParamField> ParamFields();

/// The fields for readers and writers (twip/common/fields.hpp): every ParamFields() entry as a
/// number; their requirements are Validate(const Params&)'s, which also relates them.
template <class V>
void VisitFields(Params& p, V& v) {
  for (const ParamField& f : ParamFields())
    v.Number({.key = f.name, .unit = f.unit, .doc = f.description, .bound = common::Bound::kAny},
             p.*f.member);
}

/// A violated physical requirement, naming the offending field.
using ParamError = FieldError;

/// Checks finiteness, positivity, and the triangle inequalities of both bodies' principal
/// inertias (chassis: each <= sum of the other two; axisymmetric wheel: I1w <= 2*I2w).
/// Returns an empty list for a physically valid set.
std::vector<ParamError> Validate(const Params& p);

/// The robot with a point mass `mass` [kg] added on the chassis axis at distance d [m] above the
/// axle (negative mass removes one): m_ch' = m_ch + mass, h' = (m_ch h + mass d) / m_ch', and
/// I_xx, I_yy about the new centre of mass by the parallel-axis theorem,
/// I' = I + m_ch (h - h')^2 + mass (d - h')^2; I_zz is unchanged (the mass is on the axis).
/// Throws std::invalid_argument if the result is not Validate()-clean (e.g. m_ch' <= 0).
Params WithPayload(const Params& p, double mass, double d);

/// A named parameter set with its provenance.
struct Preset {
  std::string_view name;
  std::string_view source;
  Params params;
};

/// All built-in presets.
std::span<const Preset> Presets();

/// The preset with this name, or nullptr.
const Preset* FindPreset(std::string_view name);

}  // namespace twip
