"""The array functions: the lane kernels equal the scalar functions bit for bit; physics checks."""

import numpy as np
import pytest

import twip

P = twip.preset("ghaffari2015")
Q = twip.preset("appendix-a")  # axle friction and rotor inertia


def random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 9))
    x[:, 3] = rng.uniform(-1.2, 1.2, n)  # pitch within the fast sin/cos range
    return x, rng.normal(scale=0.3, size=(n, 2))


@pytest.mark.parametrize("robot", [P, Q])
@pytest.mark.parametrize("variant", ["modified", "conventional"])
def test_lanes_equal_scalar(robot, variant):
    x, u = random_states(21)  # not a multiple of 8: a partial last batch
    d = twip.time_derivatives(robot, x, u, variant)
    a = twip.accelerations(robot, x, u, variant)
    s = twip.rk4(robot, x, u, h=1e-3, steps=7, variant=variant)
    for i in range(len(x)):
        np.testing.assert_array_equal(d[i], twip.time_derivatives(robot, x[i], u[i], variant))
        np.testing.assert_array_equal(a[i], twip.accelerations(robot, x[i], u[i], variant))
        np.testing.assert_array_equal(s[i], twip.rk4(robot, x[i], u[i], h=1e-3, steps=7,
                                                     variant=variant))
    np.testing.assert_array_equal(a, d[:, 6:9])


def test_rk4_follows_the_simulators_rk4():
    """A free run of the simulator with fixed-step RK4 at h = output_step: the same method, its
    steps ending at k h computed from the start (sizes within rounding of h), so the states agree
    to rounding, while the array steps are exactly h."""
    r = twip.simulate(set={"simulation.integrator": "rk4", "simulation.step": 1e-3,
                           "simulation.output_step": 1e-3, "simulation.duration": 0.05})
    x0 = r.states[0]
    np.testing.assert_allclose(twip.rk4(P, x0, None, 1e-3, 50), r.states[-1], rtol=1e-14,
                               atol=1e-15)
    np.testing.assert_array_equal(twip.rk4(P, np.stack([x0] * 3), None, 1e-3, 50)[2],
                                  twip.rk4(P, x0, None, 1e-3, 50))


def test_kinematics_and_rest():
    x = np.zeros(9)
    np.testing.assert_array_equal(twip.time_derivatives(P, x), np.zeros(9))
    x[6], x[2] = 2.0, 0.5  # u, theta
    d = twip.time_derivatives(P, x)
    assert d[0] == pytest.approx(2.0 * np.cos(0.5), rel=1e-15)
    assert d[1] == pytest.approx(2.0 * np.sin(0.5), rel=1e-15)
    assert d[4] == d[5] == 2.0 / P.r_w


def test_energy_is_conserved_by_small_steps():
    """Unforced, no friction: the energy after 1 s of RK4 at 1 ms drifts by O(h^4)."""
    x, _ = random_states(16, seed=3)
    x[:, 6:] *= 0.3
    e0 = twip.energies(P, x)["total"]
    x1 = twip.rk4(P, x, None, 1e-3, 1000)
    e1 = twip.energies(P, x1)["total"]
    np.testing.assert_allclose(e1, e0, rtol=1e-9)


def test_contact_forces_at_rest_carry_the_weight():
    f = twip.contact_forces(P, np.zeros((4, 9)))
    weight = (P.m_ch + 2 * P.m_w) * P.g
    np.testing.assert_allclose(f["N1"] + f["N2"], weight, rtol=1e-14)
    np.testing.assert_allclose(f["N1"], f["N2"], rtol=1e-14)


def test_shapes_and_dtypes():
    with pytest.raises(ValueError, match=r"\(N, 9\).*\(4, 8\)"):
        twip.time_derivatives(P, np.zeros((4, 8)))
    with pytest.raises(ValueError, match=r"u: expected"):
        twip.time_derivatives(P, np.zeros((4, 9)), np.zeros((3, 2)))
    with pytest.raises(TypeError, match="complex"):
        twip.time_derivatives(P, np.zeros((4, 9), dtype=complex))
    with pytest.raises(twip.SpecError, match="m_ch"):
        twip.time_derivatives(P.replace(m_ch=2.0).__class__(), np.zeros(9))
    with pytest.raises(ValueError, match="h > 0"):
        twip.rk4(P, np.zeros((2, 9)), h=-1.0)
    # ints are numbers too; a (2,) input applies to every row
    d = twip.time_derivatives(P, np.zeros((3, 9), dtype=int), [0.1, 0.1])
    assert d.shape == (3, 9) and np.all(d[:, 6] == d[0, 6])
