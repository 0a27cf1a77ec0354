"""The robot's equations of motion and a vector balancing environment in plain numpy.

A reference for twip's C++ kernels and the "same environment written in numpy" baseline of
bench_python.py. The equations translate CalcTimeDerivatives
(src/model/include/twip/model/dynamics.hpp) term by term, in the same order of operations, so
that they agree with twip.time_derivatives to rounding: only sin/cos differ, in the last bit.

The public functions take states (N, 9): x, y, theta, gamma, phi1, phi2, u, theta_dot,
gamma_dot [SI] and wheel torques (N, 2) [N m]. Inside, states are state-major (9, N) so that
every numpy operation runs on contiguous rows, which is what a fair numpy baseline does: on
(N, 9) columns the same code is about 1.7x slower.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

X, Y, THETA, GAMMA, PHI1, PHI2, U, THETA_DOT, GAMMA_DOT = range(9)
ENERGY = 9  # the torque plant's 10th state, the energy the wheel torques delivered [J]
VARIANTS = ("modified", "conventional")


@dataclass(frozen=True)
class ModelConstants:
    """The parameter combinations the equations use (ModelConstantsT), computed once per robot."""

    r_w: float
    inv_r_w: float
    l: float
    b_axle: float
    mh: float        # m_ch h
    mhg: float       # m_ch h g
    m_u: float       # translational mass m_ch + 2 m_w + 2 (I1w + J_rotor)/r_w^2
    j_g: float       # pitch inertia about the axle I_yy + m_ch h^2 + 2 J_rotor
    b_rotor: float   # rotor part of the u'/gamma'' coupling 2 J_rotor / r_w
    d_xz: float      # I_xx + m_ch h^2 - I_zz
    j_t0: float      # constant heading inertia 2 (I2w + m_w l^2 + (I1w + J_rotor) l^2/r_w^2)
    j_xh: float      # I_xx + m_ch h^2
    I_zz: float
    l_over_r: float

    @classmethod
    def of(cls, p) -> "ModelConstants":
        """From a twip.Params (or anything with its fields)."""
        inv_r_w = 1.0 / p.r_w
        return cls(
            r_w=p.r_w,
            inv_r_w=inv_r_w,
            l=p.l,
            b_axle=p.b_axle,
            mh=p.m_ch * p.h,
            mhg=p.m_ch * p.h * p.g,
            m_u=p.m_ch + 2 * p.m_w + 2 * (p.I1w + p.J_rotor) * (inv_r_w * inv_r_w),
            j_g=p.I_yy + p.m_ch * p.h * p.h + 2 * p.J_rotor,
            b_rotor=2 * p.J_rotor * inv_r_w,
            d_xz=p.I_xx + p.m_ch * p.h * p.h - p.I_zz,
            j_t0=2 * (p.I2w + p.m_w * p.l * p.l
                      + (p.I1w + p.J_rotor) * p.l * p.l * (inv_r_w * inv_r_w)),
            j_xh=p.I_xx + p.m_ch * p.h * p.h,
            I_zz=p.I_zz,
            l_over_r=p.l * inv_r_w,
        )


def _constants(p) -> ModelConstants:
    return p if isinstance(p, ModelConstants) else ModelConstants.of(p)


def _is_modified(variant: str) -> bool:
    """True for the modified model (MM), False for the conventional one (CM)."""
    if variant not in VARIANTS:
        raise ValueError(f"variant: expected one of {VARIANTS}, got {variant!r}")
    return variant == "modified"


# The kernels below take z state-major, z[i] the row of state i over the N robots, and tau (2, N).

def _wheel_rates(k: ModelConstants, z):
    """phi1', phi2' from rolling without slip (CalcWheelRates)."""
    u, td = z[U], z[THETA_DOT]
    return (u - k.l * td) * k.inv_r_w, (u + k.l * td) * k.inv_r_w


def _axle_torques(k: ModelConstants, z, tau, rates):
    """Motor torque minus axle friction on the wheel-chassis relative rate (CalcAxleTorques)."""
    if k.b_axle == 0:
        return tau[0], tau[1]
    gd = z[GAMMA_DOT]
    return tau[0] - k.b_axle * (rates[0] - gd), tau[1] - k.b_axle * (rates[1] - gd)


def _accelerations(k: ModelConstants, modified: bool, z, tau, s, c, rates):
    """u', theta'', gamma'' (detail::Accelerations) given s, c = sin, cos of the pitch."""
    u, td, gd = z[U], z[THETA_DOT], z[GAMMA_DOT]
    t1, t2 = _axle_torques(k, z, tau, rates)
    t = t1 + t2
    mh = k.mh

    # Longitudinal/pitch block [m_u b; b j_g] [u'; gamma''] = [f_u; f_g], solved by Cramer's rule.
    b = mh * c - k.b_rotor
    f_u = t * k.inv_r_w + mh * s * (gd * gd + td * td)
    f_g = -t + k.d_xz * s * c * td * td + k.mhg * s
    det = k.m_u * k.j_g - b * b

    # Heading: decoupled from the block in the mass matrix.
    j_t = k.j_t0 + k.j_xh * s * s + k.I_zz * c * c
    f_t = k.l_over_r * (t2 - t1) - 2 * k.d_xz * s * c * td * gd
    if modified:
        f_t = f_t - mh * s * td * u

    inv_det = 1.0 / det
    return (k.j_g * f_u - b * f_g) * inv_det, f_t / j_t, (k.m_u * f_g - b * f_u) * inv_det


