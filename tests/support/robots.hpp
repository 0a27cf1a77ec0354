// The robots the tests are built on: the presets (Table 5 of Ghaffari 2015 by that name), Table 1
// of appendix A in its own symbols, and a state made of the few coordinates that matter.
#pragma once

#include "twip/drive/dc_motor.hpp"
#include "twip/model/dynamics.hpp"

namespace twip::test {

/// Ghaffari et al. (2015), Table 5: the preset "ghaffari2015" (r_w = 0.3 m, l = 0.2 m).
const Params& Table5();

/// The appendix-A robot and its motors (presets "appendix-a").
const Params& RobotA();
const drive::MotorParams& MotorA();

/// Yamamoto's NXTway-GS robot and its motors (presets "nxtway-gs").
const Params& RobotNxt();
const drive::MotorParams& MotorNxt();

/// A state from the pitch [rad], speed [m/s], heading and pitch rates [rad/s] and heading [rad];
/// the rest (x, y, wheel angles) zero.
State MakeState(double gamma, double u, double theta_dot, double gamma_dot, double theta = 0.3);

/// Appendix A, Table 1, in the appendix's own symbols (SI): the independent source of the closed
/// forms that check the appendix-a presets (which are built from the same numbers, mapped to
/// twip's Params and MotorParams).
namespace tab1 {
constexpr double m = 0.2, M = 2.0, r = 0.125, ell = 0.1177868819, W = 0.3061744919;
constexpr double J_w = 0.0015625, J_psi = 0.1708021397, J_phi = 0.04150646975;
constexpr double J_m = 1.08516786e-06, n1 = 30, K_t = 0.0569872414, K_e = 0.0569872414;
constexpr double R = 0.8013959581, L = 0.001690708828, g = 9.81;
constexpr double Jr = n1 * n1 * J_m;                            // n1^2 J_m
constexpr double a11 = (2 * m + M) * r * r + 2 * J_w + 2 * Jr;  // (A33) theta''
constexpr double a12 = M * r * ell - 2 * Jr;                    // (A33)/(A34) coupling
constexpr double a22 = M * ell * ell + J_psi + 2 * Jr;          // (A34) psi''
constexpr double Mgl = M * g * ell;
constexpr double J_yaw = 0.5 * m * W * W + J_phi + W * W / (2 * r * r) * (J_w + Jr);  // (A35)
}  // namespace tab1

}  // namespace twip::test
