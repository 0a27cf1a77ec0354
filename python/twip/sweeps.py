"""Parameter sweeps and regions of attraction, on every core with the GIL released. Ctrl-C stops
them and keeps what has finished (a sweep's runs.csv holds the finished runs in index order) and
then raises KeyboardInterrupt."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import numpy as np

from . import _progress, _twip
from .scenario import Overrides, Scenario, scenario as _as_scenario

PathLike = Union[str, os.PathLike]


class SweepResult:
    """A finished sweep: its folder (runs.csv, summary.json, the copied inputs) and summary."""

    def __init__(self, dir: Path, summary: dict):
        self.dir = dir
        self.summary = summary

    @property
    def runs(self) -> dict[str, np.ndarray]:
        """runs.csv as {column: array} (names without their [unit]; non-numeric columns as
        strings)."""
        with open(self.dir / "runs.csv", newline="") as f:
            rows = list(csv.reader(f))
        header = [h.split("[")[0] for h in rows[0]]
        out = {}
        for j, name in enumerate(header):
            col = [r[j] for r in rows[1:]]
            try:
                out[name] = np.array([float(v) if v != "" else np.nan for v in col])
            except ValueError:
                out[name] = np.array(col)
        return out

    def to_pandas(self):
        """runs.csv as a pandas DataFrame."""
        import pandas as pd

        return pd.read_csv(self.dir / "runs.csv")

    def __repr__(self) -> str:
        r = self.summary.get("runs", {})
        return (f"<twip.SweepResult {self.dir}: {r.get('finished')} of {r.get('planned')} runs, "
                f"{r.get('fell')} fell, {r.get('error')} errors>")


def sweep(file: PathLike, out: Optional[PathLike] = None, *, threads: int = 0, runs: int = 0,
          lanes: bool = True, progress: _progress.Progress = True) -> SweepResult:
    """Runs a sweep file (docs/sweeps.md) as ``twip sweep``: one closed-loop run per grid point
    or Monte Carlo sample, on `threads` threads (0: every core), 8 at a time in SIMD lanes unless
    `lanes` is false (same results). `out` defaults to results/STEM. `runs` > 0 runs only the
    first ones. progress: True for a bar on a terminal, or a callable(done, total, elapsed)."""
    path = Path(file)
    d = Path(out) if out is not None else Path("results") / path.stem
    cb, close = _progress.make(progress, "sweep")
    try:
        summary = _twip._sweep(str(path), "", d, int(threads), int(runs), bool(lanes), cb)
    finally:
        close()
    return SweepResult(d, summary)


class RoaMap:
    """A region of attraction over the initial pitch and pitch rate (``twip roa``)."""

    def __init__(self, core, options, source: str, command: str):
        self._core = core
        self._options = options
        self._source = source
        self._command = command
        n_rate = options.n if options.rate_max > 0 else 1
        shape = (options.n, n_rate)
        self.gamma = np.array(core.gamma).reshape(shape)[:, 0]
        """initial pitch of each grid row [rad]"""
        self.gamma_dot = np.array(core.gamma_dot).reshape(shape)[0, :]
        """initial pitch rate of each grid column [rad/s]"""
        self.recovered = np.array(core.recovered, dtype=bool).reshape(shape)
        """recovered[i, j]: the nominal robot recovers from (gamma[i], gamma_dot[j])"""
        self.fraction = np.array(core.fraction).reshape(shape)
        """with uncertainty: the fraction of parameter samples that recover"""
        self.errors = np.array(core.errors).reshape(shape)
        self.run = np.array(core.run, dtype=bool).reshape(shape)
        """run[i, j]: the cell was run (false only where an interrupted map stopped first)"""
        self.positive_edge = core.positive_edge
        """(largest pitch verified to recover, smallest found to fail) at zero rate, > 0 side [rad]"""
        self.negative_edge = core.negative_edge
        self.runs = core.runs
        self.wall_time = core.wall_time
        self.interrupted = core.interrupted

    @property
    def summary(self) -> dict:
        """roa.json's content."""
        return _twip._roa_json(self._core, self._options, self._source)

    def save(self, dir: PathLike) -> Path:
        """Writes roa.csv, roa.json and report.html as ``twip roa -o DIR``."""
        d = Path(dir)
        _twip._roa_save(d, self._core, self._options, self._source, self._command)
        return d

    def __repr__(self) -> str:
        return (f"<twip.RoaMap {self.recovered.shape[0]}x{self.recovered.shape[1]}: "
                f"{int(self.recovered.sum())} cells recovered, zero-rate edges "
                f"+{self.positive_edge[0]:.4f} / -{self.negative_edge[0]:.4f} rad>")


def roa(scenario: Any, *, set: Overrides = None, gamma_max: float = 1.5, rate_max: float = 6.0,
        n: int = 41, uncertainty: Optional[Mapping[str, float]] = None, samples: int = 20,
        seed: int = 1, tolerance: float = 1e-3, final_pitch: float = 0.1, threads: int = 0,
        progress: _progress.Progress = True) -> RoaMap:
    """The region of attraction of a closed-loop scenario: which initial pitch (in
    [-gamma_max, gamma_max] rad) and pitch rate (in [-rate_max, rate_max] rad/s), on an n x n
    grid, it recovers from (ends without a fall and with |gamma| <= final_pitch), and the largest
    recoverable pitch at zero rate by bisection to `tolerance`. uncertainty: {key: std} draws
    `samples` parameter sets (normal about the scenario's values, seeded by `seed`) for every
    cell. As ``twip roa``. Ctrl-C stops it: the KeyboardInterrupt's ``partial`` attribute is the
    map of the cells finished (``interrupted`` true, unfinished cells not recovered)."""
    sc = _as_scenario(scenario, set)
    o = _twip._RoaOptions()
    o.gamma_max, o.rate_max, o.n = float(gamma_max), float(rate_max), int(n)
    o.uncertainty = [(str(k), float(v)) for k, v in (uncertainty or {}).items()]
    o.samples, o.seed, o.tolerance = int(samples), int(seed), float(tolerance)
    o.final_pitch, o.threads = float(final_pitch), int(threads)
    cb, close = _progress.make(progress, "roa")
    try:
        core, interrupted = _twip._roa(sc._core, o, cb)
    finally:
        close()
    command = f"twip.roa({sc.source!r}, gamma_max={gamma_max}, rate_max={rate_max}, n={n})"
    m = RoaMap(core, o, sc.source, command)
    if interrupted:
        e = KeyboardInterrupt("roa interrupted; the cells finished are in .partial")
        e.partial = m
        raise e
    return m
