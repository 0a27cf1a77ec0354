// What drives the wheels: two channels (wheel 1 / left, wheel 2 / right) of wheel torques or
// motor voltages. The vocabulary of open-loop inputs (sim::InputSignal) and controller commands.
#pragma once

#include <optional>
#include <string_view>

namespace twip {

/// What the two channels of an input or a command are.
enum class InputQuantity {
  kTorque,   ///< wheel torques tau1, tau2 [N*m] applied directly (twip::Input)
  kVoltage,  ///< motor terminal voltages V1, V2 [V] (twip::drive::VoltageInput), needs motors
};

/// The names of InputQuantity, in enum order.
inline constexpr std::string_view kInputQuantityNames[] = {"torque", "voltage"};
std::string_view InputQuantityName(InputQuantity q);                     ///< "torque" / "voltage"
std::optional<InputQuantity> ParseInputQuantity(std::string_view name);  ///< inverse

/// Names and unit of the two channels of a quantity: "tau1", "tau2", "N*m" or "V1", "V2", "V".
/// Channel 1 acts on wheel 1 (left), channel 2 on wheel 2 (right).
struct InputChannelNames {
  std::string_view ch1, ch2, unit;
};
InputChannelNames InputChannels(InputQuantity q);

/// The two channel values at one instant, in the unit of their quantity.
struct InputValues {
  double ch1 = 0;  ///< wheel 1 (left): tau1 [N*m] or V1 [V]
  double ch2 = 0;  ///< wheel 2 (right): tau2 [N*m] or V2 [V]
};

}  // namespace twip
