"""twip.VectorEnv: N robots as a Gymnasium-style vector environment for learning controllers.

Each robot is the closed loop of a scenario (its [controller] table gives the control rate, the
computation delay, what is commanded and the limits; its type and gains are not used), stepped
one controller tick per ``step``: the policy's action is the command of that tick, held (zero-
order hold, after the delay and limits) until the next one, while the plant is integrated by the
scenario's solver under its disturbances, and the sensors, noise and estimator produce the next
observation. Every episode equals ``twip.simulate`` of the episode's scenario with a controller
that returns the same actions, bit for bit.

Conventions (Gymnasium 1.x vector API, ``autoreset_mode`` "SameStep"):
  obs, info = env.reset(seed=...)
  obs, reward, terminated, truncated, info = env.step(actions)
obs (N, 9) float64: the controller's state estimate [x, y, theta, gamma, phi1, phi2, u,
theta_dot, gamma_dot] (SI) at the tick; actions (N, 2): the two commands [N m, or V for
``output = "voltage"``]. terminated: the robot fell (pitch limit, chassis on the floor) or the
run failed; truncated: the scenario's duration was reached. An env that ends is reset in the
same step: its row of obs is the new episode's first observation and info["final_obs"] (with
the mask info["_final_obs"]) holds the last one of the ended episode. info["state"] is the true
state (N, 9) and info["t"] the episode time (N,) [s].
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from . import _twip
from .scenario import Overrides, Scenario, scenario as _as_scenario


class Box:
    """A box in R^shape (the subset of gymnasium.spaces.Box the environment uses)."""

    def __init__(self, low, high, shape: Sequence[int], dtype=np.float64, seed=None):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None) -> None:
        self._rng = np.random.default_rng(seed)

    def sample(self) -> np.ndarray:
        """Uniform in the box (normal where a bound is infinite)."""
        lo = np.where(np.isfinite(self.low), self.low, -1.0)
        hi = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(lo, hi).astype(self.dtype)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def default_reward(state: np.ndarray, action: np.ndarray, terminated: np.ndarray,
                   action_scale: float) -> np.ndarray:
    """1 per tick alive, minus (gamma / 0.5 rad)^2, 0.1 (u / 1 m/s)^2 and 0.01 of the commands
    squared over action_scale^2 (the limit, or 1); 0 on the tick the robot falls."""
    gamma, u = state[:, 3], state[:, 6]
    r = (1.0 - (gamma / 0.5) ** 2 - 0.1 * u ** 2
         - 0.01 * np.sum((action / action_scale) ** 2, axis=1))
    return np.where(terminated, 0.0, r)


def _lookup(table: Mapping[str, Any], key: str) -> float:
    node: Any = table
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(key)
        node = node[part]
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        raise KeyError(key)
    return float(node)


class VectorEnv:
    """N robots of one closed-loop scenario, stepped together (see the module's documentation).

    randomize: {key: std}, domain randomisation: each episode draws every key from a normal
    distribution about the scenario's value (e.g. {"robot.m_ch": 0.1, "robot.h": 0.01}).
    initial: {key: (low, high)}, uniform draws per episode (e.g. {"initial.gamma": (-0.2, 0.2)}).
    Each episode also draws its sensors' noise seed. reward: a callable(state, action, terminated)
    -> (N,) rewards; default ``default_reward``. threads: worker threads (0: every core).
    Not thread-safe: one Python thread steps an environment (the GIL is released inside step).
    """

    metadata = {"autoreset_mode": "SameStep", "render_modes": []}

    def __init__(self, scenario: Any, num_envs: int = 1, *, set: Overrides = None,
                 randomize: Optional[Mapping[str, float]] = None,
                 initial: Optional[Mapping[str, Sequence[float]]] = None,
                 reward: Optional[Callable] = None, seed: Optional[int] = None,
                 threads: int = 0):
        self.scenario: Scenario = _as_scenario(scenario, set)
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs: expected an integer >= 1, got {num_envs!r}")
        self.num_envs = num_envs
        self._core = _twip._VecEnvCore(self.scenario._core, num_envs, int(threads))
        table = self.scenario.to_dict()
        self._randomize = []
        for key, std in (randomize or {}).items():
            try:
                self._randomize.append((key, _lookup(table, key), float(std)))
            except KeyError:
                raise ValueError(f"randomize: the scenario has no numeric value for '{key}'") from None
        self._initial = []
        for key, bounds in (initial or {}).items():
            lo, hi = (float(b) for b in bounds)
            if not lo <= hi:
                raise ValueError(f"initial[{key!r}]: need low <= high, got ({lo}, {hi})")
            self._initial.append((key, lo, hi))
        ctl = table.get("controller", {})
        sensors = table.get("sensors", {})
        self._sensors = bool(sensors.get("enabled", False))
        if ctl.get("output", "torque") == "voltage":
            limit = (table.get("motor", {}).get("V_max", math.inf))
        else:
            limit = ctl.get("torque_limit", math.inf)
        limit = float(limit) if isinstance(limit, (int, float)) else math.inf
        self.action_limit = limit
        self.rate = float(ctl["rate"])
        self.dt = 1.0 / self.rate
        self._action_scale = limit if math.isfinite(limit) else 1.0
        self._reward = reward
        self.single_observation_space = Box(-np.inf, np.inf, (9,))
        self.single_action_space = Box(-limit, limit, (2,))
        self.observation_space = Box(-np.inf, np.inf, (num_envs, 9))
        self.action_space = Box(-limit, limit, (num_envs, 2))
        self._rng = np.random.default_rng(seed)
        self._duration = float(table["simulation"]["duration"])
        self._episode_overrides: list[list[str]] = [[] for _ in range(num_envs)]
        self._started = False

    def episode_overrides(self, i: int) -> list[str]:
        """The overrides of env i's current episode ("KEY=VALUE"): its scenario is
        ``env.scenario.override(env.episode_overrides(i))``."""
        return list(self._episode_overrides[i])

    def _draw(self) -> list[str]:
        o = []
        for key, nominal, std in self._randomize:
            o.append(f"{key}={nominal + std * self._rng.standard_normal()!r}")
        for key, lo, hi in self._initial:
            o.append(f"{key}={self._rng.uniform(lo, hi)!r}")
        if self._sensors:
            o.append(f"sensors.seed={int(self._rng.integers(0, 2**62))}")
        return o

    def _reset_env(self, i: int) -> None:
        o = self._draw()
        self._episode_overrides[i] = o
        # Nothing is recorded between the episode's start and end: the output grid does not
        # change the integration, only what a run keeps.
        self._core.reset(i, o + [f"simulation.output_step={self._duration!r}"])

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts a new episode in every env; returns (obs, info)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            self.action_space.seed(seed)
        for i in range(self.num_envs):
            self._reset_env(i)
        self._started = True
        obs, state, t = self._core.observe()
        return obs, {"state": state, "t": t}

    def step(self, actions):
        """One controller tick of every env; returns (obs, reward, terminated, truncated, info)."""
        if not self._started:
            raise RuntimeError("VectorEnv.step: call reset() first")
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2):
            raise ValueError(f"actions: expected shape ({self.num_envs}, 2), got {actions.shape}")
        ended, terminated = self._core.step(actions)
        obs, state, t = self._core.observe()
        truncated = ended & ~terminated
        if self._reward is None:
            reward = default_reward(state, actions, terminated, self._action_scale)
        else:
            reward = np.asarray(self._reward(state, actions, terminated), dtype=np.float64)
        info: dict[str, Any] = {"state": state, "t": t}
        if ended.any():
            info["final_obs"] = obs.copy()
            info["_final_obs"] = ended.copy()
            info["final_info"] = {"state": state.copy(), "t": t.copy()}
            for i in np.flatnonzero(ended):
                self._reset_env(int(i))
            obs, state2, t2 = self._core.observe()
            info["state"], info["t"] = state2, t2
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        pass

    def __repr__(self) -> str:
        return (f"<twip.VectorEnv {self.num_envs} x {self.scenario.name!r} at {self.rate:g} Hz, "
                f"actions within +-{self.action_limit:g}>")
