#!/usr/bin/env python3
"""Section 3.4 of Ghaffari et al. (2015): the SMC built on the MM against the one built on the CM,
both on the MM plant, over a range of gains and conditions. Prints a Markdown table.

Usage: /usr/bin/python3 tools/smc_study.py [path/to/twip]   (default build/twip)
Each row runs examples/ghaffari2015_smc.toml twice (controller.model = modified / conventional)
with the row's overrides, and reports the yaw-rate tracking error (summary.json closed_loop
tracking "yaw_rate"), the final speed and the circle the robot ends on (least-squares fit of the
last 10 s of the path)."""
import csv, json, math, subprocess, sys, tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TWIP = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "build" / "twip")
SCENARIO = ROOT / "examples" / "ghaffari2015_smc.toml"

CASES = [
    ("our gains (examples/ghaffari2015_smc.toml)", []),
    ("sgn() instead of sat (boundary_layer = 0)", ["controller.boundary_layer=0"]),
    ("weak rotational loop: k5 = 0, k6 = 0.5", ["controller.k5=0", "controller.k6=0.5"]),
    ("weak rotational loop, c3 = 0.5", ["controller.k5=0", "controller.k6=0.5", "controller.c3=0.5"]),
    ("strong rotational loop: k5 = 5, k6 = 10", ["controller.k5=5", "controller.k6=10"]),
    ("initial pitch pi/3", ["initial.gamma=pi/3"]),
    ("initial pitch 0.2 rad", ["initial.gamma=0.2"]),
    ("with speed loop u_ref = 1 m/s (leaning while turning)", ["controller.speed_kp=0.2", "reference.u=1.0"]),
    ("100 Hz controller", ["controller.rate=100"]),
]


def circle(xs, ys):
    A = np.column_stack([xs, ys, np.ones_like(xs)])
    b = xs**2 + ys**2
    (a, c, d), *_ = np.linalg.lstsq(A, b, rcond=None)
    cx, cy = a / 2, c / 2
    return cx, cy, math.sqrt(d + cx**2 + cy**2)


def run(overrides, model, out):
    cmd = [TWIP, "simulate", str(SCENARIO), "-o", str(out), "--set", f"controller.model={model}"]
    for o in overrides:
        cmd += ["--set", o]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.DictReader(open(out / "timeseries.csv")))
    t = np.array([float(r["t[s]"]) for r in rows])
    x = np.array([float(r["x[m]"]) for r in rows])
    y = np.array([float(r["y[m]"]) for r in rows])
    tail = t >= t[-1] - 10
    cx, cy, radius = circle(x[tail], y[tail])
    cl = summary["closed_loop"]
    yaw = next(m for m in cl["tracking"] if m["name"] == "yaw_rate")
    return dict(fell=cl["fell"], rms=yaw["rms"], final=yaw["final"], settle=yaw["settling_time"],
                u=float(rows[-1]["u[m/s]"]), gamma=float(rows[-1]["gamma[rad]"]), cx=cx, cy=cy, r=radius)


def main():
    print("| case | controller | fell | yaw-rate error RMS [rad/s] | final [rad/s] | settled [s] | "
          "final u [m/s] | circle radius [m] | centre (x, y) [m] |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, overrides in CASES:
            res = {}
            for model in ("modified", "conventional"):
                res[model] = r = run(overrides, model, Path(tmp) / model)
                settle = "never" if r["settle"] is None else f"{r['settle']:.2f}"
                print(f"| {name} | {'MM' if model == 'modified' else 'CM'}-based | {'yes' if r['fell'] else 'no'} | {r['rms']:.4f} | "
                      f"{r['final']:.1e} | {settle} | {r['u']:.3f} | {r['r']:.3f} | ({r['cx']:.3f}, {r['cy']:.3f}) |")
            d = math.hypot(res["modified"]["cx"] - res["conventional"]["cx"],
                           res["modified"]["cy"] - res["conventional"]["cy"])
            print(f"| {name} | centre distance MM-CM | | | | | | | {d:.3f} m |")


if __name__ == "__main__":
    main()
