#!/usr/bin/python3
"""Plots a region of attraction written by `twip roa` (DIR/roa.csv, DIR/roa.json) as DIR/roa.png.

    /usr/bin/python3 tools/plot_roa.py DIR [-o FILE.png]

Nominal map: recovered cells in colour, fallen ones blank; with --uncertainty the fraction of the
parameter samples that recover (0..1), the nominal boundary drawn over it. The largest recoverable
initial pitch at zero rate is marked on the gamma axis. Needs Debian's python3-matplotlib.
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="folder written by twip roa")
    ap.add_argument("-o", "--output", help="PNG file (default DIR/roa.png)")
    args = ap.parse_args()
    with open(os.path.join(args.dir, "roa.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(args.dir, "roa.json")) as f:
        summary = json.load(f)
    g = np.array([float(r["gamma[rad]"]) for r in rows])
    w = np.array([float(r["gamma_dot[rad/s]"]) for r in rows])
    rec = np.array([float(r["recovered"]) for r in rows])
    frac = np.array([float(r["fraction"]) for r in rows]) if "fraction" in rows[0] else None
    gs, ws = np.unique(g), np.unique(w)
    shape = (len(gs), len(ws))  # gamma slowest in the CSV
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    # Cells centred on the grid points.
    dg = (gs[-1] - gs[0]) / (len(gs) - 1) if len(gs) > 1 else 1.0
    dw = (ws[-1] - ws[0]) / (len(ws) - 1) if len(ws) > 1 else 1.0
    extent = [gs[0] - dg / 2, gs[-1] + dg / 2, ws[0] - dw / 2, ws[-1] + dw / 2]
    if frac is not None:
        img = ax.imshow(frac.reshape(shape).T, origin="lower", extent=extent, aspect="auto",
                        cmap="viridis", vmin=0, vmax=1, interpolation="nearest")
        fig.colorbar(img, ax=ax, label="fraction of parameter samples that recover")
        n = summary.get("uncertainty", {}).get("samples", "?")
        title = f"region of attraction, {n} parameter samples per cell"
    else:
        img = ax.imshow(rec.reshape(shape).T, origin="lower", extent=extent, aspect="auto",
                        cmap="Greens", vmin=0, vmax=1.25, interpolation="nearest")
        title = "region of attraction (green: recovers)"
    if len(ws) > 1:
        ax.contour(gs, ws, rec.reshape(shape).T, levels=[0.5], colors="k", linewidths=1)
    edge = summary["largest_recoverable_pitch_at_zero_rate"]
    for sign, key in ((1, "positive"), (-1, "negative")):
        ax.plot([sign * edge[key]["recovered"]], [0], "r|", markersize=14, mew=2)
    ax.set_xlabel("initial pitch gamma [rad]")
    ax.set_ylabel("initial pitch rate gamma_dot [rad/s]")
    ax.set_title(title + f"\nlargest recoverable pitch at zero rate: {edge['positive']['recovered']:.3f} rad",
                 fontsize=10)
    out = args.output or os.path.join(args.dir, "roa.png")
    fig.tight_layout()
    fig.savefig(out)
    print(out)


if __name__ == "__main__":
    main()
