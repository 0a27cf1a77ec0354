#include "twip/sim/tick_stepper.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "lane_segment.hpp"
#include "loop_run.hpp"
#include "twip/numerics/fpu.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::sim {
namespace detail {
namespace {

// Records the tick's view and returns a placeholder command, which the stepper replaces by the
// caller's (LoopRun::SetTickCommand) before the plant moves.
class TickController : public control::Controller {
 public:
  InputValues Compute(double, const State& x_hat, const control::ReferenceValues& ref) override {
    estimate = x_hat;
    references = ref;
    return {};
  }
  State estimate;
  control::ReferenceValues references;
};

}  // namespace
}  // namespace detail

struct TickStepper::Impl {
  explicit Impl(const RunSpec& s) : spec(s) {}
  virtual ~Impl() = default;
  virtual bool Step(const InputValues& command) = 0;
  virtual bool Done() const = 0;
  virtual double t() const = 0;
  virtual State TrueState() const = 0;
  virtual bool Terminated() const = 0;
  virtual SimulationResult Finish() = 0;
  RunSpec spec;
  detail::TickController controller;
  std::optional<detail::LanePlant> lanes;  // the lane kernels' plant, if the run can use them
};

namespace {

template <int N>
struct StepperImpl final : TickStepper::Impl {
  explicit StepperImpl(const RunSpec& s)
      : Impl(s),
        run(spec, Motor(), controller, nullptr),
        safe_pitch(detail::SafePitch(spec.events, spec.plant.robot, run.Events())) {
    if (CanRunInLanes(spec)) lanes = detail::LanePlantOf(spec);
  }
  const drive::MotorParams* Motor() const {
    return spec.loop->controller.output == InputQuantity::kVoltage ? &*spec.plant.motor : nullptr;
  }
  bool Step(const InputValues& command) override {
    if (run.Done()) return false;
    run.SetTickCommand(command);
    const double tick = run.LastTick();
    while (!run.Done() && run.LastTick() == tick) detail::IntegrateSegment(run);
    return !run.Done();
  }
  bool Done() const override { return run.Done(); }
  double t() const override { return run.t(); }
  State TrueState() const override { return run.z().template head<kStateSize>(); }
  bool Terminated() const override {
    return run.Done() &&
           !(run.t() >= spec.solver.duration || detail::SameInstant(run.t(), spec.solver.duration));
  }
  SimulationResult Finish() override { return run.Finish(); }
  detail::LoopRun<N> run;
  double safe_pitch;  // |pitch| below which no terminal event can fire (the lanes' check)
};

// One tick of runs in lanes: each run's command, then the segments up to its next tick, all of
// them in lockstep (the same time line and time).
template <class P8>
void StepInLanes(std::span<StepperImpl<P8::kN>* const> impls,
                 std::span<const InputValues> commands) {
  using Run = detail::LoopRun<P8::kN>;
  const numerics::ScopedFlushDenormals flush_denormals;  // as SolveOde
  std::vector<Run*> runs;
  std::vector<double> safe, tick;
  for (std::size_t i = 0; i < impls.size(); ++i) {
    impls[i]->run.SetTickCommand(commands[i]);
    runs.push_back(&impls[i]->run);
    safe.push_back(impls[i]->safe_pitch);
    tick.push_back(impls[i]->run.LastTick());
  }
  detail::LaneWorkspace<P8> workspace;
  detail::LaneSegments<P8>(runs, safe, workspace,
                           [&](int i) { return runs[i]->LastTick() == tick[i]; });
}

template <class P8>
void StepGroup(std::span<TickStepper::Impl* const> group, std::span<const InputValues> commands) {
  std::vector<StepperImpl<P8::kN>*> impls;
  for (TickStepper::Impl* g : group) impls.push_back(static_cast<StepperImpl<P8::kN>*>(g));
  StepInLanes<P8>(impls, commands);
}

}  // namespace

TickStepper::TickStepper(const RunSpec& spec) {
  if (!spec.loop) throw SpecError("controller", "the run has no closed loop");
  ThrowIfErrors(Validate(spec));
  const control::ControllerSpec& cs = spec.loop->controller;
  if (cs.output == InputQuantity::kVoltage && spec.plant.motor->L > 0)
    impl_ = std::make_unique<StepperImpl<drive::kDrivenStateSize>>(spec);
  else
    impl_ = std::make_unique<StepperImpl<kStateSize>>(spec);
}
TickStepper::~TickStepper() = default;
TickStepper::TickStepper(TickStepper&&) noexcept = default;
TickStepper& TickStepper::operator=(TickStepper&&) noexcept = default;

bool TickStepper::Step(const InputValues& command) { return impl_->Step(command); }
bool TickStepper::Done() const { return impl_->Done(); }
double TickStepper::t() const { return impl_->t(); }
const State& TickStepper::Estimate() const { return impl_->controller.estimate; }
const control::ReferenceValues& TickStepper::References() const {
  return impl_->controller.references;
}
State TickStepper::TrueState() const { return impl_->TrueState(); }
bool TickStepper::Terminated() const { return impl_->Terminated(); }
SimulationResult TickStepper::Finish() { return impl_->Finish(); }

void StepTogether(std::span<TickStepper* const> steppers, std::span<const InputValues> commands) {
  if (steppers.size() != commands.size())
    throw std::invalid_argument("StepTogether: one command per stepper");
  // By time, so that runs at the same tick are next to each other (usually all are: then the
  // order is kept as it is, without a sort).
  std::vector<double> t(steppers.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = steppers[i]->t();
  std::vector<std::size_t> order(steppers.size());
  std::iota(order.begin(), order.end(), 0);
  if (!std::is_sorted(t.begin(), t.end()))
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return t[a] < t[b]; });
  std::vector<TickStepper::Impl*> group;
  std::vector<InputValues> group_commands;
  std::size_t k = 0;
  while (k < order.size()) {
    TickStepper::Impl* lead = steppers[order[k]]->impl_.get();
    group = {lead};
    group_commands = {commands[order[k]]};
    std::size_t next = k + 1;
    if (lead->lanes && !lead->Done()) {
      for (; next < order.size() && group.size() < static_cast<std::size_t>(kLaneCount); ++next) {
        TickStepper::Impl* c = steppers[order[next]]->impl_.get();
        if (c->Done() || t[order[next]] != t[order[k]] || !SameTimeLine(lead->spec, c->spec)) break;
        group.push_back(c);
        group_commands.push_back(commands[order[next]]);
      }
    }
    k = next;
    if (group.size() < 2) {
      lead->Step(group_commands[0]);
      continue;
    }
    switch (*lead->lanes) {
      case detail::LanePlant::kTorque:
        StepGroup<TorquePlantLanes>(group, group_commands);
        break;
      case detail::LanePlant::kVoltage:
        StepGroup<DrivenPlantLanes<kStateSize>>(group, group_commands);
        break;
      case detail::LanePlant::kVoltageWithCurrents:
        StepGroup<DrivenPlantLanes<drive::kDrivenStateSize>>(group, group_commands);
        break;
    }
  }
}

}  // namespace twip::sim
