// The closed loop as a scenario describes it: controller, sensors, estimator, disturbances and
// references (the [controller], [sensors], [estimator], [disturbance] and [reference] tables).
// Plain values; sim/closed_loop.hpp runs them.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "twip/control/controller.hpp"
#include "twip/control/reference.hpp"
#include "twip/estimation/estimation.hpp"

namespace twip::control {

/// A force on the chassis over [t, t + duration), frame 1 (it turns with the robot) [N].
struct PushSpec {
  double t = 1;            ///< [s]
  double duration = 0.1;   ///< [s]
  double force_x = 0;      ///< forward [N]
  double force_y = 0;      ///< to the left [N]
  double height = 0.25;    ///< point of the chassis axis above the axle [m]
};

/// A point mass put on the chassis axis at time t (the chassis' mass, centre of mass and inertia
/// change; the state is continuous). The controller keeps its nominal design.
struct PayloadSpec {
  double t = 1;        ///< [s]
  double mass = 0;     ///< [kg] (negative: removed)
  double height = 0.3; ///< on the chassis axis above the axle [m]
};

/// The scenario's [disturbance] table.
struct DisturbanceSpec {
  std::optional<PushSpec> push;
  std::optional<PayloadSpec> payload;
  double slope = 0;            ///< floor inclination [rad], |slope| < pi/2
  double slope_direction = 0;  ///< azimuth of the uphill direction from X0 [rad]
};

/// Everything of a closed-loop scenario beyond the open-loop plant.
struct ClosedLoopSpec {
  ControllerSpec controller;
  estimation::SensorSpec sensors;
  estimation::EstimatorSpec estimator;
  DisturbanceSpec disturbance;
  ReferenceSpec reference;
};

}  // namespace twip::control
