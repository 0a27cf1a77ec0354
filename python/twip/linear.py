"""Linear analysis and state-feedback design: linearize the robot at a steady motion, then poles,
zeros, transfer functions, Bode and step data (methods of twip.StateSpace), and LQR, discrete
LQR and pole placement."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _twip
from .scenario import Scenario

StateSpace = _twip.StateSpace


def _robot_and_motor(robot, motor, input):
    """(Params, MotorParams or None) as `twip linearize --preset` / a scenario chooses them."""
    scenario = robot if isinstance(robot, Scenario) else None
    if robot is None:
        robot = "ghaffari2015"
    if isinstance(robot, str):
        name = robot
        robot = _twip.preset(name)
        if motor is None and input != "torque":
            motor = _twip.motor_presets().get(name)
    elif scenario is not None:
        robot = scenario.robot
        if motor is None:
            motor = scenario.motor
    elif not isinstance(robot, _twip.Params):
        raise TypeError("robot: expected a preset name, twip.Params or a twip.Scenario, got "
                        f"{type(robot).__name__}")
    if isinstance(motor, str):
        motors = _twip.motor_presets()
        if motor not in motors:
            raise ValueError(f"unknown motor preset '{motor}' (known: {', '.join(motors)})")
        motor = motors[motor]
    if input is None:
        input = "voltage" if motor is not None else "torque"
    if input not in ("torque", "voltage"):
        raise ValueError(f"input: expected 'torque' or 'voltage', got {input!r}")
    if input == "voltage" and motor is None:
        raise ValueError("voltage inputs need a motor: this robot has no motor preset")
    return robot, (motor if input == "voltage" else None), scenario


def linearize(robot: Union[None, str, "_twip.Params", Scenario] = None,
              motor: Union[None, str, "_twip.MotorParams"] = None, *,
              input: Optional[str] = None, variant: Optional[str] = None,
              u: float = 0.0, theta_dot: float = 0.0,
              x0: Optional[Sequence[float]] = None,
              input0: Sequence[float] = (0.0, 0.0)) -> StateSpace:
    """The robot linearised exactly (automatic differentiation) about a steady motion, as
    ``twip linearize``.

    robot: a preset name (default "ghaffari2015"; its motor preset comes with it), a
    twip.Params, or a twip.Scenario (its robot, motors and variant). motor: a motor preset name or
    twip.MotorParams. input: "torque" (inputs tau1, tau2 [N m]) or "voltage" (V1, V2 [V]; the
    default when there is a motor). The operating point is the steady motion at forward speed u
    [m/s] and heading rate theta_dot [rad/s] (0, 0: upright at rest), found by Newton's method;
    or, with x0 (9 states, or 11 with the currents for motors with L > 0), that state with the
    inputs input0. States are x, y, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot (+ i1, i2);
    outputs every state, then wheel_angle = (phi1 + phi2)/2.

    The result's ``operating_point`` is {"x": state, "input": inputs} and ``variant`` the model.
    """
    p, m, sc = _robot_and_motor(robot, motor, input)
    if variant is None:
        variant = sc.variant if sc is not None else "modified"
    if x0 is None:
        sys, x, inp = _twip._linearize(p, m, variant, float(u), float(theta_dot))
    else:
        x = np.asarray(x0, dtype=float)
        inp = [float(v) for v in input0]
        sys = _twip._linearize_at(p, m, variant, x, inp)
    sys.operating_point = {"x": np.asarray(x), "input": np.asarray(inp)}
    sys.variant = variant
    return sys


def _matrices(sys_or_A, B):
    if isinstance(sys_or_A, StateSpace):
        if B is not None:
            raise TypeError("give either a StateSpace or A and B")
        return sys_or_A.A, sys_or_A.B
    if B is None:
        raise TypeError("B is missing (or give a twip.StateSpace)")
    return sys_or_A, B


def lqr(sys_or_A, B=None, Q=None, R=None, N=None) -> "_twip.LqrResult":
    """Continuous-time LQR: ``lqr(sys, Q, R)`` or ``lqr(A, B, Q, R[, N])`` minimising
    integral of x'Qx + 2x'Nu + u'Ru; returns K (u = -K x), the Riccati solution X, the
    closed-loop poles and the normalised residual."""
    if isinstance(sys_or_A, StateSpace):
        B, Q, R = None, B, Q
    A, B = _matrices(sys_or_A, B)
    if Q is None or R is None:
        raise TypeError("lqr needs the weights Q and R")
    return _twip._lqr(A, B, Q, R, N, False)


def dlqr(sys_or_Ad, Bd=None, Q=None, R=None, N=None, *, dt: Optional[float] = None) -> "_twip.LqrResult":
    """Discrete-time LQR on x[k+1] = Ad x[k] + Bd u[k]: ``dlqr(Ad, Bd, Q, R)``, or
    ``dlqr(sys, Q, R, dt=...)`` on the zero-order-hold discretisation of a continuous system.
    Weights are per sample."""
    if isinstance(sys_or_Ad, StateSpace):
        if dt is None:
            raise TypeError("dlqr(sys, Q, R, dt=...): the sample time dt [s] is needed")
        Q, R = Bd, Q
        Ad, Bd = discretize(sys_or_Ad, dt=dt)
    else:
        Ad = sys_or_Ad
    if Q is None or R is None:
        raise TypeError("dlqr needs the weights Q and R")
    return _twip._lqr(Ad, Bd, Q, R, N, True)


class PlaceResult:
    """A pole-placement design: the gain K (u = -K x) and the closed-loop poles it achieves,
    eig(A - B K), sorted by real then imaginary part."""

    def __init__(self, K: np.ndarray, closed_loop_poles: list):
        self.K = K
        self.closed_loop_poles = closed_loop_poles

    def __repr__(self) -> str:
        return f"<twip.PlaceResult K {self.K.shape}, poles {self.closed_loop_poles}>"


def place(sys_or_A, B=None, poles: Optional[Sequence[complex]] = None) -> PlaceResult:
    """The gain K with eig(A - B K) = poles (complex ones in conjugate pairs), continuous or
    discrete: ``place(sys, poles)`` or ``place(A, B, poles)``. Raises ValueError when (A, B) is
    not controllable or the poles cannot be placed to 1e-6 (relative)."""
    if isinstance(sys_or_A, StateSpace):
        B, poles = None, B
    A, B = _matrices(sys_or_A, B)
    if poles is None:
        raise TypeError("place needs the poles")
    K = _twip._place(A, B, [complex(p) for p in poles])
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    return PlaceResult(K, _twip.eigenvalues(A - B @ K))


def discretize(sys_or_A, B=None, *, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation: (Ad, Bd) with [[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] dt)."""
    A, B = _matrices(sys_or_A, B)
    return _twip._discretize(A, B, float(dt))
