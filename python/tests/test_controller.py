"""Controllers written in Python, inside the sampled-data loop."""

import numpy as np
import pytest

import twip
from conftest import EXAMPLES


class PyLqr:
    """The library's linear state feedback u = -K z, z = [xi, theta, gamma, u, theta_dot,
    gamma_dot] - references (control/linear_feedback.cpp), summed in the same order."""

    def __init__(self, K, r_w):
        self.K = [list(map(float, row)) for row in K]
        self.r_w = r_w
        self.ticks = 0

    def compute(self, t, x, ref):
        self.ticks += 1
        z = [0.5 * self.r_w * (x[4] + x[5]) - ref.xi, x[2] - ref.theta, x[3] - ref.gamma,
             x[6] - ref.u, x[7] - ref.theta_dot, x[8] - ref.gamma_dot]
        u1 = u2 = 0.0
        for j in range(6):
            u1 += self.K[0][j] * z[j]
            u2 += self.K[1][j] * z[j]
        return -u1, -u2


@pytest.mark.parametrize("name", ["balance_lqr.toml", "balance_lqr_voltage.toml", "balance_place.toml"])
def test_python_lqr_reproduces_the_builtin_run(name):
    sc = twip.Scenario.load(EXAMPLES / name)
    builtin = twip.simulate(sc)
    K = builtin.summary["closed_loop"]["gain"]
    assert len(K[0]) == 6  # no integral action: the law is u = -K z alone
    ctl = PyLqr(K, sc.robot.r_w)
    mine = twip.simulate(sc, controller=ctl)
    assert ctl.ticks == builtin.summary["closed_loop"]["ticks"]
    for c in builtin.columns:
        np.testing.assert_array_equal(mine[c], builtin[c], err_msg=c)


def test_a_plain_callable_and_limits():
    """A callable asking for 100 N m is held at the torque limit, as the loop's limits say."""
    sc = twip.Scenario.load(EXAMPLES / "balance_lqr.toml",
                            set={"controller.torque_limit": 0.5, "simulation.duration": 0.05})
    r = twip.simulate(sc, controller=lambda t, x, ref: (100.0, -100.0))
    assert np.all(np.abs(r["tau1"]) <= 0.5)
    assert r["tau1"][-1] == 0.5 and r["tau2"][-1] == -0.5


def test_errors_of_a_python_controller_propagate():
    sc = twip.Scenario.load(EXAMPLES / "balance_lqr.toml", set={"simulation.duration": 0.1})

    def broken(t, x, ref):
        raise ZeroDivisionError("inside the policy")

    with pytest.raises(ZeroDivisionError, match="inside the policy"):
        twip.simulate(sc, controller=broken)
    with pytest.raises(TypeError, match="two numbers"):
        twip.simulate(sc, controller=lambda t, x, ref: 1.0)
    with pytest.raises(TypeError, match="callable"):
        twip.simulate(sc, controller=42)
    with pytest.raises(ValueError, match="no closed loop"):
        twip.simulate(controller=lambda t, x, ref: (0, 0))
