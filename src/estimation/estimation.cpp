#include "twip/estimation/estimation.hpp"

#include <memory>
#include <optional>
#include <stdexcept>

#include "twip/common/random.hpp"

namespace twip::estimation {

std::string_view EstimatorKindName(EstimatorKind k) {
  switch (k) {
    case EstimatorKind::kTrueState:
      return "true_state";
    case EstimatorKind::kComplementary:
      return "complementary";
    case EstimatorKind::kKalman:
      return "kalman";
  }
  return "?";
}

std::optional<EstimatorKind> ParseEstimatorKind(std::string_view name) {
  for (EstimatorKind k :
       {EstimatorKind::kTrueState, EstimatorKind::kComplementary, EstimatorKind::kKalman}) {
    if (EstimatorKindName(k) == name) return k;
  }
  return std::nullopt;
}

namespace {
// Independent-looking seeds of the noise sources from one user seed: the stream-th SplitMix64
// output of the sequence that starts at `seed`.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t state = seed + 0x9E3779B97F4A7C15ull * stream;
  return common::SplitMix64(state);
}
}  // namespace

struct Estimation::Impl {
  std::optional<Imu> imu;
  std::optional<Encoders> encoders;
  std::optional<StateEstimator> estimator;
  Estimator* custom = nullptr;
};

Estimation::Estimation(const SensorSpec& sensors, const EstimatorSpec& estimator, const Params& p,
                       const State& x0, Estimator* custom)
    : impl_(std::make_unique<Impl>()), sensors_(sensors), estimator_(estimator) {
  impl_->custom = custom;
  if (custom && !sensors.enabled)
    throw std::invalid_argument("a custom estimator needs sensors: enable [sensors]");
  if (estimator.kind != EstimatorKind::kTrueState && !sensors.enabled)
    throw std::invalid_argument("estimator type '" +
                                std::string(EstimatorKindName(estimator.kind)) +
                                "' needs sensors: add a [sensors] table");
  if (sensors.enabled) {
    impl_->imu.emplace(sensors.imu, DeriveSeed(sensors.seed, 0));
    impl_->encoders.emplace(sensors.encoders);
  }
  if (!custom && estimator.kind != EstimatorKind::kTrueState) {
    StateEstimatorParams sp = estimator.params;
    sp.pitch_filter = estimator.kind == EstimatorKind::kKalman ? PitchFilterKind::kKalman
                                                               : PitchFilterKind::kComplementary;
    PitchKalmanParams k = PitchKalmanParams::FromImu(sensors.imu, p.g);
    k.accel_noise = estimator.accel_pitch_std * p.g;
    k.initial_bias_std = estimator.initial_bias_std;
    k.accel_inflation = estimator.accel_inflation;
    sp.kalman = k;
    impl_->estimator.emplace(p, sensors.imu, sensors.encoders, sp);
    impl_->estimator->Reset(x0);  // the robot knows where it starts
  }
}

Estimation::~Estimation() = default;

double Estimation::ImuPeriod() const {
  return impl_->imu ? impl_->imu->period() : std::numeric_limits<double>::infinity();
}
double Estimation::EncoderPeriod() const {
  return impl_->encoders ? impl_->encoders->period() : std::numeric_limits<double>::infinity();
}

void Estimation::SampleImu(double t, const Params& p, const State& x,
                           const AccelerationsT<double>& a) {
  if (!impl_->imu) return;
  const ImuReading r = impl_->imu->Sample(t, p, x, a);
  last_.gyro_y = r.gyro.y();
  last_.accel_pitch = AccelerometerPitch(r.accel);
  if (impl_->custom)
    impl_->custom->OnImu(r);
  else if (impl_->estimator)
    impl_->estimator->OnImu(r);
}

void Estimation::SampleEncoders(double t, const State& x) {
  if (!impl_->encoders) return;
  const EncoderReading r = impl_->encoders->Sample(t, x);
  last_.encoder1 = r.angle1;
  last_.encoder2 = r.angle2;
  if (impl_->custom)
    impl_->custom->OnEncoders(r);
  else if (impl_->estimator)
    impl_->estimator->OnEncoders(r);
}

State Estimation::Estimate(const State& x_true) const {
  if (impl_->custom) return impl_->custom->Estimate();
  return impl_->estimator ? impl_->estimator->Estimate() : x_true;
}

bool Estimation::Estimates() const { return impl_->custom || impl_->estimator; }

}  // namespace twip::estimation
