#include "support/sensors.hpp"

namespace twip::test {

estimation::ImuParams NoiseFree() {
  estimation::ImuParams p;
  p.height = 0.1;
  return p;
}

estimation::ImuParams Noisy() {
  estimation::ImuParams ip;
  ip.gyro_noise = 0.01;
  ip.gyro_bias = Eigen::Vector3d::Constant(0.01);
  ip.gyro_bias_drift = 0.001;
  ip.accel_noise = 0.05;
  return ip;
}

}  // namespace twip::test
