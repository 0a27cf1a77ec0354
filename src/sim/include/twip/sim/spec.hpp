// What a simulation is asked to do, as plain values: the plant, its initial state, how to
// integrate and record, the open-loop input, terminal events, validity checks and, optionally,
// the closed loop. Every default runs: a default RunSpec is the Table 5 robot at rest upright for
// 10 s. The scenario file format (twip/scenario) is one reader and writer of these values; code
// builds them directly:
//
//   twip::sim::RunSpec run;
//   run.initial = twip::Table6InitialState();
//   run.solver.duration = 10;  // [s]
//   const twip::sim::SimulationResult r = twip::sim::Simulate(run);
//
// Each section has one field list (VisitFields below, and in the headers of the control and
// estimation specs), named as the tables and keys of a scenario file; VisitSections walks them
// all. Validate checks every field against its documented range and the sections against each
// other, and names each violation by its "section.key" path.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "twip/common/errors.hpp"
#include "twip/common/fields.hpp"
#include "twip/control/controller.hpp"
#include "twip/control/reference.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/estimation/estimation.hpp"
#include "twip/model/dynamics.hpp"
#include "twip/model/input.hpp"
#include "twip/model/params.hpp"
#include "twip/model/state.hpp"
#include "twip/numerics/ode.hpp"
#include "twip/sim/input.hpp"

namespace twip::sim {

/// The robot, its motors and which equations of motion ([robot], [motor], [model]).
struct PlantSpec {
  Params robot = FindPreset("ghaffari2015")->params;  ///< default: Table 5 of Ghaffari (2015)
  /// DC motors (appendix A). Needed for voltage inputs and voltage-commanding controllers; with
  /// torque inputs they are validated and recorded but not simulated. The reflected rotor inertia
  /// and the axle friction are robot.J_rotor and robot.b_axle either way.
  std::optional<drive::MotorParams> motor;
  Variant variant = Variant::kModified;  ///< the paper's MM, or its CM
};

/// How long to simulate, how often to record, and how to integrate ([simulation]).
struct SolverSpec {
  double duration = 10;       ///< simulated time [s], > 0
  double output_step = 0.01;  ///< time between recorded samples [s], in (0, duration]
  numerics::Method method =
      numerics::Method::kDormandPrince54;  ///< "rk4" (fixed step) or "dopri5" (adaptive)
  /// RK4: the fixed step, in (0, output_step] [s]. DOPRI5: the initial step, 0 = automatic [s].
  /// Unset: min(1e-3, output_step).
  std::optional<double> step;
  double rtol = 1e-10;             ///< DOPRI5 relative tolerance of the local error, > 0
  double atol = 1e-12;             ///< DOPRI5 absolute tolerance of the local error, > 0
  std::optional<double> max_step;  ///< DOPRI5 largest step [s], > 0; unset: output_step

