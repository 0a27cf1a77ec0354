// The one sampling rule of the controllers. Internal.
#pragma once

#include <numbers>
#include <string>
#include <string_view>

#include "twip/common/errors.hpp"

namespace twip::control::detail {

/// A loop sampled at `rate` [Hz] can follow modes up to its Nyquist rate: throws
/// SpecError("rate") unless rate >= fastest / pi, `fastest` [1/s] the magnitude of the fastest
/// pole that it must follow. `bandwidth` names whose bandwidth that is ("the loop's"), `pole`
/// the pole ("the upright robot's unstable pole"), `unit` its unit in the message.
inline void CheckSampleRate(double rate, double fastest, std::string_view bandwidth,
                            std::string_view pole, std::string_view unit) {
  const double needed = fastest / std::numbers::pi;
  if (rate < needed)
    throw SpecError("rate", "rate " + std::to_string(rate) + " Hz is below " +
                                std::string(bandwidth) + " bandwidth: " + std::string(pole) + " " +
                                std::to_string(fastest) + " " + std::string(unit) +
                                " needs rate >= " + std::to_string(needed) + " Hz (Nyquist)");
}

}  // namespace twip::control::detail
