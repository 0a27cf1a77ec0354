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

#include "twip/control/reference.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/sim/input.hpp"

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
  std::vector<double> q = {1, 1, 10, 1, 0.1, 0.1};  ///< diagonal state weight (6 or 7 entries)
  std::vector<double> r = {1, 1};                  ///< diagonal input weight (2 entries)
  IntegralAction integral = IntegralAction::kNone;
  std::vector<std::complex<double>> poles;  ///< pole placement: 6 (or 7) closed-loop poles [1/s]
};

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
  double rate = 200;   ///< controller sample rate [Hz]
  double delay = 0;    ///< computation delay between sampling and applying a command [s]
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

/// Builds the controller of `spec` for the nominal robot `p` (and motors `m` when the output is a
/// voltage, or when a torque-designed law must be converted to voltages). Throws
/// std::invalid_argument naming the field for invalid gains or weights.
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Params& p,
                                           const std::optional<drive::MotorParams>& m);

}  // namespace twip::control
