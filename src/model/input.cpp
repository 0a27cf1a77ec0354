#include "twip/model/input.hpp"

namespace twip {

std::string_view InputQuantityName(InputQuantity q) {
  return q == InputQuantity::kTorque ? "torque" : "voltage";
}

std::optional<InputQuantity> ParseInputQuantity(std::string_view name) {
  if (name == "torque") return InputQuantity::kTorque;
  if (name == "voltage") return InputQuantity::kVoltage;
  return std::nullopt;
}

InputChannelNames InputChannels(InputQuantity q) {
  return q == InputQuantity::kTorque ? InputChannelNames{"tau1", "tau2", "N*m"}
                                     : InputChannelNames{"V1", "V2", "V"};
}

}  // namespace twip
