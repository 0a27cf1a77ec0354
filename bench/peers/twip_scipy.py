#!/usr/bin/python3
"""The twip equations of motion ported to Python, for the SciPy side of the peer comparison.

This is a *port for comparison purposes only*: twip's one implementation is
src/model/include/twip/model/dynamics.hpp (detail::Accelerations, CalcTimeDerivatives); this file repeats it
term by term so that SciPy integrates the same ODE. verify_rhs() checks the port against the
built twip (bench/peers/twip_peer.cpp, `twip_peer rhs`) at random states to 1e-12, so a change of
the C++ equations that is not made here too makes the comparison fail loudly.

    /usr/bin/python3 bench/peers/twip_scipy.py build/bench/twip_peer   # verify + time
"""
import json
import math
import subprocess
import sys
import time

import numpy as np

# Table 5 of Ghaffari et al. (2015), twip's preset "ghaffari2015" (verified by verify_rhs).
P = dict(m_ch=3.99, m_w=1.064, I_xx=0.068, I_yy=0.043, I_zz=0.044, I1w=0.009, I2w=0.043,
         r_w=0.3, l=0.2, h=0.2, g=9.81, b_axle=0.0, J_rotor=0.0)


def make_rhs(p=P, modified=True, tau1=0.0, tau2=0.0):
    """f(t, y) of the 9-state model (x, y, theta, gamma, phi1, phi2, u, theta', gamma')."""
    r, l, b_ax, jr = p["r_w"], p["l"], p["b_axle"], p["J_rotor"]
    mh = p["m_ch"] * p["h"]
    mhg = mh * p["g"]
    inv_r = 1.0 / r
    m_u = p["m_ch"] + 2 * p["m_w"] + 2 * (p["I1w"] + jr) * inv_r * inv_r
    j_g = p["I_yy"] + mh * p["h"] + 2 * jr
    b_rot = 2 * jr * inv_r
    d_xz = p["I_xx"] + mh * p["h"] - p["I_zz"]
    j_t0 = 2 * (p["I2w"] + p["m_w"] * l * l + (p["I1w"] + jr) * l * l * inv_r * inv_r)
    j_xh = p["I_xx"] + mh * p["h"]
    i_zz = p["I_zz"]
    sin, cos = math.sin, math.cos

    def f(t, y):
        # Python floats: arithmetic on numpy scalars would make SciPy's side 2x slower than it
        # need be (1.7 vs 3.6 us per call here), and the comparison is against SciPy at its best.
        _, _, th, ga, _, _, u, td, gd = y.tolist()
        s, c = sin(ga), cos(ga)
        w1 = (u - l * td) * inv_r
        w2 = (u + l * td) * inv_r
        t1 = tau1 - b_ax * (w1 - gd)
        t2 = tau2 - b_ax * (w2 - gd)
        tau = t1 + t2
        b = mh * c - b_rot
        f_u = tau * inv_r + mh * s * (gd * gd + td * td)
        f_g = -tau + d_xz * s * c * td * td + mhg * s
        det = m_u * j_g - b * b
        j_t = j_t0 + j_xh * s * s + i_zz * c * c
        f_t = l * inv_r * (t2 - t1) - 2 * d_xz * s * c * td * gd
        if modified:
            f_t -= mh * s * td * u
        return np.array([u * cos(th), u * sin(th), td, gd, w1, w2,
                         (j_g * f_u - b * f_g) / det, f_t / j_t, (m_u * f_g - b * f_u) / det])
    return f


TABLE6_Y0 = np.array([0, 0, 0, math.pi / 2, 0, 0, 4.0, math.pi / 5, math.pi / 10])


def verify_rhs(twip_peer, n=20, seed=1):
    """Max relative difference of the port against twip at n random states and torques."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        y = rng.uniform(-3, 3, 9)
        y[6] *= 2  # u up to 6 m/s
        tau = rng.uniform(-2, 2, 2)
        rows.append((y, tau))
    text = "".join(" ".join(repr(float(v)) for v in (*y, *tau)) + "\n" for y, tau in rows)
    out = subprocess.run([twip_peer, "rhs"], input=text, capture_output=True, text=True,
                         check=True).stdout.split("\n")
    worst = 0.0
    for (y, tau), line in zip(rows, out):
        ref = np.array([float(v) for v in line.split()])
        got = make_rhs(tau1=tau[0], tau2=tau[1])(0.0, y)
        scale = np.maximum(np.abs(ref), 1.0)
        worst = max(worst, float(np.max(np.abs(got - ref) / scale)))
    return worst


def time_solve_ivp(rtol, atol=1e-12, t_end=100.0, min_wall=1.0):
    """SciPy RK45 on the Table 6 case: best wall time of one solve, work, final state."""
    from scipy.integrate import solve_ivp
    f = make_rhs()
    best, runs, sol = math.inf, 0, None
    start = time.perf_counter()
    while runs < 2 or time.perf_counter() - start < min_wall:
        t0 = time.perf_counter()
        sol = solve_ivp(f, (0.0, t_end), TABLE6_Y0, method="RK45", rtol=rtol, atol=atol)
        best = min(best, time.perf_counter() - t0)
        runs += 1
    return dict(method="scipy RK45", rtol=rtol, atol=atol, t_end=t_end, wall_s=best, runs=runs,
                status=int(sol.status), steps=int(len(sol.t) - 1), rhs_evaluations=int(sol.nfev),
                x_final=[float(v) for v in sol.y[:, -1]])


def time_numpy_rk4(h=1e-3, t_end=10.0):
    """Classical RK4 in Python/numpy at a fixed step (the loop is Python: the usual way)."""
    f = make_rhs()
    y = TABLE6_Y0.copy()
    n = int(round(t_end / h))
    t0 = time.perf_counter()
    t = 0.0
    for _ in range(n):
        k1 = f(t, y)
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        k4 = f(t + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * (k2 + k3) + k4)
        t += h
    wall = time.perf_counter() - t0
    return dict(method="numpy RK4", step=h, t_end=t_end, wall_s=wall, steps=n,
                rhs_evaluations=4 * n, x_final=[float(v) for v in y])


if __name__ == "__main__":
    peer = sys.argv[1] if len(sys.argv) > 1 else "build/bench/twip_peer"
    err = verify_rhs(peer)
    print(f"port vs twip RHS: max relative difference {err:.3g} (need <= 1e-12)")
    if err > 1e-12:
        sys.exit(1)
    print(json.dumps(time_solve_ivp(1e-8)))
