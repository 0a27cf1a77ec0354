"""The equations of motion on arrays of states.

x is one state (9,) or N states (N, 9) in the order x, y, theta, gamma, phi1, phi2, u,
theta_dot, gamma_dot [m, m, rad, rad, rad, rad, m/s, rad/s, rad/s]; u the wheel torques (2,) or
(N, 2) [N m] (a (2,) input applies to every row; None: zero). N states are computed by the SIMD
lane kernels, bit for bit what the scalar function gives for each row (a (9,) state). The GIL is
released while they run.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import _twip

_FORCE_NAMES = ("N1", "N2", "Fx1", "Fx2", "Fy1", "Fy2", "mu1", "mu2")


def time_derivatives(robot: "_twip.Params", x, u=None, variant: str = "modified") -> np.ndarray:
    """x' = f(x, tau): the kinematics and the accelerations, same shape as x."""
    return _twip._time_derivatives(robot, variant, x, u)


def accelerations(robot: "_twip.Params", x, u=None, variant: str = "modified") -> np.ndarray:
    """(u', theta'', gamma'') [m/s^2, rad/s^2, rad/s^2]: (3,) or (N, 3)."""
    if np.ndim(x) == 1:
        return _twip._accelerations(robot, variant, x, u)
    return _twip._time_derivatives(robot, variant, x, u)[:, 6:9].copy()


def energies(robot: "_twip.Params", x) -> dict[str, np.ndarray]:
    """Mechanical energy [J] as the paper defines it: {"kinetic", "potential", "total"}, each a
    number for one state or an (N,) array."""
    e = _twip._energies(robot, x)
    return {"kinetic": e[..., 0], "potential": e[..., 1], "total": e[..., 2]}


def contact_forces(robot: "_twip.Params", x, u=None, variant: str = "modified") -> dict[str, np.ndarray]:
    """Floor reactions on each wheel in frame 1 [N]: normal N1, N2, traction Fx1, Fx2, lateral
    Fy1, Fy2, and the friction coefficients mu1, mu2 rolling without slip needs."""
    f = _twip._contact_forces(robot, variant, x, u)
    return {name: f[..., k] for k, name in enumerate(_FORCE_NAMES)}


def rk4(robot: "_twip.Params", x, u=None, h: float = 1e-3, steps: int = 1,
        variant: str = "modified") -> np.ndarray:
    """`steps` classic RK4 steps of size h [s] under held torques u: the new states (a copy)."""
    return _twip._rk4(robot, variant, x, u, float(h), int(steps))
