"""Simulation runs: twip.simulate and twip.compare, their results and run folders."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _twip
from .scenario import Overrides, Scenario, scenario as _as_scenario

PathLike = Union[str, os.PathLike]


class Result:
    """One simulated run: every recorded signal as a numpy array (the columns of the CLI's
    timeseries.csv, same names, units and values bit for bit), the summary (summary.json as a
    dict), events, warnings and the solver's status.

    ``result["gamma"]`` or ``result.signals["gamma"]`` is a signal; ``result.t`` the time [s];
    ``result.units["gamma"]`` its unit. A failed run (``ok`` false) still holds its samples up
    to the failure and says why in ``message``.
    """

    def __init__(self, core: "_twip._Run"):
        self._core = core
        self._signals: Optional[dict] = None
        self._summary: Optional[dict] = None
        self._dir: Optional[Path] = None

    @property
    def columns(self) -> list[str]:
        """Signal names in CSV order (t first)."""
        return [c[0] for c in self._core.columns]

    @property
    def units(self) -> dict[str, str]:
        return {c[0]: c[1] for c in self._core.columns}

    @property
    def descriptions(self) -> dict[str, str]:
        return {c[0]: c[2] for c in self._core.columns}

    @property
    def signals(self) -> dict[str, np.ndarray]:
        """{name: array over the samples}, read-only arrays."""
        if self._signals is None:
            data = self._core.data()
            data.flags.writeable = False
            self._signals = {name: data[:, j] for j, name in enumerate(self.columns)}
        return self._signals

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            import difflib

            near = difflib.get_close_matches(name, self.columns, n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise KeyError(f"no signal '{name}'{hint} (see Result.columns)") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    @property
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self.signals["t"]

    @property
    def states(self) -> np.ndarray:
        """The mechanical state at each sample, (samples, 9), StateIndex order."""
        names = ["x", "y", "theta", "gamma", "phi1", "phi2", "u", "theta_dot", "gamma_dot"]
        return np.column_stack([self.signals[n] for n in names])

    @property
    def summary(self) -> dict:
        """The content of summary.json (parameters, scenario, energies, events, solver, ...)."""
        if self._summary is None:
            self._summary = self._core.summary()
        return self._summary

    @property
    def ok(self) -> bool:
        """The run completed or ended on a terminal event (a fall)."""
        return self._core.ok

    @property
    def status(self) -> str:
        """"completed", "terminal_event", "step_too_small", "too_many_steps", "non_finite"."""
        return self._core.status

    @property
    def message(self) -> str:
        """The solver's message when the run failed."""
        return self._core.message

    @property
    def events(self) -> list[dict]:
        """The terminal event, if any: [{"name", "t", "description"}]."""
        return self._core.events

    @property
    def warnings(self) -> list[str]:
        """No-slip friction exceeded, wheel lift-off."""
        return self._core.warnings

    @property
    def wall_time(self) -> float:
        """[s] the run's computing time."""
        return self._core.wall_time

    @property
    def scenario(self) -> Scenario:
        """The scenario that was run."""
        return Scenario(self._core.scenario)

    def to_pandas(self):
        """The signals as a pandas DataFrame (columns by name; units in ``df.attrs["units"]``)."""
        import pandas as pd

        df = pd.DataFrame(self.signals)
        df.attrs["units"] = self.units
        return df

    def summary_text(self) -> str:
        """The command line's summary lines."""
        return self._core.summary_text()

    def save(self, dir: PathLike) -> Path:
        """Writes the run folder as `twip simulate -o DIR` does: timeseries.csv, summary.json and
        scenario.toml, each replaced atomically. Returns the folder."""
        d = Path(dir)
        self._core.save(d)
        self._dir = d
        return d

    def report(self, path: PathLike, title: str = "") -> Path:
        """Writes the HTML report of this run (as `twip report`). A run not saved yet is written
        to a temporary folder for it."""
        return _report([self], Path(path), title)

    def __repr__(self) -> str:
        n = len(self.t)
        end = f"{self.t[-1]:g} s" if n else "no samples"
        return f"<twip.Result {self.scenario.name!r}: {self.status}, {n} samples to {end}>"


def _report(results: list, out: Path, title: str, names: Optional[list[str]] = None) -> Path:
    if all(r._dir is not None for r in results):
        _twip.write_report([r._dir for r in results], out, title)
        return out
    with tempfile.TemporaryDirectory(prefix="twip-report-") as tmp:
        dirs = []
        for k, r in enumerate(results):
            d = r._dir
            if d is None:
                d = Path(tmp) / (names[k] if names else f"run{k}")
                r._core.save(d)
            dirs.append(d)
        _twip.write_report(dirs, out, title)
    return out


def simulate(scenario: Any = None, *, set: Overrides = None,
             controller: Optional[Callable] = None, error_estimate: bool = False) -> Result:
    """Simulates a scenario (a Scenario, a path, TOML text, a dict, or None for the built-in
    Table 6 case; `set` overrides as ``--set``) and returns its Result.

    Open loop, voltage driven or closed loop with the scenario's controller, sensors, estimator
    and disturbances, exactly as ``twip simulate``. With `controller`, a closed-loop scenario's
    controller is replaced by a Python one: a callable ``controller(t, x_hat, ref)`` (or an object
    with such a ``compute`` method, and optionally ``applied(commanded, applied)``) called at the
    [controller] rate with the time [s], the state estimate x_hat (9,) and the references
    (twip.Reference), returning the two commands (wheel torques [N m], or voltages [V] with
    ``output = "voltage"``). It runs inside the same sampled-data loop: zero-order hold, the
    [controller] delay and limits. `error_estimate` also runs a tighter reference and adds the
    global integration error to the summary.
    """
    sc = _as_scenario(scenario, set)
    return Result(_twip._simulate(sc._core, controller, error_estimate))


class Comparison:
    """A scenario run as the modified (MM) and as the conventional (CM) model."""

    def __init__(self, core: "_twip._Comparison"):
        self._core = core
        self.modified = Result(core.modified)
        self.conventional = Result(core.conventional)
        self._summary: Optional[dict] = None

    @property
    def summary(self) -> dict:
        """comparison.json: sample count, largest differences, both circle fits."""
        if self._summary is None:
            self._summary = self._core.summary()
        return self._summary

    def save(self, dir: PathLike) -> Path:
        """Writes the folder as `twip compare -o DIR`: modified/, conventional/, comparison.json."""
        d = Path(dir)
        self._core.save(d)
        self.modified._dir = d / "modified"
        self.conventional._dir = d / "conventional"
        return d

    def report(self, path: PathLike, title: str = "") -> Path:
        """The HTML report with both runs overlaid."""
        return _report([self.modified, self.conventional], Path(path), title,
                       ["modified", "conventional"])

    def __repr__(self) -> str:
        s = self.summary
        return (f"<twip.Comparison {self.modified.scenario.name!r}: final distance "
                f"{s.get('final_distance', float('nan')):.4g} m>")


def compare(scenario: Any = None, *, set: Overrides = None) -> Comparison:
    """Runs the scenario with the modified and the conventional model and compares them
    (``twip compare``)."""
    sc = _as_scenario(scenario, set)
    return Comparison(_twip._compare(sc._core))
