// Scenario files (TOML) -> a validated Scenario value, with --set overrides and precise errors.
//
// File format (every accepted table and key; anything else is an error):
//   [scenario]   name (default: the file's stem), description (default "")
//   [robot]      preset (required; see Presets()), then any ParamFields() name as an override
//   [motor]      optional; preset (required in the table; see drive::MotorPresets()), then any
//                drive::MotorParamFields() name (L, R, K_t, K_e, n1, V_max; V_max = inf: no limit)
//                and back_emf_side = "motor_shaft" | "wheel_side" as overrides
//   [model]      variant = "modified" | "conventional" (optional, default "modified")
//   [initial]    any kStateNames entry, default 0
//   [simulation] duration, output_step (both required) [s]; integrator = "rk4" | "dopri5"
//                (default "dopri5"); step [s] (RK4 fixed step, or DP initial step with 0 = auto;
//                default min(1e-3, output_step)); rtol, atol (defaults 1e-10, 1e-12);
//                max_step [s] (default output_step)
//   [input]      quantity = "torque" (default; channels tau1, tau2 [N m]) | "voltage" (channels
//                V1, V2 [V], needs [motor]); type = "constant" (default; CH1, CH2) | "step" (t_step
//                required, CH1_before, CH2_before, CH1, CH2) | "series" (file required: a CSV
//                with header t,CH1,CH2; interpolation = "linear" (default) | "hold"); times [s].
//                Channel 1 drives wheel 1 (left; V1 = the appendix's V_l), channel 2 wheel 2.
//   [events]     pitch_limit [rad] in (0, pi] (optional), floor_contact (default true)
//   [checks]     friction_coefficient > 0 (default 1.0)
//   [controller] the closed loop (docs/control.md): type = "smc" | "lqr" | "dlqr" | "place" | "pid"
//                (required); rate [Hz], delay [s], output = "torque" | "voltage" (needs [motor]),
//                torque_limit [N m]; then the type's keys: smc: model, c1..c3, k1..k6,
//                boundary_layer, speed_kp, max_pitch_ref; lqr/dlqr: q, r (arrays), integral =
//                "none" | "position" | "speed"; place: poles (numbers or "a+bj"), integral; pid:
//                balance_kp/ki/kd, velocity_kp/ki, position_kp, steering_kp/ki, heading_kp,
//                max_pitch_ref. Without [controller], the four tables below are errors, and with
//                it [input] is (the controller drives the wheels).
//   [sensors]    enabled (default true), seed, imu_rate, imu_height, gyro_noise, gyro_bias,
//                gyro_bias_drift, accel_noise, accel_bias, encoder_rate, encoder_counts
//   [estimator]  type = "true_state" (default) | "complementary" | "kalman" (need [sensors]);
//                time_constant, heading_rate = "encoders" | "gyro", rate_window,
//                accel_pitch_std, initial_bias_std, accel_inflation
//   [disturbance] push_time, push_duration, push_force_x, push_force_y, push_height;
//                payload_time, payload_mass, payload_height; slope, slope_direction [rad]
//   [reference]  t_step, gamma, u or position, theta_dot or theta; or waypoints = [[x, y], ...]
//                with speed, lookahead, arrive_radius
// The motors never change the mechanics: the reflected rotor inertia and the axle friction are
// [robot] J_rotor and b_axle whether or not [motor] is given. With torque inputs a [motor] table
// is validated and recorded but not simulated.
// Integers are accepted for floats. The angles and rates of [initial] (theta, gamma, phi1, phi2,
// theta_dot, gamma_dot) and pitch_limit also accept strings "[-][NUMBER*]pi[/NUMBER]".
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "twip/control/loop_spec.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"
#include "twip/sim/input.hpp"