def _write_time_derivatives(k: ModelConstants, modified: bool, z, tau, out,
                            sin=np.sin, cos=np.cos) -> None:
    """The 9 state derivatives into out[:9] (WriteTimeDerivatives)."""
    g, th = z[GAMMA], z[THETA]
    rates = _wheel_rates(k, z)
    u_dot, theta_ddot, gamma_ddot = _accelerations(k, modified, z, tau, sin(g), cos(g), rates)
    u = z[U]
    out[X] = u * cos(th)
    out[Y] = u * sin(th)
    out[THETA] = z[THETA_DOT]
    out[GAMMA] = z[GAMMA_DOT]
    out[PHI1] = rates[0]
    out[PHI2] = rates[1]
    out[U] = u_dot
    out[THETA_DOT] = theta_ddot
    out[GAMMA_DOT] = gamma_ddot


def _torque_plant_derivatives(k: ModelConstants, modified: bool, z, tau):
    """The closed loop's torque plant (sim/torque_plant.hpp) on z (10, N): the 9 states and the
    power of the wheel torques against the chassis,
    tau1 (phi1' - gamma') + tau2 (phi2' - gamma') [W]."""
    dz = np.empty_like(z)
    _write_time_derivatives(k, modified, z, tau, dz)
    gd = z[GAMMA_DOT]
    dz[ENERGY] = tau[0] * (dz[PHI1] - gd) + tau[1] * (dz[PHI2] - gd)
    return dz


def _rk4(f, z: np.ndarray, h: float, steps: int) -> np.ndarray:
    """`steps` classic RK4 steps of z' = f(z)."""
    for _ in range(steps):
        k1 = f(z)
        k2 = f(z + (0.5 * h) * k1)
        k3 = f(z + (0.5 * h) * k2)
        k4 = f(z + h * k3)
        z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return z


def _state_major(x, u) -> tuple[np.ndarray, np.ndarray]:
    """(9, N) and (2, N) contiguous copies of states (N, 9) and torques (N, 2), (2,) or None."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 9:
        raise ValueError(f"x: expected shape (N, 9), got {x.shape}")
    n = x.shape[0]
    tau = np.zeros((2, n)) if u is None else np.broadcast_to(
        np.asarray(u, dtype=np.float64), (n, 2)).T
    return np.ascontiguousarray(x.T), np.ascontiguousarray(tau)


def time_derivatives(p, x, u=None, variant: str = "modified", *, sin=np.sin,
                     cos=np.cos) -> np.ndarray:
    """x' = f(x, tau) for states x (N, 9) under torques u (N, 2) or (2,) (None: zero).

    sin, cos: the elementwise functions used for the pitch and heading. numpy's and twip's differ
    in the last bit; with twip's own (see the tests) the result is twip's bit for bit.
    """
    k = _constants(p)
    z, tau = _state_major(x, u)
    out = np.empty_like(z)
    _write_time_derivatives(k, _is_modified(variant), z, tau, out, sin, cos)
    return np.ascontiguousarray(out.T)


def accelerations(p, x, u=None, variant: str = "modified") -> np.ndarray:
    """(N, 3): u' [m/s^2], theta'' [rad/s^2], gamma'' [rad/s^2]."""
    k = _constants(p)
    z, tau = _state_major(x, u)
    g = z[GAMMA]
    acc = _accelerations(k, _is_modified(variant), z, tau, np.sin(g), np.cos(g),
                         _wheel_rates(k, z))
    return np.stack(acc, axis=1)


