"""The numpy reference of the equations of motion (bench/python/numpy_twip.py) against twip's
C++ kernels: it is the baseline of the Python benchmarks, so it must compute the same thing."""

import sys
from pathlib import Path

import numpy as np
import pytest

import twip

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench" / "python"))
import numpy_twip  # noqa: E402

# appendix-a has a rotor inertia, nxtway-gs also axle friction.
PRESETS = ["ghaffari2015", "appendix-a", "nxtway-gs"]
VARIANTS = ["modified", "conventional"]
N = 20_000


def random_states(seed: int, n: int = N):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-3.0, 3.0, (n, 9))
    x[:, 3] = rng.uniform(-1.2, 1.2, n)  # pitch
    u = rng.uniform(-2.0, 2.0, (n, 2))
    return x, u


def assert_close(actual, expected, rtol):
    """|actual - expected| <= rtol (|expected| + its column's largest |expected|): the
    accelerations are sums of terms that can cancel, and the last-bit differences of numpy's
    sin/cos from twip's are then large relative to the small result but not to the terms."""
    scale = np.max(np.abs(expected), axis=0)
    err = np.abs(actual - expected)
    bad = err > rtol * (np.abs(expected) + scale)
    assert not bad.any(), (f"{bad.sum()} values differ, largest relative error "
                           f"{np.max(err / (np.abs(expected) + scale)):.3g}")


def twip_sincos(robot):
    """twip's own sin and cos (its inline SinCos): read off x' = u cos(theta), y' = u sin(theta)
    of states with u = 1."""
    def probe(angle):
        x = np.zeros((angle.size, 9))
        x[:, 2] = angle
        x[:, 6] = 1.0
        return twip.time_derivatives(robot, x)

    return (lambda a: probe(a)[:, 1]), (lambda a: probe(a)[:, 0])


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("preset", PRESETS)
def test_time_derivatives(preset, variant):
    p = twip.preset(preset)
    x, u = random_states(1)
    assert_close(numpy_twip.time_derivatives(p, x, u, variant),
                 twip.time_derivatives(p, x, u, variant), rtol=1e-12)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("preset", PRESETS)
def test_time_derivatives_bit_for_bit_with_twips_sincos(preset, variant):
    """The same operations in the same order: only sin/cos separate the two."""
    p = twip.preset(preset)
    x, u = random_states(2)
    sin, cos = twip_sincos(p)
    np.testing.assert_array_equal(
        numpy_twip.time_derivatives(p, x, u, variant, sin=sin, cos=cos),
        twip.time_derivatives(p, x, u, variant))


def test_variants_differ_by_the_mm_term():
    p = twip.preset("ghaffari2015")
    x, u = random_states(3, 100)
    mm = numpy_twip.accelerations(p, x, u, "modified")
    cm = numpy_twip.accelerations(p, x, u, "conventional")
    np.testing.assert_array_equal(mm[:, [0, 2]], cm[:, [0, 2]])
    assert np.all(mm[:, 1] != cm[:, 1])


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("preset", PRESETS)
def test_rk4(preset, variant):
    p = twip.preset(preset)
    x, u = random_states(4)
    for steps in (1, 10):
        assert_close(numpy_twip.rk4(p, x, u, h=1e-3, steps=steps, variant=variant),
                     twip.rk4(p, x, u, h=1e-3, steps=steps, variant=variant), rtol=1e-10)


def test_balance_env_matches_vector_env():
    """Same plant, hold, limits, reward and resets as twip.VectorEnv of a scenario without
    sensors, under the same actions."""
    scenario = {"robot": {"preset": "ghaffari2015"},
                "simulation": {"duration": 0.3, "output_step": 0.01, "integrator": "rk4",
                               "step": 1e-3},
                "controller": {"type": "lqr", "rate": 100, "torque_limit": 2.0},
                "initial": {"gamma": 0.05},
                "events": {"pitch_limit": "pi/2"}}
    n = 6
    ref = twip.VectorEnv(scenario, n, threads=1)
    env = numpy_twip.NumpyBalanceEnv(twip.preset("ghaffari2015"), n, rate=100, h=1e-3,
                                     torque_limit=2.0, duration=0.3, initial_gamma=0.05)
    np.testing.assert_array_equal(env.reset(seed=0)[0], ref.reset(seed=0)[0])
    rng = np.random.default_rng(5)
    push = np.array([[-2.0], [-2.0], [-1.0], [0.0], [1.0], [0.0]])  # some fall, some time out
    falls = timeouts = 0
    for _ in range(80):
        a = push + rng.normal(size=(n, 2))
        got, want = env.step(a), ref.step(a)
        np.testing.assert_array_equal(got[2], want[2])
        np.testing.assert_array_equal(got[3], want[3])
        for k in (0, 1):  # obs, reward
            np.testing.assert_allclose(got[k], want[k], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(got[4]["state"], want[4]["state"], rtol=1e-10, atol=1e-12)
        falls += int(want[2].sum())
        timeouts += int(want[3].sum())
    assert falls > 0 and timeouts > 0