namespace twip {

enum class IntegratorKind { kRk4, kDormandPrince54 };

std::string_view IntegratorName(IntegratorKind k);                     ///< "rk4" / "dopri5"
std::optional<IntegratorKind> ParseIntegrator(std::string_view name);  ///< inverse

/// A fully resolved and validated simulation set-up.
struct Scenario {
  std::string source;          ///< file path, or "<built-in>" / "<string>"
  std::string name;            ///< [scenario] name, default: the source's file stem
  std::string description;     ///< [scenario] description, default ""
  std::string preset;          ///< [robot] preset name
  Params params;               ///< the preset with the [robot] overrides applied, validated
  Variant variant = Variant::kModified;  ///< [model] variant
  State initial;               ///< [initial], SI units (m, rad, m/s, rad/s)
  double duration = 0;         ///< [simulation] duration [s] > 0
  double output_step = 0;      ///< [simulation] output_step [s], 0 < output_step <= duration
  IntegratorKind integrator = IntegratorKind::kDormandPrince54;  ///< [simulation] integrator
  double step = 1e-3;          ///< [simulation] RK4 fixed step / DP initial step (0 = auto) [s]
  double rtol = 1e-10;         ///< [simulation] relative tolerance (DP) > 0
  double atol = 1e-12;         ///< [simulation] absolute tolerance (DP) > 0
  double max_step = 0;         ///< [simulation] largest DP step [s] > 0, default output_step
  /// [motor] preset name and parameters (overrides applied, validated); absent: no [motor].
  std::string motor_preset;
  std::optional<drive::MotorParams> motor;
  /// [input] quantity: wheel torques, or motor voltages (then `motor` is set).
  InputQuantity input_quantity = InputQuantity::kTorque;
  InputSignal input;           ///< [input] channels, in the unit of input_quantity (N m or V)
  /// [input] file of a series, resolved and made absolute (empty for other input kinds).
  std::filesystem::path input_file;
  std::optional<double> pitch_limit;  ///< [events] |pitch| limit [rad] in (0, pi]; absent: none
  bool floor_contact = true;   ///< [events] stop when the chassis touches the floor
  double friction_coefficient = 1.0;  ///< [checks] mu > 0 for the no-slip warning
  /// [controller], [sensors], [estimator], [disturbance], [reference]: present when the scenario
  /// has a [controller] table (then input_quantity is the controller's output and `input` is 0).
  std::optional<control::ClosedLoopSpec> closed_loop;
};

/// A scenario that cannot be used: one message naming where and what.
///
/// what() is "FILE:LINE: KEY: message". For a --set override it is
/// "--set KEY=VALUE: KEY: message" (file "--set", line 0). Line 0 in a file means the key has
/// no line (its table is absent) and is left out of what(); an empty key is left out too.
struct ScenarioError : std::runtime_error {
  ScenarioError(std::string file, int line, std::string key, std::string message,
                std::string override_text = {});
  std::string file;           ///< scenario or CSV path, or "--set"
  int line;                   ///< 1-based line of the offending value, or 0
  std::string key;            ///< dotted key, e.g. "initial.gamma" (may be empty for syntax errors)
  std::string message;        ///< the message alone, without location and key
  std::string override_text;  ///< the offending "KEY=VALUE" when file == "--set"
};

/// Reads and validates a scenario file. Relative [input] file paths are resolved against the
/// file's directory. `overrides` are "table.key=VALUE" strings applied before validation.
/// Throws ScenarioError (also when the file cannot be read).
Scenario LoadScenario(const std::filesystem::path& path,
                      std::span<const std::string> overrides = {});

/// As LoadScenario, from text. `source_name` is used in errors and as Scenario::source; the
/// default name is its stem (or "scenario" for names like "<string>"). Relative [input] file
/// paths in the text are resolved against `base_dir` (empty: the current directory); those given
/// by a --set override against the current directory.
///
/// Each override is "KEY=VALUE", KEY a dotted "table.key". VALUE is read as a TOML value (number,
/// boolean, "quoted string") or, when that fails, taken as a bare string (model.variant=
/// conventional, initial.gamma=pi/4). A valid key that is missing is created.
Scenario ParseScenario(std::string_view toml_text, std::string_view source_name,
                       std::span<const std::string> overrides = {},
                       const std::filesystem::path& base_dir = {});

/// A scenario text parsed once, for many scenarios that differ in overrides (a sweep's runs, a
/// region of attraction's cells): With(o) gives what ParseScenario(toml_text, source_name,
/// fixed_overrides followed by o, base_dir) gives, the same Scenario or the same ScenarioError,
/// without parsing the text again (a scenario that fails is parsed afresh, for the error's line).
/// Thread-safe With.
class ScenarioTemplate {
 public:
  ScenarioTemplate(std::string_view toml_text, std::string_view source_name,
                   std::span<const std::string> fixed_overrides = {},
                   const std::filesystem::path& base_dir = {});
  Scenario With(std::span<const std::string> overrides) const;

 private:
  struct Parsed;
  std::shared_ptr<const Parsed> parsed_;
};

/// Why the dotted KEY ("table.key") cannot be given as an override (`--set KEY=VALUE`, a sweep
/// parameter): the same message ParseScenario's error would carry; "" when the key is valid.
std::string CheckOverrideKey(std::string_view key);

/// The built-in default: the Table 6 open-loop case, identical to
/// examples/ghaffari2015_table6.toml.
std::string_view DefaultScenarioText();

/// Canonical TOML of a resolved scenario: every field, all parameters spelled out, the series
/// file as an absolute path, numbers in shortest round-trip form. ParseScenario of the result
/// gives back the same Scenario (except `source`).
std::string ToToml(const Scenario& s);

/// Value of "[-][NUMBER*]pi[/NUMBER]" (spaces allowed between the parts), e.g. "pi/5",
/// "-3*pi/4", "0.5*pi"; nullopt if the text has another form or gives a non-finite value.
/// Computed as (NUMBER*pi)/NUMBER, so "pi/5" == M_PI/5 exactly.
std::optional<double> ParsePiExpression(std::string_view text);

}  // namespace twip