def rk4(p, x, u=None, h: float = 1e-3, steps: int = 1, variant: str = "modified") -> np.ndarray:
    """`steps` classic RK4 steps of size h [s] under held torques u: the new states (N, 9)."""
    k = _constants(p)
    modified = _is_modified(variant)
    z, tau = _state_major(x, u)

    def f(z):
        dz = np.empty_like(z)
        _write_time_derivatives(k, modified, z, tau, dz)
        return dz

    return np.ascontiguousarray(_rk4(f, z, float(h), int(steps)).T)


def default_reward(state: np.ndarray, action: np.ndarray, terminated: np.ndarray,
                   action_scale: float) -> np.ndarray:
    """twip.default_reward: 1 per tick alive minus (gamma/0.5)^2, 0.1 u^2 and 0.01 of the
    commands squared over action_scale^2; 0 on the tick the robot falls."""
    gamma, u = state[:, GAMMA], state[:, U]
    r = (1.0 - (gamma / 0.5) ** 2 - 0.1 * u ** 2
         - 0.01 * np.sum((action / action_scale) ** 2, axis=1))
    return np.where(terminated, 0.0, r)


class NumpyBalanceEnv:
    """N robots balancing under torque commands, the work of twip.VectorEnv without sensors.

    Each step holds the clipped actions (zero-order hold) for one control period 1/rate while
    RK4 at step h integrates the torque plant (the 9 states and the energy drawn); obs is the true
    state (N, 9), the reward twip's default; an episode terminates when |gamma| > pitch_limit and
    is truncated at `duration`; ended robots restart in the same step (info["final_obs"]).
    """

    def __init__(self, p, n: int, rate: float = 100.0, h: float = 1e-3, *,
                 torque_limit: float = 2.0, duration: float = 10.0,
                 pitch_limit: float = np.pi / 2, initial_gamma: float = 0.05,
                 variant: str = "modified"):
        self.num_envs = int(n)
        self._k = _constants(p)
        self._modified = _is_modified(variant)
        self.rate = float(rate)
        self.dt = 1.0 / self.rate
        substeps = self.dt / h
        self._substeps = int(round(substeps))
        if self._substeps < 1 or abs(substeps - self._substeps) > 1e-9 * substeps:
            raise ValueError(f"h={h} must divide the control period {self.dt}")
        self._h = self.dt / self._substeps
        self.action_limit = float(torque_limit)
        self._action_scale = self.action_limit if np.isfinite(self.action_limit) else 1.0
        self._ticks_per_episode = int(round(duration * self.rate))
        self.pitch_limit = float(pitch_limit)
        self.initial_gamma = float(initial_gamma)
        self._z = np.zeros((10, self.num_envs))  # state-major, see the module's documentation
        self._tick = np.zeros(self.num_envs, dtype=np.int64)

    def _restart(self, mask: np.ndarray) -> None:
        self._z[:, mask] = 0.0
        self._z[GAMMA, mask] = self.initial_gamma
        self._tick[mask] = 0

    def _state(self) -> np.ndarray:
        return np.ascontiguousarray(self._z[:9].T)

    def reset(self, *, seed=None):
        """Starts a new episode in every robot; returns (obs, info). Every episode starts from
        the same state, so seed (kept for the Gymnasium signature) changes nothing."""
        self._restart(np.ones(self.num_envs, dtype=bool))
        state = self._state()
        return state.copy(), {"state": state, "t": self._tick * self.dt}

    def step(self, actions):
        """One control tick of every robot; returns (obs, reward, terminated, truncated, info)."""
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2):
            raise ValueError(f"actions: expected shape ({self.num_envs}, 2), got {actions.shape}")
        tau = np.ascontiguousarray(np.clip(actions, -self.action_limit, self.action_limit).T)
        k, modified = self._k, self._modified
        self._z = _rk4(lambda z: _torque_plant_derivatives(k, modified, z, tau), self._z,
                       self._h, self._substeps)
        self._tick += 1
        state = self._state()
        terminated = ~(np.abs(state[:, GAMMA]) <= self.pitch_limit)  # NaN counts as fallen
        truncated = ~terminated & (self._tick >= self._ticks_per_episode)
        reward = default_reward(state, actions, terminated, self._action_scale)
        info = {"state": state, "t": self._tick * self.dt}
        obs = state.copy()
        ended = terminated | truncated
        if ended.any():
            info["final_obs"] = obs.copy()
            info["_final_obs"] = ended.copy()
            self._restart(ended)
            info["state"] = self._state()
            info["t"] = self._tick * self.dt
            obs = info["state"].copy()
        return obs, reward, terminated, truncated, info
