#include "twip/sim/spec.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "twip/common/field_visitors.hpp"
#include "twip/common/text.hpp"

namespace twip::sim {
namespace {

using common::FormatShortest;

std::string MotorPresetList() {
  std::string names;
  for (const drive::MotorPreset& m : drive::MotorPresets())
    names += std::string(names.empty() ? "" : ", ") + std::string(m.name);
  return names;
}

void CheckSolver(const SolverSpec& s, std::vector<FieldError>& e) {
  if (!(s.duration > 0) || !(s.output_step > 0)) return;  // the bounds have said so
  if (s.output_step > s.duration) {
    e.push_back({"simulation.output_step", "must be <= duration (" + FormatShortest(s.duration) +
                                               " s), got " + FormatShortest(s.output_step)});
  } else if (s.duration / s.output_step > fields::kMaxSamples) {
    e.push_back({"simulation.output_step",
                 "gives " + FormatShortest(std::floor(s.duration / s.output_step)) +
                     " output samples; at most 1e8 are supported"});
  }
  const double step = s.Step();
  if (!std::isfinite(step)) return;
  if (s.method == numerics::Method::kRk4) {
    if (!(step > 0)) {
      e.push_back({"simulation.step", "must be > 0 for rk4 (got " + FormatShortest(step) + ")"});
    } else if (step > s.output_step) {
      e.push_back({"simulation.step", "must be <= output_step (" + FormatShortest(s.output_step) +
                                          " s) for the fixed-step rk4 integrator, got " +
                                          FormatShortest(step)});
    }
  } else if (step < 0) {
    e.push_back({"simulation.step", "must be >= 0 for dopri5 (0 = automatic initial step), got " +
                                        FormatShortest(step)});
  }
}

// Steps of `period` [s] over `duration` [s] at most fields::kMaxSteps; else an error on `field`
// saying how many the run would need.
void CheckCount(double duration, double period, const char* what, const char* field,
                std::vector<FieldError>& e) {
  if (!(duration > 0) || !(period >= 0)) return;  // the bounds have said so
  const double n = duration / period;             // inf for an infinite rate
  if (n > fields::kMaxSteps)
    e.push_back({field, "gives " + common::FormatSignificant(n, 3) + " " + what + " over the " +
                            FormatShortest(duration) + " s duration; at most 1e8 are supported"});
}

// The work of a run, before it starts: integrator steps, controller ticks and sensor samples.
void CheckWork(const RunSpec& spec, std::vector<FieldError>& e) {
  const SolverSpec& s = spec.solver;
  if (s.method == numerics::Method::kRk4)
    CheckCount(s.duration, s.Step(), "RK4 steps", "simulation.step", e);
  else
    CheckCount(s.duration, s.MaxStep(), "DOPRI5 steps or more", "simulation.max_step", e);
  if (!spec.loop) return;
  const ClosedLoopSpec& l = *spec.loop;
  CheckCount(s.duration, 1 / l.controller.rate, "controller ticks", "controller.rate", e);
  if (l.sensors.enabled) {
    CheckCount(s.duration, 1 / l.sensors.imu.rate, "IMU samples", "sensors.imu_rate", e);
    CheckCount(s.duration, 1 / l.sensors.encoders.rate, "encoder samples", "sensors.encoder_rate",
               e);
  }
}

void CheckInput(const RunSpec& spec, std::vector<FieldError>& e) {
  const InputSignal& in = spec.input.signal;
  if (spec.input.quantity == InputQuantity::kVoltage && !spec.plant.motor) {
    e.push_back({"input.quantity",
                 "input quantity 'voltage' needs a [motor] table (preset = one "
                 "of: " +
                     MotorPresetList() + ")"});
  }
  if (in.kind != InputSignal::Kind::kSeries) return;
  bool ok = !in.times.empty() && in.series1.size() == in.times.size() &&
            in.series2.size() == in.times.size();
  for (std::size_t i = 0; ok && i < in.times.size(); ++i) {
    ok = std::isfinite(in.times[i]) && std::isfinite(in.series1[i]) &&
         std::isfinite(in.series2[i]) && (i == 0 || in.times[i] > in.times[i - 1]);
  }
  if (!ok) {
    e.push_back({"input.file",
                 "a series needs finite samples at strictly increasing times, as "
                 "many values per channel as times"});
  }
}

void CheckLoop(const RunSpec& spec, std::vector<FieldError>& e) {
  const ClosedLoopSpec& l = *spec.loop;
  const control::ControllerSpec& c = l.controller;
  if (c.output == InputQuantity::kVoltage && !spec.plant.motor) {
    e.push_back({"controller.output", "output 'voltage' needs a [motor] table (preset = one of: " +
                                          MotorPresetList() + ")"});
  }
  if (c.output == InputQuantity::kVoltage && std::isfinite(c.torque_limit)) {
    e.push_back({"controller.torque_limit",
                 "applies to output 'torque'; a voltage command is limited by [motor] V_max"});
  }
  AppendPrefixed(e, control::Validate(c), "controller.");
  AppendPrefixed(e, common::ValidateFields(l.sensors), "sensors.");
  AppendPrefixed(e, common::ValidateFields(l.estimator), "estimator.");
  if (l.estimator.kind != estimation::EstimatorKind::kTrueState && !l.sensors.enabled) {
    e.push_back({"estimator.type",
                 "estimator '" + std::string(estimation::EstimatorKindName(l.estimator.kind)) +
                     "' needs sensors: add a [sensors] table (or enabled = true)"});
  }
  DisturbanceSpec d = l.disturbance;
  common::FieldValidator dv("disturbance.");
  VisitFields(d, spec.plant.robot, dv);
  for (FieldError& x : dv.errors()) e.push_back(std::move(x));
  if (d.payload && std::isfinite(d.payload->mass)) {
    try {
      (void)WithPayload(spec.plant.robot, d.payload->mass,
                        d.payload->height.value_or(spec.plant.robot.h));
    } catch (const std::invalid_argument& x) {
      e.push_back({"disturbance.payload_mass", x.what()});
    }
  }
  AppendPrefixed(e, common::ValidateFields(l.reference), "reference.");
}

}  // namespace

InputQuantity DrivingQuantity(const RunSpec& spec) {
  return spec.loop ? spec.loop->controller.output : spec.input.quantity;
}

std::vector<FieldError> Validate(const RunSpec& spec) {
  std::vector<FieldError> e;
  AppendPrefixed(e, Validate(spec.plant.robot), "robot.");
  if (spec.plant.motor) AppendPrefixed(e, drive::Validate(*spec.plant.motor), "motor.");
  AppendPrefixed(e, common::ValidateFields(spec.initial), "initial.");
  AppendPrefixed(e, common::ValidateFields(spec.solver), "simulation.");
  CheckSolver(spec.solver, e);
  if (!spec.loop) {
    AppendPrefixed(e, common::ValidateFields(spec.input), "input.");
    CheckInput(spec, e);
  }
  AppendPrefixed(e, common::ValidateFields(spec.events), "events.");
  AppendPrefixed(e, common::ValidateFields(spec.checks), "checks.");
  if (spec.loop) CheckLoop(spec, e);
  CheckWork(spec, e);
  return e;
}

}  // namespace twip::sim
