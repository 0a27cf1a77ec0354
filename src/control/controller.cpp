#include "twip/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sample_rate.hpp"
#include "twip/common/field_visitors.hpp"
#include "twip/control/linear_feedback.hpp"
#include "twip/control/pid.hpp"
#include "twip/control/smc.hpp"
#include "twip/linear/state_space.hpp"

namespace twip::control {

std::string_view ControllerKindName(ControllerKind k) {
  switch (k) {
    case ControllerKind::kSlidingMode:
      return "smc";
    case ControllerKind::kLqr:
      return "lqr";
    case ControllerKind::kDiscreteLqr:
      return "dlqr";
    case ControllerKind::kPolePlacement:
      return "place";
    case ControllerKind::kCascadePid:
      return "pid";
  }
  return "?";
}

std::optional<ControllerKind> ParseControllerKind(std::string_view name) {
  for (ControllerKind k :
       {ControllerKind::kSlidingMode, ControllerKind::kLqr, ControllerKind::kDiscreteLqr,
        ControllerKind::kPolePlacement, ControllerKind::kCascadePid}) {
    if (ControllerKindName(k) == name) return k;
  }
  return std::nullopt;
}

std::string_view IntegralActionName(IntegralAction a) {
  switch (a) {
    case IntegralAction::kNone:
      return "none";
    case IntegralAction::kPosition:
      return "position";
    case IntegralAction::kSpeed:
      return "speed";
  }
  return "?";
}

std::optional<IntegralAction> ParseIntegralAction(std::string_view name) {
  for (IntegralAction a :
       {IntegralAction::kNone, IntegralAction::kPosition, IntegralAction::kSpeed}) {
    if (IntegralActionName(a) == name) return a;
  }
  return std::nullopt;
}

std::vector<double> DefaultQ(IntegralAction integral) {
  std::vector<double> q = {1, 1, 10, 1, 0.1, 0.1};
  if (integral != IntegralAction::kNone) q.push_back(1.0);
  return q;
}

std::vector<double> EffectiveQ(const LinearFeedbackSpec& spec) {
  return spec.q.empty() ? DefaultQ(spec.integral) : spec.q;
}

namespace {

// "q[2] must be a finite number >= 0 (got -1.000000)" for the first bad entry of a diagonal
// weight, or its count.
void CheckWeights(const std::vector<double>& w, const char* name, std::size_t n,
                  std::vector<FieldError>& e) {
  if (w.size() != n) {
    e.push_back({name, std::string(name) + " must have " + std::to_string(n) + " entries (got " +
                           std::to_string(w.size()) + ")"});
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(w[i]) || w[i] < 0) {
      e.push_back({name, std::string(name) + "[" + std::to_string(i) +
                             "] must be a finite number >= 0 (got " + std::to_string(w[i]) + ")"});
      return;
    }
  }
}

}  // namespace

std::vector<FieldError> ValidateSlidingModeRules(const SlidingModeSpec& g) {
  if (g.c2 == 0) return {{"c2", "c2 must be > 0: the pitch surface needs it"}};
  return {};
}

std::vector<FieldError> ValidateCascadePidRules(const CascadePidSpec& g) {
  if (g.balance_kp <= 0 || g.balance_kd <= 0)
    return {{"balance_kp", "balance_kp and balance_kd must be > 0 to balance"}};
  return {};
}

std::vector<FieldError> ValidateLinearFeedbackRules(ControllerKind kind,
                                                    const LinearFeedbackSpec& l) {
  std::vector<FieldError> e;
  const std::size_t n = l.integral == IntegralAction::kNone ? 6 : 7;
  if (kind == ControllerKind::kPolePlacement) {
    if (l.poles.size() != n)
      e.push_back({"poles", "poles must have " + std::to_string(n) + " entries (got " +
                                std::to_string(l.poles.size()) + ")"});
    return e;
  }
  CheckWeights(EffectiveQ(l), "q", n, e);
  CheckWeights(l.r, "r", 2, e);
  if (e.empty() && (l.r[0] <= 0 || l.r[1] <= 0))
    e.push_back({"r", "r must be positive definite (every entry > 0)"});
  return e;
}

std::vector<FieldError> Validate(const ControllerSpec& spec) {
  std::vector<FieldError> e = common::ValidateFields(spec);
  if (!e.empty()) return e;  // the rules below read the fields
  std::vector<FieldError> rules;
  switch (spec.kind) {
    case ControllerKind::kSlidingMode:
      rules = ValidateSlidingModeRules(spec.smc);
      break;
    case ControllerKind::kCascadePid:
      rules = ValidateCascadePidRules(spec.pid);
      break;
    default:
      rules = ValidateLinearFeedbackRules(spec.kind, spec.linear);
      break;
  }
  return rules;
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Params& p,
                                           const std::optional<drive::MotorParams>& m) {
  ThrowIfErrors(Validate(spec));
  if (spec.output == InputQuantity::kVoltage && !m)
    throw SpecError("output", "output = \"voltage\" needs motors");
  if (spec.kind == ControllerKind::kSlidingMode || spec.kind == ControllerKind::kCascadePid) {
    // The loop must at least sample the upright robot's falling mode: its unstable pole
    // (sqrt of the gravity stiffness over the inertia, 8.8 1/s for Table 5) below Nyquist.
    const DesignModel d = UprightDesignModel(p, std::nullopt);
    double fastest = 0;
    for (const auto& s : linear::Eigenvalues(d.A)) fastest = std::max(fastest, s.real());
    detail::CheckSampleRate(spec.rate, fastest, "the loop's", "the upright robot's unstable pole",
                            "1/s");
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