  double Step() const { return step.value_or(std::min(1e-3, output_step)); }
  double MaxStep() const { return max_step.value_or(output_step); }
};

/// The open-loop input ([input]); ignored by a closed loop, whose controller drives the wheels.
struct InputSpec {
  InputQuantity quantity = InputQuantity::kTorque;  ///< torques, or voltages (needs motors)
  InputSignal signal;  ///< the two channels over time, in the unit of `quantity`
};

/// Terminal events: conditions that end a run ([events]).
struct EventSpec {
  std::optional<double> pitch_limit;  ///< end when |pitch| exceeds this [rad], in (0, pi]
  bool floor_contact = true;          ///< end when the chassis touches the floor
};

/// Checks over the recorded samples that warn when the model leaves its validity ([checks]).
struct CheckSpec {
  double friction_coefficient = 1.0;  ///< mu > 0: warn when rolling without slip needs more
};

/// A force on the chassis over [t, t + duration), in frame 1 (it turns with the robot).
struct PushSpec {
  double t = 1;           ///< start [s], >= 0
  double duration = 0.1;  ///< [s], > 0
  double force_x = 0;     ///< forward [N]
  double force_y = 0;     ///< to the left [N]
  /// Point of the chassis axis above the axle where it acts [m]; unset: the robot's h.
  std::optional<double> height;
};

/// A point mass put on the chassis axis at time t (the chassis' mass, centre of mass and inertia
/// change; the state is continuous). The controller keeps its nominal design.
struct PayloadSpec {
  double t = 1;                  ///< [s], >= 0
  double mass = 0;               ///< [kg] (negative: removed)
  std::optional<double> height;  ///< on the chassis axis above the axle [m]; unset: the robot's h
};

/// Pushes, payload changes and a slope acting on a closed loop ([disturbance]).
struct DisturbanceSpec {
  std::optional<PushSpec> push;
  std::optional<PayloadSpec> payload;
  double slope = 0;            ///< floor inclination [rad], |slope| < pi/2
  double slope_direction = 0;  ///< azimuth of the uphill direction from X0 [rad]
};

/// Everything of a closed loop beyond the open-loop plant ([controller], [sensors], [estimator],
/// [disturbance], [reference]).
struct ClosedLoopSpec {
  control::ControllerSpec controller;
  estimation::SensorSpec sensors;
  estimation::EstimatorSpec estimator;
  DisturbanceSpec disturbance;
  control::ReferenceSpec reference;
};

/// One simulation: the plant from `initial` over solver.duration, driven by `input` (open loop)
/// or by `loop` (closed loop).
struct RunSpec {
  PlantSpec plant;
  State initial;  ///< [initial], SI units (m, rad, m/s, rad/s); default: upright at rest
  SolverSpec solver;
  InputSpec input;
  EventSpec events;
  CheckSpec checks;
  std::optional<ClosedLoopSpec> loop;
};

/// What drives the wheels of the run: the controller's output in a closed loop, else the input.
InputQuantity DrivingQuantity(const RunSpec& spec);

/// Every violated requirement of the spec, by "section.key" path: each field's range (the field
/// lists), the robot's and motors' physical requirements (Validate(Params), drive::Validate),
/// and the rules between fields (output_step <= duration, voltages need motors, an estimator
/// needs sensors, ...). Empty for a spec that Simulate accepts. The controller's design (Riccati
/// solve, placement, sample rate against the closed loop's bandwidth) is checked when the run
/// builds it: Simulate throws a SpecError naming the field then.
std::vector<FieldError> Validate(const RunSpec& spec);

// ---- field lists ---------------------------------------------------------------------------

namespace fields {
inline constexpr std::string_view kMethods[] = {"rk4", "dopri5"};
inline constexpr std::string_view kInputTypes[] = {"constant", "step", "series"};
inline constexpr std::string_view kInterpolations[] = {"linear", "hold"};
/// The largest number of output samples a run may record (guards against output_step typos).
inline constexpr double kMaxSamples = 1e8;
/// The largest number of steps of any kind a run may take: integrator steps (the solver's
/// OdeOptions::max_steps), controller ticks, sensor samples. Validate refuses a run whose
/// duration needs more (a 1e12 Hz controller would never end, an RK4 step of 1e-300 would spend
/// its steps and fail), before it starts.
inline constexpr double kMaxSteps = 1e8;
}  // namespace fields

/// [simulation]
template <class V>
void VisitFields(SolverSpec& s, V& v) {
  v.Number({.key = "duration",
            .unit = "s",
            .doc = "simulated time",
            .bound = common::Bound::kPositive,
            .required = true,
            .required_text = "missing required key: simulated time [s]"},
           s.duration);
  v.Number({.key = "output_step",
            .unit = "s",
            .doc = "time between recorded samples",
            .bound = common::Bound::kPositive,
            .required = true,
            .required_text = "missing required key: time between output samples [s]"},
           s.output_step);
  v.Choice({.key = "integrator",
            .doc = "rk4: classic Runge-Kutta, fixed step; dopri5: "
                   "Dormand-Prince 5(4), adaptive",
            .choices = fields::kMethods,
            .choice_what = "integrator"},
           s.method);
  v.OptionalNumber({.key = "step",
                    .unit = "s",
                    .doc = "rk4: the fixed step; dopri5: the initial step (0: automatic); "
                           "default min(1e-3, output_step)",
                    .default_text = "min(1e-3, output_step)"},
                   s.step, s.Step());
  v.Number({.key = "rtol",
            .unit = "1",
            .doc = "dopri5: relative tolerance of the local error",
            .bound = common::Bound::kPositive},
           s.rtol);
  v.Number({.key = "atol",
            .unit = "state units",
            .doc = "dopri5: absolute tolerance of the "
                   "local error",
            .bound = common::Bound::kPositive},
           s.atol);
  v.OptionalNumber({.key = "max_step",
                    .unit = "s",
                    .doc = "dopri5: largest step; default "
                           "output_step",
                    .bound = common::Bound::kPositive,
                    .default_text = "output_step"},
                   s.max_step, s.MaxStep());
}

/// [events]
template <class V>
void VisitFields(EventSpec& e, V& v) {
  v.OptionalNumber({.key = "pitch_limit",
                    .unit = "rad",
                    .doc = "end the run when |pitch| "
                           "exceeds this (default: none)",
                    .bound = common::Bound::kRange,
                    .lo = 0,
                    .hi = 3.141592653589793,
                    .lo_open = true,
                    .range_text = "must be in (0, pi] rad, got {}",
                    .angle = true,
                    .default_text = "none"},
                   e.pitch_limit, std::nullopt);
  v.Bool({.key = "floor_contact", .doc = "end the run when the chassis touches the floor"},
         e.floor_contact);
}

/// [checks]
template <class V>
void VisitFields(CheckSpec& c, V& v) {
  v.Number({.key = "friction_coefficient",
            .unit = "1",
            .doc = "warn when rolling without slip needs a larger friction coefficient",
            .bound = common::Bound::kPositive},
           c.friction_coefficient);
}

/// [disturbance]: push_* keys make a push, payload_* keys a payload change; `robot` gives the
/// default heights.
template <class V>
void VisitFields(DisturbanceSpec& d, const Params& robot, V& v) {
  v.Group("push_", d.push, [&](PushSpec& p) {
    v.Number({.key = "push_time",
              .unit = "s",
              .doc = "start of the push",
              .bound = common::Bound::kNonNegative,
              .required = true,
              .required_text = "missing: a push needs its start time [s]"},
             p.t);
    v.Number({.key = "push_duration",
              .unit = "s",
              .doc = "how long it pushes",
              .bound = common::Bound::kPositive},
             p.duration);
    v.Number({.key = "push_force_x", .unit = "N", .doc = "force forward (frame 1)"}, p.force_x);
    v.Number({.key = "push_force_y", .unit = "N", .doc = "force to the left (frame 1)"}, p.force_y);
    v.OptionalNumber({.key = "push_height",
                      .unit = "m",
                      .doc = "where it acts, on the chassis "
                             "axis above the axle; default h",
                      .default_text = "the robot's h"},
                     p.height, p.height.value_or(robot.h));
  });
  v.Group("payload_", d.payload, [&](PayloadSpec& p) {
    v.Number({.key = "payload_time",
              .unit = "s",
              .doc = "when the mass is put on",
              .bound = common::Bound::kNonNegative},
             p.t);
    v.Number({.key = "payload_mass",
              .unit = "kg",
              .doc = "the point mass (negative: removed)",
              .required = true,
              .required_text = "missing: the payload's mass [kg]"},
             p.mass);
    v.OptionalNumber({.key = "payload_height",
                      .unit = "m",
                      .doc = "where it sits, on the chassis "
                             "axis above the axle; default h",
                      .default_text = "the robot's h"},
                     p.height, p.height.value_or(robot.h));
  });
  v.Number({.key = "slope",
            .unit = "rad",
            .doc = "floor inclination",
            .bound = common::Bound::kRange,
            .lo = -1.5707963267948966,
            .hi = 1.5707963267948966,
            .lo_open = true,
            .hi_open = true,
            .range_text = "must be in (-pi/2, pi/2) rad",
            .angle = true},
           d.slope);
  v.Number({.key = "slope_direction",
            .unit = "rad",
            .doc = "azimuth of the uphill direction "
                   "from X0",
            .angle = true},
           d.slope_direction);
}

/// Every section of the run, in file order, with its name: v.Section(name, visit) for each;
/// `visit(v)` visits the section's fields. The robot's and motors' sections list their
/// parameter tables (ParamFields(), drive::MotorParamFields()); the closed-loop sections are
/// visited only when `spec.loop` is set.
template <class V>
void VisitSections(RunSpec& spec, V& v);

/// [input], without the series' file (a file format's concern): type and quantity, then the keys
/// of that type for that quantity's channels (tau1, tau2 or V1, V2 [, _before], t_step,
/// interpolation).
template <class V>
void VisitFields(InputSpec& in, V& v) {
  InputSignal& s = in.signal;
  v.Choice({.key = "type",
            .doc = "constant, a step at t_step, or a CSV time series",
            .choices = fields::kInputTypes,
            .choice_what = "input type",
            .discriminator = true},
           s.kind);
  v.Choice({.key = "quantity",
            .doc = "what the channels are: wheel torques [N m] or motor "
                   "voltages [V] (needs [motor])",
            .choices = kInputQuantityNames,
            .choice_what = "input quantity",
            .discriminator = true},
           in.quantity);
  for (InputQuantity q : {InputQuantity::kTorque, InputQuantity::kVoltage}) {
    const bool torque = q == InputQuantity::kTorque;
    const std::string_view unit = torque ? "N*m" : "V";
    v.When(in.quantity == q, torque ? "quantity = torque" : "quantity = voltage", [&] {
      v.When(s.kind == InputSignal::Kind::kStep, "type = step", [&] {
        v.Number({.key = "t_step",
                  .unit = "s",
                  .doc = "time of the step",
                  .bound = common::Bound::kNonNegative},
                 s.t_step);
        v.Number({.key = torque ? "tau1_before" : "V1_before",
                  .unit = unit,
                  .doc = "channel 1 (wheel 1, left) before the step"},
                 s.before1);
        v.Number({.key = torque ? "tau2_before" : "V2_before",
                  .unit = unit,
                  .doc = "channel 2 (wheel 2, right) before the step"},
                 s.before2);
      });
      v.When(s.kind != InputSignal::Kind::kSeries, "type = constant | step", [&] {
        v.Number({.key = torque ? "tau1" : "V1",
                  .unit = unit,
                  .doc = "channel 1 (wheel 1, left); from t_step on for a step"},
                 s.value1);
        v.Number({.key = torque ? "tau2" : "V2",
                  .unit = unit,
                  .doc = "channel 2 (wheel 2, right); from t_step on for a step"},
                 s.value2);
      });
    });
  }
  v.When(s.kind == InputSignal::Kind::kSeries, "type = series", [&] {
    v.Choice({.key = "interpolation",
              .doc = "between series samples: linear, or hold each "
                     "sample until the next",
              .choices = fields::kInterpolations,
              .choice_what = "interpolation"},
             s.hold);
  });
}

template <class V>
void VisitSections(RunSpec& spec, V& v) {
  v.Section("robot", [&](auto& sv) { VisitFields(spec.plant.robot, sv); });
  v.Section("motor", [&](auto& sv) {
    if (spec.plant.motor) VisitFields(*spec.plant.motor, sv);
  });
  v.Section("model", [&](auto& sv) { VisitFields(spec.plant.variant, sv); });
  v.Section("initial", [&](auto& sv) { VisitFields(spec.initial, sv); });
  v.Section("simulation", [&](auto& sv) { VisitFields(spec.solver, sv); });
  v.Section("input", [&](auto& sv) { VisitFields(spec.input, sv); });
  v.Section("events", [&](auto& sv) { VisitFields(spec.events, sv); });
  v.Section("checks", [&](auto& sv) { VisitFields(spec.checks, sv); });
  if (!spec.loop) return;
  ClosedLoopSpec& l = *spec.loop;
  v.Section("controller", [&](auto& sv) { VisitFields(l.controller, sv); });
  v.Section("sensors", [&](auto& sv) { VisitFields(l.sensors, sv); });
  v.Section("estimator", [&](auto& sv) { VisitFields(l.estimator, sv); });
  v.Section("disturbance", [&](auto& sv) { VisitFields(l.disturbance, spec.plant.robot, sv); });
  v.Section("reference", [&](auto& sv) { VisitFields(l.reference, sv); });
}

}  // namespace twip::sim
