#include "twip/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "twip/control/linear_feedback.hpp"
#include "twip/control/pid.hpp"
#include "twip/control/smc.hpp"
#include "twip/linear/state_space.hpp"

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
  if (spec.kind == ControllerKind::kSlidingMode || spec.kind == ControllerKind::kCascadePid) {
    // The loop must at least sample the upright robot's falling mode: its unstable pole
    // (sqrt of the gravity stiffness over the inertia, 8.8 1/s for Table 5) below Nyquist.
    const DesignModel d = UprightDesignModel(p, std::nullopt);
    double fastest = 0;
    for (const auto& s : linear::Eigenvalues(d.A)) fastest = std::max(fastest, s.real());
    if (spec.rate < fastest / std::numbers::pi)
      throw std::invalid_argument("rate " + std::to_string(spec.rate) +
                                  " Hz is below the loop's bandwidth: the upright robot's unstable pole " +
                                  std::to_string(fastest) + " 1/s needs rate >= " +
                                  std::to_string(fastest / std::numbers::pi) + " Hz (Nyquist)");
  }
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
