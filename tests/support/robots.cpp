#include "support/robots.hpp"

#include <stdexcept>
#include <string>

namespace twip::test {
namespace {

const Params& Robot(const char* name) {
  const Preset* p = FindPreset(name);
  if (p == nullptr) throw std::logic_error(std::string("no robot preset ") + name);
  return p->params;
}

const drive::MotorParams& Motor(const char* name) {
  const drive::MotorPreset* p = drive::FindMotorPreset(name);
  if (p == nullptr) throw std::logic_error(std::string("no motor preset ") + name);
  return p->params;
}

}  // namespace

const Params& Table5() { return Robot("ghaffari2015"); }
const Params& RobotA() { return Robot("appendix-a"); }
const drive::MotorParams& MotorA() { return Motor("appendix-a"); }
const Params& RobotNxt() { return Robot("nxtway-gs"); }
const drive::MotorParams& MotorNxt() { return Motor("nxtway-gs"); }

State MakeState(double gamma, double u, double theta_dot, double gamma_dot, double theta) {
  State x;
  x.theta() = theta;
  x.gamma() = gamma;
  x.u() = u;
  x.theta_dot() = theta_dot;
  x.gamma_dot() = gamma_dot;
  return x;
}

}  // namespace twip::test
