// Feedback controllers of the closed loop: the sliding-mode controller of Ghaffari et al. (2015)
// Section 3, LQR (continuous and discrete), pole placement and the cascade PID of the motor
// appendix. Each is a sampled-data law: at every tick it maps a state estimate and the references
// to wheel torques [N m] or motor voltages [V].
#pragma once

#include <complex>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twip/common/errors.hpp"
#include "twip/common/fields.hpp"
#include "twip/control/reference.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/input.hpp"

namespace twip::control {

enum class ControllerKind {
  kSlidingMode,    ///< "smc": Section 3, (36)-(46) with corrected coefficients
  kLqr,            ///< "lqr": continuous-time LQR on the linearised plant
  kDiscreteLqr,    ///< "dlqr": discrete LQR on the zero-order-hold discretisation at the rate
  kPolePlacement,  ///< "place": state feedback with the requested closed-loop poles
  kCascadePid,     ///< "pid": balance (pitch), velocity (wheel speed) and steering (yaw) loops
};
std::string_view ControllerKindName(ControllerKind k);
std::optional<ControllerKind> ParseControllerKind(std::string_view name);

/// Sliding-mode gains, named as in the paper: surfaces s1 = e3' + c1 e3 (longitudinal),
/// s2 = e5' + c2 e5 (zero dynamics, pitch), s3 = e1' + c3 e1 (rotational); approach laws
/// s' = -k_a sat(s / phi) - k_b s with (k1, k2), (k3, k4), (k5, k6).
struct SlidingModeSpec {
  double c1 = 0.5, c2 = 5.0, c3 = 2.0;  ///< [1/s]
  double k1 = 0.05, k2 = 0.5;           ///< [m/s^2], [1/s]
  double k3 = 1.0, k4 = 5.0;            ///< [rad/s^2], [1/s]
  double k5 = 1.0, k6 = 3.0;            ///< [rad/s^2], [1/s]
  /// Boundary layer phi of sat(s / phi) in each surface's unit; 0 gives the discontinuous sgn().
  double boundary_layer = 0.05;
  /// Outer speed loop (not in the paper; 0 = off): gamma_d = gamma_ref + speed_kp (u_ref - u)
  /// [rad per m/s], clamped to +-max_pitch_ref [rad].
  double speed_kp = 0;
  double max_pitch_ref = 0.2;
  /// The model the controller is built on: kModified, or kConventional (no
  /// -(Lambda_theta/X_theta) theta' u in tau_w (46)).
  Variant model = Variant::kModified;
};

/// Which integral the linear state feedback adds to its state.
enum class IntegralAction { kNone, kPosition, kSpeed };
std::string_view IntegralActionName(IntegralAction a);
std::optional<IntegralAction> ParseIntegralAction(std::string_view name);

/// LQR weights / poles on the controller state z = [xi, theta, gamma, u, theta_dot, gamma_dot]
/// (+ the integral of xi - xi_ref or u - u_ref with integral action), SI units.
struct LinearFeedbackSpec {
  /// Diagonal state weight, 6 entries (7 with integral action); empty: DefaultQ(integral).
  std::vector<double> q;
  std::vector<double> r = {1, 1};  ///< diagonal input weight (2 entries)
  IntegralAction integral = IntegralAction::kNone;
  std::vector<std::complex<double>> poles;  ///< pole placement: 6 (or 7) closed-loop poles [1/s]
};

/// The default LQR state weight: {1, 1, 10, 1, 0.1, 0.1}, and 1 on the integral with integral
/// action.
std::vector<double> DefaultQ(IntegralAction integral);
/// The state weight a design uses: spec.q, or DefaultQ(spec.integral) when it is empty.
std::vector<double> EffectiveQ(const LinearFeedbackSpec& spec);

/// Cascade PID gains, in the unit of the command (N m or V) per unit of error.
struct CascadePidSpec {
  double balance_kp = 0, balance_ki = 0, balance_kd = 0;  ///< pitch loop, per rad (, rad s, rad/s)
  double velocity_kp = 0, velocity_ki = 0;  ///< speed loop: pitch reference [rad] per m/s (, m)
  double position_kp = 0;                   ///< position loop: speed reference [m/s] per m
  double steering_kp = 0, steering_ki = 0;  ///< yaw-rate loop, per rad/s (, rad)
  double heading_kp = 0;                    ///< heading loop: yaw-rate reference [1/s] per rad
  double max_pitch_ref = 0.2;               ///< [rad] limit of the velocity loop's output
};

/// The scenario's [controller] table.
struct ControllerSpec {
  ControllerKind kind = ControllerKind::kLqr;
  double rate = 200;  ///< controller sample rate [Hz]
  double delay = 0;   ///< computation delay between sampling and applying a command [s]
  /// What the controller commands: wheel torques, or motor voltages (needs [motor]).
  InputQuantity output = InputQuantity::kTorque;
  /// Per-wheel torque limit [N m] of a torque-commanding controller (inf: none). A voltage
  /// command is limited by the motor's V_max.
  double torque_limit = std::numeric_limits<double>::infinity();
  SlidingModeSpec smc;
  LinearFeedbackSpec linear;
  CascadePidSpec pid;
};

/// A sampled-data feedback law. Not thread-safe; one instance per run.
class Controller {
 public:
  virtual ~Controller() = default;
  /// The command at tick time t [s] from the state estimate x_hat and the references: wheel
  /// torques tau1, tau2 [N m] or voltages V1, V2 [V] (ControllerSpec::output), before limits.
  virtual InputValues Compute(double t, const State& x_hat, const ReferenceValues& ref) = 0;
  /// The command as applied after the limits, for anti-windup of integrating controllers.
  virtual void Applied(const InputValues& commanded, const InputValues& applied) {
    (void)commanded;
    (void)applied;
  }
  /// Closed-loop poles of the design model [1/s] (continuous) or as z-plane eigenvalues
  /// (discrete); empty where the design has none (SMC, PID).
  virtual std::vector<std::complex<double>> DesignPoles() const { return {}; }
  /// Feedback gain of a linear design (rows: the 2 commands, columns: the controller state).
  virtual Eigen::MatrixXd Gain() const { return {}; }
};

// ---- field lists (twip/common/fields.hpp) --------------------------------------------------

namespace fields {
inline constexpr std::string_view kControllerKinds[] = {"smc", "lqr", "dlqr", "place", "pid"};
inline constexpr std::string_view kIntegralActions[] = {"none", "position", "speed"};
}  // namespace fields

/// The sliding-mode gains (SlidingModeSpec).
template <class V>
void VisitFields(SlidingModeSpec& g, V& v) {
  v.Choice({.key = "model",
            .doc = "the model the law is built on (conventional: without "
                   "-(Lambda_theta/X_theta) theta' u in (46))",
            .choices = kVariantNames,
            .choice_what = "model variant"},
           g.model);
  constexpr common::Bound kNonNeg = common::Bound::kNonNegative;
  v.Number({.key = "c1",
            .unit = "1/s",
            .doc = "surface s1 = e3' + c1 e3 (longitudinal)",
            .bound = kNonNeg},
           g.c1);
  v.Number({.key = "c2",
            .unit = "1/s",
            .doc = "surface s2 = e5' + c2 e5 (pitch), > 0",
            .bound = kNonNeg},
           g.c2);
  v.Number({.key = "c3",
            .unit = "1/s",
            .doc = "surface s3 = e1' + c3 e1 (rotational)",
            .bound = kNonNeg},
           g.c3);
  v.Number({.key = "k1", .unit = "m/s^2", .doc = "s1 approach: switching gain", .bound = kNonNeg},
           g.k1);
  v.Number({.key = "k2", .unit = "1/s", .doc = "s1 approach: proportional gain", .bound = kNonNeg},
           g.k2);
  v.Number({.key = "k3", .unit = "rad/s^2", .doc = "s2 approach: switching gain", .bound = kNonNeg},
           g.k3);
  v.Number({.key = "k4", .unit = "1/s", .doc = "s2 approach: proportional gain", .bound = kNonNeg},
           g.k4);
  v.Number({.key = "k5", .unit = "rad/s^2", .doc = "s3 approach: switching gain", .bound = kNonNeg},
           g.k5);
  v.Number({.key = "k6", .unit = "1/s", .doc = "s3 approach: proportional gain", .bound = kNonNeg},
           g.k6);
  v.Number({.key = "boundary_layer",
            .unit = "surface units",
            .doc = "phi of sat(s / phi); 0 gives the discontinuous sgn()",
            .bound = kNonNeg},
           g.boundary_layer);
  v.Number({.key = "speed_kp",
            .unit = "rad/(m/s)",
            .doc = "outer speed loop: gamma_d = gamma_ref + speed_kp (u_ref - u); 0 = off",
            .bound = kNonNeg},
           g.speed_kp);
  v.Number({.key = "max_pitch_ref",
            .unit = "rad",
            .doc = "limit of the speed loop's pitch "
                   "reference",
            .bound = kNonNeg},
           g.max_pitch_ref);
}

/// The cascade PID gains (CascadePidSpec), in the command's unit (N m or V) per unit of error.
template <class V>
void VisitFields(CascadePidSpec& g, V& v) {
  constexpr common::Bound kNonNeg = common::Bound::kNonNegative;
  v.Number({.key = "balance_kp",
            .unit = "cmd/rad",
            .doc = "pitch loop, proportional (> 0)",
            .bound = kNonNeg},
           g.balance_kp);
  v.Number(
      {.key = "balance_ki", .unit = "cmd/(rad s)", .doc = "pitch loop, integral", .bound = kNonNeg},
      g.balance_ki);
  v.Number({.key = "balance_kd",
            .unit = "cmd/(rad/s)",
            .doc = "pitch loop, derivative (> 0)",
            .bound = kNonNeg},
           g.balance_kd);
  v.Number({.key = "velocity_kp",
            .unit = "rad/(m/s)",
            .doc = "speed loop: pitch reference per "
                   "speed error",
            .bound = kNonNeg},
           g.velocity_kp);
  v.Number({.key = "velocity_ki", .unit = "rad/m", .doc = "speed loop, integral", .bound = kNonNeg},
           g.velocity_ki);
  v.Number({.key = "position_kp",
            .unit = "1/s",
            .doc = "position loop: speed reference per "
                   "position error",
            .bound = kNonNeg},
           g.position_kp);
  v.Number({.key = "steering_kp",
            .unit = "cmd/(rad/s)",
            .doc = "yaw-rate loop, proportional",
            .bound = kNonNeg},
           g.steering_kp);
  v.Number(
      {.key = "steering_ki", .unit = "cmd/rad", .doc = "yaw-rate loop, integral", .bound = kNonNeg},
      g.steering_ki);
  v.Number({.key = "heading_kp",
            .unit = "1/s",
            .doc = "heading loop: yaw-rate reference per "
                   "heading error",
            .bound = kNonNeg},
           g.heading_kp);
  v.Number({.key = "max_pitch_ref",
            .unit = "rad",
            .doc = "limit of the velocity loop's output",
            .bound = kNonNeg},
           g.max_pitch_ref);
}

/// [controller]: the common keys, then the keys of its type.
template <class V>
void VisitFields(ControllerSpec& c, V& v) {
  v.Choice({.key = "type",
            .doc = "the feedback law",
            .required = true,
            .required_text = "missing: the controller type (smc, lqr, dlqr, place or pid)",
            .choices = fields::kControllerKinds,
            .choice_what = "controller type",
            .discriminator = true},
           c.kind);
  v.Number({.key = "rate",
            .unit = "Hz",
            .doc = "controller sample rate",
            .bound = common::Bound::kPositive},
           c.rate);
  v.Number({.key = "delay",
            .unit = "s",
            .doc = "computation delay between sampling and applying "
                   "a command",
            .bound = common::Bound::kRange,
            .lo = 0,
            .hi = 10,
            .range_text = "must be at most 10 s (got {})"},
           c.delay);
  v.Choice({.key = "output",
            .doc = "wheel torques, or motor voltages (needs [motor])",
            .choices = kInputQuantityNames,
            .choice_what = "controller output"},
           c.output);
  v.Number({.key = "torque_limit",
            .unit = "N*m",
            .doc = "per-wheel torque limit of a torque "
                   "command (default: none)",
            .bound = common::Bound::kPositive,
            .infinity_is_none = true,
            .default_text = "none"},
           c.torque_limit);
  using K = ControllerKind;
  v.When(c.kind == K::kSlidingMode, "type = smc", [&] { VisitFields(c.smc, v); });
  LinearFeedbackSpec& l = c.linear;
  v.When(c.kind == K::kLqr || c.kind == K::kDiscreteLqr, "type = lqr | dlqr", [&] {
    v.Numbers({.key = "q",
               .unit = "SI",
               .doc = "diagonal state weight on [xi, theta, gamma, u, "
                      "theta', gamma'] (+ the integral)",
               .default_text = "[1, 1, 10, 1, 0.1, 0.1], and 1 on the integral"},
              l.q, EffectiveQ(l));
    v.Numbers({.key = "r", .unit = "SI", .doc = "diagonal input weight on the two commands"}, l.r,
              l.r);
  });
  v.When(c.kind == K::kPolePlacement, "type = place", [&] {
    v.Complexes({.key = "poles",
                 .unit = "1/s",
                 .doc = "the closed-loop poles, numbers or "
                        "strings like \"-3+2j\"",
                 .required = true,
                 .required_text = "missing: pole placement needs the closed-loop poles [1/s]"},
                l.poles);
  });
  v.When(c.kind == K::kLqr || c.kind == K::kDiscreteLqr || c.kind == K::kPolePlacement,
         "type = lqr | dlqr | place", [&] {
           v.Choice({.key = "integral",
                     .doc = "integral action on the travelled distance or "
                            "the speed",
                     .choices = fields::kIntegralActions,
                     .choice_what = "integral action"},
                    l.integral);
         });
  v.When(c.kind == K::kCascadePid, "type = pid", [&] { VisitFields(c.pid, v); });
}

/// The requirements of `spec` alone, by field (bare keys: "rate", "q"): every field's bound
/// (VisitFields), the weights' and poles' counts, positive definite r, balance_kp and balance_kd
/// > 0, c2 > 0. The design's own requirements (a stabilising Riccati solution, placeable poles,
/// a rate above the closed loop's bandwidth) are MakeController's.
std::vector<FieldError> Validate(const ControllerSpec& spec);

/// The rules of each law beyond its fields' bounds (Validate composes them; the controllers'
/// constructors check them too).
std::vector<FieldError> ValidateSlidingModeRules(const SlidingModeSpec& g);
std::vector<FieldError> ValidateCascadePidRules(const CascadePidSpec& g);
std::vector<FieldError> ValidateLinearFeedbackRules(ControllerKind kind,
                                                    const LinearFeedbackSpec& l);

/// Builds the controller of `spec` for the nominal robot `p` (and motors `m` when the output is a
/// voltage, or when a torque-designed law must be converted to voltages). Throws SpecError naming
/// the field (bare keys) for a spec that Validate rejects and for a design that fails.
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Params& p,
                                           const std::optional<drive::MotorParams>& m);

}  // namespace twip::control
