// Helpers shared by the tests of the model and of the sensors: the Table 5 parameters and a
// state built from the pitch, speed and rates (x = y = 0, heading theta).
#pragma once

#include "twip/model/dynamics.hpp"

namespace twip {

inline const Params& Table5() { return FindPreset("ghaffari2015")->params; }  // r_w = 0.3, l = 0.2

inline State MakeState(double gamma, double u, double theta_dot, double gamma_dot,
                       double theta = 0.3) {
  State x;
  x.theta() = theta;
  x.gamma() = gamma;
  x.u() = u;
  x.theta_dot() = theta_dot;
  x.gamma_dot() = gamma_dot;
  return x;
}

}  // namespace twip
