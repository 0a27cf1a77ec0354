#include "twip/control/estimation.hpp"

#include <stdexcept>

namespace twip::control {

struct Estimation::Impl {};

Estimation::Estimation(const SensorSpec& sensors, const EstimatorSpec& estimator, const Params&,
                       const State&)
    : sensors_(sensors), estimator_(estimator) {
  if (estimator.kind != EstimatorKind::kTrueState)
    throw std::invalid_argument("estimator: only true_state is available yet");
}
Estimation::~Estimation() { delete impl_; }

double Estimation::ImuPeriod() const { return std::numeric_limits<double>::infinity(); }
double Estimation::EncoderPeriod() const { return std::numeric_limits<double>::infinity(); }
void Estimation::SampleImu(double, const Params&, const State&, const AccelerationsT<double>&) {}
void Estimation::SampleEncoders(double, const State&) {}
State Estimation::Estimate(const State& x_true) const { return x_true; }

}  // namespace twip::control
