// Simulation of a RunSpec (twip/sim/spec.hpp) and what it records. Open loop: the plant, its
// input, an integrator, events and checks; with torque inputs the plant is
// twip::CalcTimeDerivatives (9 states), with voltage inputs
// twip::drive::CalcDrivenTimeDerivatives (11 states with the armature currents when L > 0, 9 when
// L = 0), driven by one integration loop for both. A closed loop (spec.loop) runs
// SimulateClosedLoop (twip/sim/closed_loop.hpp).
#pragma once

#include <complex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twip/control/reference.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/sim/spec.hpp"

namespace twip::sim {

/// What a closed loop adds to a sample: the controller's view and action, held since its last
/// tick (zero-order hold), and the last sensor readings.
struct LoopSample {
  control::ReferenceValues ref;       ///< references of the last tick
  State estimate;                     ///< the controller's state estimate at its last tick
  InputValues command;                ///< last command before limits [N m or V]
  InputValues applied;                ///< the command held on the plant, after limits [N m or V]
  double xi = 0;                      ///< true travelled distance r_w (phi1 + phi2)/2 [m]
  double gyro_pitch_rate = 0;         ///< last gyro reading about the chassis y axis [rad/s]
  double accel_pitch = 0;             ///< pitch from the last accelerometer reading [rad]
  double encoder1 = 0, encoder2 = 0;  ///< last quantised encoder angles phi_i - gamma [rad]
  double energy_drawn = 0;            ///< integral of the actuator power so far [J]
};

/// Everything recorded at one output time.
struct Sample {
  double t = 0;  ///< [s]
  State x;       ///< the mechanical state (the currents of a driven run are in `motor`)
  Input input;   ///< wheel torques [N m]: the input, or the motors' n1 K_t i in a driven run
  std::optional<drive::MotorOutputs> motor;  ///< voltage-driven runs only
  WheelRatesT<double> wheel_rates;
  EnergyT<double> energy;
  ContactForces forces;
  ContactPoints contacts;
  std::optional<LoopSample> loop;  ///< closed-loop runs only
};

struct SimulationResult;

/// A named, unit-carrying column of the output; the one list the CSV writer and reports use.
struct Signal {
  std::string_view name;
  std::string_view unit;
  std::string_view description;
  double (*get)(const Sample&);
  bool may_be_infinite = false;  ///< +-inf is a value (mu where a wheel lifts off), not an overflow
};
/// The mechanical columns; `with_motor` appends the motor columns of a voltage-driven run: applied
/// (clamped) voltages V1, V2 [V], currents i1, i2 [A], motor shaft speeds omega_m1, omega_m2
/// [rad/s] and the electrical input power P_el = V1 i1 + V2 i2 [W] (they read 0 on a sample
/// without motor outputs). Torque-driven runs have no motor columns.
/// `with_loop` appends the closed-loop columns (references, estimates, commands, measurements,
/// tracking errors; they read 0 on a sample without loop data).
std::span<const Signal> Signals(bool with_motor = false, bool with_loop = false);

/// The columns of a run's output: Signals() with the motor columns when its samples have motor
/// outputs and the closed-loop columns for a closed-loop run.
std::span<const Signal> Signals(const SimulationResult& run);
/// The unit of signal `s` in `run`: its unit, except for the closed loop's command columns
/// (unit "N*m|V"), which carry the unit of what the run commands (V with motor outputs).
std::string_view SignalUnit(const Signal& s, const SimulationResult& run);

/// Builds the sample at time t from the state (derived signals evaluated for `variant`; contact
/// forces under the external `loads`).
Sample MakeSample(const Params& p, Variant variant, double t, const State& x, const Input& in,
                  std::span<const AppliedForce> loads = {});

/// The sample of a voltage-driven run at driven state x (N = drive::DrivenStateSize(m): 11 with
/// the currents [A] when m.L > 0, 9 when L = 0) under commanded voltages v [V]: the motor outputs
/// of drive::CalcMotorOutputs, and the mechanical signals under the motor torques. Defined for
/// N = 9 and N = 11; throws std::invalid_argument if N does not match L.
template <int N>
Sample MakeDrivenSample(const Params& p, const drive::MotorParams& m, Variant variant, double t,
                        const Eigen::Matrix<double, N, 1>& x, const drive::VoltageInput& v,
                        std::span<const AppliedForce> loads = {});

struct SimulationEvent {
  std::string name;         ///< "pitch_limit" or "floor_contact"
  double t = 0;             ///< [s]
  std::string description;  ///< human-readable sentence
};

/// The motors over a voltage-driven run (peaks over the recorded samples).
struct MotorSummary {
  double peak_current = 0;  ///< max over samples and motors of |i| [A]
  double peak_voltage = 0;  ///< max of |applied V| (after clamping) [V]
  double peak_power = 0;    ///< max over samples of |P_el| = |V1 i1 + V2 i2| [W]
  /// Time in [0, final time] during which a command exceeds V_max, so at least one motor gets
  /// the clamped voltage [s]; exact, from the input signal (InputSignal::TimeBeyond).
  double saturation_time = 0;
};

/// Error statistics of one tracked quantity over a closed-loop run (error = value - reference).
struct TrackingMetric {
  std::string name;  ///< "pitch", "speed", "position", "heading", "yaw_rate", "cross_track"
  std::string unit;
  double rms = 0;    ///< root mean square over the samples from the reference's start
  double peak = 0;   ///< max |error| over the same samples
  double final = 0;  ///< error at the last sample
  /// Last time the error was outside its band max(2% of peak, floor) [s]; 0 if never, NaN if
  /// still outside at the end. Floors (above sensor noise and bias): pitch 1e-2 rad, speed
  /// 2e-2 m/s, position 1e-2 m, heading 1e-2 rad, yaw rate 2e-2 rad/s, cross-track 1e-2 m.
  double settling_time = 0;
  /// How far the error swings past zero, opposite to its initial sign, relative to its initial
  /// magnitude [%]; 0 when the initial error is 0.
  double overshoot = 0;
};

/// The figures of merit of a closed-loop run.
struct ClosedLoopSummary {
  std::string controller;  ///< kind name
  bool fell = false;       ///< the run ended on a pitch-limit or floor-contact event
  double fall_time = 0;    ///< [s] when it fell
  double peak_pitch = 0;   ///< max |gamma| [rad]
  std::vector<TrackingMetric> tracking;
  double peak_torque = 0;   ///< max |wheel torque| over the samples [N m]
  double peak_voltage = 0;  ///< voltage-driven: max |applied voltage| [V]
  double peak_current = 0;  ///< voltage-driven: max |armature current| [A]
  /// Time during which the held command exceeded its limit (torque_limit or V_max) on at least
  /// one wheel [s]; exact for the zero-order hold.
  double saturation_time = 0;
  /// Integral of the actuator power [J]: the motors' mechanical power sum tau_i (phi_i' - gamma')
  /// for torque commands, the electrical V1 i1 + V2 i2 for voltage commands; integrated as a
  /// state of the ODE.
  double energy_drawn = 0;
  long ticks = 0;                                  ///< controller ticks computed
  std::vector<std::complex<double>> design_poles;  ///< linear designs: closed-loop poles
  Eigen::MatrixXd gain;                            ///< linear designs: the state-feedback gain
};

struct SimulationResult {
  std::vector<Sample> samples;  ///< on the output grid, up to the end or the terminal event
  /// kNonFinite also when a recorded signal is NaN or overflows (an infinite contact force from
  /// a 1e308 m wheel, say) though the state stayed finite: such a run has not completed.
  numerics::OdeStatus status = numerics::OdeStatus::kCompleted;
  std::string message;                  ///< the solver's message when it failed
  std::vector<SimulationEvent> events;  ///< the terminal event, if the run ended on one
  std::vector<std::string> warnings;    ///< no-slip friction, wheel lift-off
  numerics::OdeStats stats;
  /// Mechanical energy change: max over the samples of |E(t) - E(0)| / |E(0)| (if E(0) = 0:
  /// divided by the largest |E(t)| of the run instead), E = kinetic +
  /// potential (CalcEnergy; the motors' magnetic energy is not in it). A conservation error only
  /// for unforced runs with b_axle = 0; torques, motors and friction change E physically.
  double max_energy_drift = 0;
  double max_mu_required = 0;         ///< max over samples and wheels of |F_horizontal| / N
  double min_normal_force = 0;        ///< min over samples and wheels [N]
  double wall_time = 0;               ///< [s]
  std::optional<MotorSummary> motor;  ///< voltage-driven runs only
  std::optional<ClosedLoopSummary> closed_loop;  ///< closed-loop runs only
  bool ok() const {
    return status == numerics::OdeStatus::kCompleted ||
           status == numerics::OdeStatus::kTerminalEvent;
  }
};

/// Integrates the run from t = 0 to spec.solver.duration (or its first terminal event). With
/// voltage inputs the driven plant is integrated; its armature currents (L > 0) start at 0 A
/// (motors de-energised at t = 0). A closed loop (spec.loop) is SimulateClosedLoop with the
/// controller of spec.loop->controller. Throws SpecError naming the fields ("section.key") for a
/// spec that Validate rejects, and for a controller that cannot be designed. A numerical failure
/// is not thrown: it is the result's status and message.
SimulationResult Simulate(const RunSpec& spec);

/// Global integration error, estimated against a reference run of the same scenario with a
/// tighter method: DOPRI5 at rtol/1000 and atol/1000, or RK4 at a quarter of the step.
struct IntegrationError {
  std::string reference;    ///< how the reference was run
  double max_position = 0;  ///< max over common samples of |(x, y) - reference| [m]
  double max_angle = 0;     ///< max of |theta|, |gamma| differences [rad]
  double max_speed = 0;     ///< max of |u| difference [m/s]
  double max_rate = 0;      ///< max of |theta_dot|, |gamma_dot| differences [rad/s]
};
IntegrationError EstimateIntegrationError(const RunSpec& spec, const SimulationResult& run);

}  // namespace twip::sim
