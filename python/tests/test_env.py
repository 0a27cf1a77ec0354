"""The vector environment: Gymnasium conventions, and every episode equals a separate run."""

import numpy as np
import pytest

import twip
from conftest import EXAMPLES

SCENARIO = EXAMPLES / "balance_lqr.toml"  # sensors with noise, an estimator


def make(n=5, **kw):
    return twip.VectorEnv(SCENARIO, n, set={"simulation.duration": 0.5},
                          initial={"initial.gamma": (-0.1, 0.1)},
                          randomize={"robot.m_ch": 0.01}, seed=7, **kw)


def test_spaces_and_shapes():
    env = make()
    obs, info = env.reset(seed=3)
    assert obs.shape == (5, 9) and info["state"].shape == (5, 9)
    assert env.single_action_space.shape == (2,) and env.action_space.shape == (5, 2)
    obs, rew, term, trunc, info = env.step(np.zeros((5, 2)))
    assert rew.shape == (5,) and term.dtype == bool and trunc.dtype == bool
    assert np.all(info["t"] == pytest.approx(1 / env.rate))
    with pytest.raises(ValueError, match=r"\(5, 2\)"):
        env.step(np.zeros((4, 2)))


def test_episodes_equal_separate_simulations():
    """Replaying env i's actions through twip.simulate with a Python controller gives the same
    true states at every tick, bit for bit."""
    env = make(n=3)
    env.reset(seed=11)
    overrides = [env.episode_overrides(i) for i in range(3)]
    rng = np.random.default_rng(0)
    actions, states = [], []
    for _ in range(20):
        a = rng.normal(scale=0.05, size=(3, 2))
        _, _, term, trunc, info = env.step(a)
        assert not (term.any() or trunc.any())
        actions.append(a)
        states.append(info["state"])
    for i in range(3):
        sc = env.scenario.override(overrides[i] + [f"simulation.output_step={1 / env.rate!r}",
                                                   "simulation.duration=0.2"])
        queue = [a[i] for a in actions]
        r = twip.simulate(sc, controller=lambda t, x, ref: tuple(queue.pop(0)) if queue else (0, 0))
        for k in range(20):
            np.testing.assert_array_equal(r.states[k + 1], states[k][i])


def test_auto_reset_in_the_same_step():
    """Upright at rest under zero torques stays upright (an equilibrium), so both episodes run
    to the duration and are truncated together, at 100 ticks of 5 ms."""
    env = twip.VectorEnv(SCENARIO, 2, set={"simulation.duration": 0.5, "initial.gamma": 0.0},
                         seed=7)
    env.reset(seed=1)
    steps = int(round(0.5 * env.rate))
    for k in range(steps):
        obs, _, term, trunc, info = env.step(np.zeros((2, 2)))
        if k < steps - 1:
            assert not trunc.any()
    assert trunc.all() and not term.any()
    assert info["_final_obs"].all() and info["final_obs"].shape == (2, 9)
    np.testing.assert_array_equal(info["t"], [0.0, 0.0])  # the new episodes


def test_a_fall_terminates():
    env = twip.VectorEnv(SCENARIO, 1, set={"initial.gamma": 0.5})
    env.reset(seed=0)
    for _ in range(500):
        _, r, term, trunc, _ = env.step(np.zeros((1, 2)))
        if term[0]:
            assert r[0] == 0.0
            break
    assert term[0]


def test_bad_construction():
    with pytest.raises(ValueError, match="closed loop"):
        twip.VectorEnv(None, 2)
    with pytest.raises(ValueError, match="no numeric value"):
        twip.VectorEnv(SCENARIO, 2, randomize={"robot.nope": 1.0})
