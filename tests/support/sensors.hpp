// The sensor set-ups that the tests of the sensors and of the estimators share.
#pragma once

#include "twip/estimation/sensors.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::test {

/// No acceleration: a state held still or moving steadily.
inline constexpr AccelerationsT<double> kNoAccel{0, 0, 0};

/// An IMU 0.1 m above the axle without noise, bias or drift.
estimation::ImuParams NoiseFree();

/// An IMU with white noise (gyro 0.01 rad/s, accelerometer 0.05 m/s^2), a gyro bias of
/// 0.01 rad/s on every axis and a bias drift of 0.001 rad/s/sqrt(s).
estimation::ImuParams Noisy();

}  // namespace twip::test
