#!/usr/bin/python3
"""Peer comparison of twip's integrators, measured in one run (bench/compare_peers.sh runs this).

  /usr/bin/python3 bench/peers/compare_peers.py BUILD_DIR OUT.json

1. SciPy: the port of the equations (twip_scipy.py, checked against twip's RHS to 1e-12), Table 6
   case, 100 s: solve_ivp RK45 vs twip DOPRI5 at the same rtol (atol 1e-12 both), and a
   fixed-step RK4 loop in numpy vs twip RK4 (1 ms). Both errors are measured against a twip
   DOPRI5 reference at rtol 1e-13. At the same rtol twip's error comes out smaller than
   SciPy's (step-size control details), so each SciPy run is also compared at equal error: twip
   at the loosest rtol of a grid (8 per decade, from SciPy's rtol up) whose error is still at
   most SciPy's.
2. MuJoCo (if built): the same robot (twip_mujoco.cpp), 100 s at 1 ms: MuJoCo's Euler (the goal's
   peer) and MuJoCo's RK4 (the same method as twip's), each vs twip RK4 at 1 ms; and the time the
   chassis takes to fall from 0.05 rad to horizontal with zero torque in both.
Ratios are of simulated seconds per wall second (speed-ups of twip), all from this run; each
side is the fastest of 3 alternating timings (best_of_pairs).
"""
import json
import math
import os
import platform
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import twip_scipy  # noqa: E402

T_END = 100.0


def run_json(*cmd):
    out = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def best_of_pairs(twip, peer, pairs=3):
    """Times twip and its peer alternately, `pairs` times, and keeps the fastest of each: on a
    shared machine whose speed drifts, both sides of a ratio then get its quiet moments."""
    best_t = best_p = None
    for _ in range(pairs):
        t, p = twip(), peer()
        best_t = t if best_t is None or t["wall_s"] < best_t["wall_s"] else best_t
        best_p = p if best_p is None or p["wall_s"] < best_p["wall_s"] else best_p
    return best_t, best_p


def err_vs(ref, x):
    """max |difference| over position x, y [m] and angles theta, gamma [rad] at the end."""
    return float(max(abs(a - b) for a, b in zip(np.array(x)[[0, 1, 2, 3]],
                                                 np.array(ref)[[0, 1, 2, 3]])))


