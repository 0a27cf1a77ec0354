#!/usr/bin/python3
"""Work-precision of twip's integrators on the Table 6 case (100 s, modified model, zero torque).

  /usr/bin/python3 bench/work_precision.py [BUILD_DIR]      (needs python3-matplotlib)

Error: max over x, y [m] and theta, gamma [rad] of |state(100 s) - reference|, the reference
being RK4 at 1/16 ms (its own error, estimated from RK4 at 1/32 ms, is printed and is far below
every error plotted; DOPRI5 at rtol 1e-13 is 6e-9 off, too close to the tightest points). Cost: right-hand-side evaluations and wall time of one solve (best of
repeated solves over >= 1 s, bench/peers/twip_peer.cpp). Writes docs/figures/work-precision.csv
and docs/figures/work-precision.png.
"""
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
T_END = 100.0


def solve(peer, method, param):
    out = subprocess.run([peer, "solve", method, repr(param), repr(T_END)], capture_output=True,
                         text=True)
    return json.loads(out.stdout)


def error(a, b):
    return max(abs(a[i] - b[i]) for i in (0, 1, 2, 3))


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
    peer = os.path.join(build, "bench", "twip_peer")
    ref = solve(peer, "rk4", 6.25e-5)["x_final"]
    check = solve(peer, "rk4", 3.125e-5)["x_final"]
    # RK4 is 4th order: the reference's own error is about 16/15 of its distance to the run at
    # half its step.
    ref_error = error(check, ref) * 16 / 15
    rows = [dict(method="reference error estimate", param=6.25e-5, error=ref_error,
                 rhs_evaluations="", steps="", wall_s="")]
    for h in (2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4):
        r = solve(peer, "rk4", h)
        rows.append(dict(method="rk4", param=h, error=error(r["x_final"], ref),
                         rhs_evaluations=r["rhs_evaluations"], steps=r["steps"],
                         wall_s=r["wall_s"]))
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        r = solve(peer, "dopri5", rtol)
        rows.append(dict(method="dopri5", param=rtol, error=error(r["x_final"], ref),
                         rhs_evaluations=r["rhs_evaluations"], steps=r["steps"],
                         wall_s=r["wall_s"]))
    fig_dir = os.path.join(ROOT, "docs", "figures")
    os.makedirs(fig_dir, exist_ok=True)
    csv_path = os.path.join(fig_dir, "work-precision.csv")
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["method", "param", "error", "rhs_evaluations", "steps",
                                           "wall_s"])
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"{r['method']:22} {r['param']:9.3g}  error {r['error']:9.2e}  "
              f"evals {r['rhs_evaluations']!s:>8}  wall {r['wall_s'] and 1e3 * r['wall_s']:.4} ms"
              if r["wall_s"] != "" else f"{r['method']:22} {r['param']:9.3g}  error {r['error']:9.2e}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for method, style, label, unit in (("rk4", "o-", "RK4, step", "ms"),
                                       ("dopri5", "s-", "DOPRI5, rtol", "")):
        sel = [r for r in rows if r["method"] == method]
        for ax, key, scale in ((axes[0], "rhs_evaluations", 1), (axes[1], "wall_s", 1e3)):
            ax.loglog([r[key] * scale for r in sel], [r["error"] for r in sel], style,
                      label=label.split(",")[0])
            for r in sel[:: 2]:
                text = f"{r['param'] * 1e3:g} ms" if method == "rk4" else f"{r['param']:.0e}"
                ax.annotate(text, (r[key] * scale, r["error"]), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
    axes[0].set_xlabel("right-hand-side evaluations")
    axes[1].set_xlabel("wall time of one 100 s solve [ms]")
    for ax in axes:
        ax.set_ylabel("error at t = 100 s")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Work-precision, Table 6 case, 100 s: error = max of |x|, |y| [m], |theta|, "
                 "|gamma| [rad] against RK4 at 1/16 ms", fontsize=10)
    fig.tight_layout()
    png = os.path.join(fig_dir, "work-precision.png")
    fig.savefig(png, dpi=110)
    print(f"written {csv_path} and {png}")


if __name__ == "__main__":
    main()
