#include "twip/control/controller.hpp"

#include <stdexcept>

#include "twip/control/linear_feedback.hpp"
#include "twip/control/pid.hpp"
#include "twip/control/smc.hpp"

namespace twip::control {

std::string_view ControllerKindName(ControllerKind k) {
  switch (k) {
    case ControllerKind::kSlidingMode: return "smc";
    case ControllerKind::kLqr: return "lqr";
    case ControllerKind::kDiscreteLqr: return "dlqr";
    case ControllerKind::kPolePlacement: return "place";
    case ControllerKind::kCascadePid: return "pid";
  }
  return "?";
}

std::optional<ControllerKind> ParseControllerKind(std::string_view name) {
  for (ControllerKind k : {ControllerKind::kSlidingMode, ControllerKind::kLqr, ControllerKind::kDiscreteLqr,
                           ControllerKind::kPolePlacement, ControllerKind::kCascadePid}) {
    if (ControllerKindName(k) == name) return k;
  }
  return std::nullopt;
}

std::string_view IntegralActionName(IntegralAction a) {
  switch (a) {
    case IntegralAction::kNone: return "none";
    case IntegralAction::kPosition: return "position";
    case IntegralAction::kSpeed: return "speed";
  }
  return "?";
}

std::optional<IntegralAction> ParseIntegralAction(std::string_view name) {
  for (IntegralAction a : {IntegralAction::kNone, IntegralAction::kPosition, IntegralAction::kSpeed}) {
    if (IntegralActionName(a) == name) return a;
  }
  return std::nullopt;
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Params& p,
                                           const std::optional<drive::MotorParams>& m) {
  if (!(spec.rate > 0) || !std::isfinite(spec.rate))
    throw std::invalid_argument("rate must be a finite number > 0 [Hz]");
  if (!(spec.delay >= 0) || !std::isfinite(spec.delay))
    throw std::invalid_argument("delay must be a finite number >= 0 [s]");
  if (!(spec.torque_limit > 0)) throw std::invalid_argument("torque_limit must be > 0 [N m]");
  if (spec.output == InputQuantity::kVoltage && !m)
    throw std::invalid_argument("output = \"voltage\" needs a [motor] table");
  switch (spec.kind) {
    case ControllerKind::kSlidingMode:
      return std::make_unique<SlidingModeController>(spec.smc, spec.rate, p, m);
    case ControllerKind::kCascadePid:
      return std::make_unique<CascadePidController>(spec.pid, spec.rate, p);
    case ControllerKind::kLqr:
    case ControllerKind::kDiscreteLqr:
    case ControllerKind::kPolePlacement:
      return std::make_unique<LinearFeedbackController>(spec, p, m);
  }
  throw std::invalid_argument("unknown controller kind");
}

}  // namespace twip::control