def main():
    build, out_path = sys.argv[1], sys.argv[2]
    peer = os.path.join(build, "bench", "twip_peer")
    mujoco = os.path.join(build, "bench", "twip_mujoco")
    res = {"machine": {"cpu": platform.processor() or platform.machine(),
                       "cores": os.cpu_count(), "python": platform.python_version()},
           "case": "Table 6 (ghaffari2015 preset, modified model, zero torque), 100 s"}
    rows = []

    # ---- SciPy ----
    rhs_err = twip_scipy.verify_rhs(peer)
    res["scipy_port_rhs_max_rel_diff"] = rhs_err
    if rhs_err > 1e-12:
        sys.exit(f"compare_peers: the Python port differs from twip's RHS by {rhs_err:.3g} > 1e-12")
    import scipy
    res["scipy_version"] = scipy.__version__
    ref = run_json(peer, "solve", "dopri5", 1e-13, T_END)
    res["reference"] = ref
    scipy_rows = []
    for rtol in (1e-6, 1e-8, 1e-10):
        tw, sp = best_of_pairs(lambda: run_json(peer, "solve", "dopri5", rtol, T_END),
                               lambda: twip_scipy.time_solve_ivp(rtol, 1e-12, T_END))
        ratio = sp["wall_s"] / tw["wall_s"]
        scipy_rows.append({"rtol": rtol, "atol": 1e-12, "twip": tw, "scipy": sp,
                           "twip_error": err_vs(ref["x_final"], tw["x_final"]),
                           "scipy_error": err_vs(ref["x_final"], sp["x_final"]),
                           "speedup": ratio})
        rows.append((f"DOPRI5 vs SciPy RK45, rtol {rtol:g}", tw["wall_s"], sp["wall_s"], ratio,
                     f"steps {tw['steps']} vs {sp['steps']}; error {scipy_rows[-1]['twip_error']:.1e}"
                     f" vs {scipy_rows[-1]['scipy_error']:.1e}"))
        # Equal error: the loosest twip rtol (grid of 8 per decade) still at most SciPy's error.
        target = scipy_rows[-1]["scipy_error"]
        loosest = rtol
        for j in range(1, 17):
            r = rtol * 10 ** (j / 8)
            quick = run_json(peer, "solve", "dopri5", r, T_END, 0)
            if err_vs(ref["x_final"], quick["x_final"]) > target:
                break
            loosest = r
        tq = run_json(peer, "solve", "dopri5", loosest, T_END)
        eq = {"twip_rtol": loosest, "twip": tq, "twip_error": err_vs(ref["x_final"], tq["x_final"]),
              "speedup": sp["wall_s"] / tq["wall_s"]}
        scipy_rows[-1]["equal_error"] = eq
        rows.append((f"  the same at equal error", tq["wall_s"], sp["wall_s"], eq["speedup"],
                     f"twip rtol {loosest:.3g}: steps {tq['steps']}, error {eq['twip_error']:.1e}"))
    res["scipy_rk45"] = scipy_rows
    tw, np_rk4 = best_of_pairs(lambda: run_json(peer, "solve", "rk4", 1e-3, T_END),
                               lambda: twip_scipy.time_numpy_rk4(1e-3, 10.0))  # 10 s suffice for the rate
    ratio = (np_rk4["wall_s"] / np_rk4["t_end"]) / (tw["wall_s"] / tw["t_end"])
    res["numpy_rk4"] = {"step": 1e-3, "twip": tw, "numpy": np_rk4, "speedup": ratio}
    rows.append(("RK4 1 ms vs numpy RK4 1 ms", tw["wall_s"],
                 np_rk4["wall_s"] * T_END / np_rk4["t_end"], ratio,
                 f"numpy timed over {np_rk4['t_end']:g} s, scaled to 100 s"))

    # ---- MuJoCo ----
    if os.path.exists(mujoco):
        tw, mj = best_of_pairs(lambda: run_json(peer, "solve", "rk4", 1e-3, T_END),
                               lambda: run_json(mujoco, "run", T_END))
        ratio = mj["wall_s"] / tw["wall_s"]
        tw4, mj4 = best_of_pairs(lambda: run_json(peer, "solve", "rk4", 1e-3, T_END),
                                 lambda: run_json(mujoco, "run", T_END, "RK4"))
        ratio4 = mj4["wall_s"] / tw4["wall_s"]
        fall_tw = run_json(peer, "fall", 0.05, math.pi / 2)
        fall_mj = run_json(mujoco, "fall", 0.05, math.pi / 2)
        res["mujoco"] = {"twip_rk4": tw, "mujoco_euler": mj, "speedup": ratio,
                         "mujoco_steps_per_s": mj["steps"] / mj["wall_s"],
                         "twip_steps_per_s": tw["steps"] / tw["wall_s"],
                         "rk4": {"twip_rk4": tw4, "mujoco_rk4": mj4, "speedup": ratio4},
                         "fall_0.05_to_pi/2": {"twip_s": fall_tw["t"], "mujoco_s": fall_mj["t"],
                                               "twip_x": fall_tw["x"], "mujoco_x": fall_mj["x"]}}
        rows.append(("RK4 1 ms vs MuJoCo Euler 1 ms", tw["wall_s"], mj["wall_s"], ratio,
                     f"{mj['steps'] / mj['wall_s'] / 1e6:.2f} M steps/s MuJoCo, "
                     f"{tw['steps'] / tw['wall_s'] / 1e6:.2f} M steps/s twip"))
        rows.append(("RK4 1 ms vs MuJoCo RK4 1 ms", tw4["wall_s"], mj4["wall_s"], ratio4,
                     f"{mj4['steps'] / mj4['wall_s'] / 1e6:.3f} M steps/s MuJoCo, same method"))
    else:
        res["mujoco"] = None

    with open(out_path, "w") as fh:
        json.dump(res, fh, indent=2)
    print(f"{'comparison (100 s simulated)':34} {'twip [ms]':>10} {'peer [ms]':>10} "
          f"{'twip faster':>12}  notes")
    for name, a, b, r, note in rows:
        print(f"{name:34} {1e3 * a:10.2f} {1e3 * b:10.1f} {r:11.0f}x  {note}")
    if res["mujoco"]:
        f = res["mujoco"]["fall_0.05_to_pi/2"]
        print(f"same robot: the chassis falls from 0.05 rad to horizontal (zero torque) in "
              f"{f['twip_s']:.4f} s in twip, {f['mujoco_s']:.4f} s in MuJoCo; the axle moves "
              f"{f['twip_x']:.4f} m / {f['mujoco_x']:.4f} m")
    print(f"Python port of the RHS vs twip: max relative difference {rhs_err:.2g}")
    print(f"written to {out_path}")


if __name__ == "__main__":
    main()
