"""Scenarios: what to simulate, read from a TOML file, TOML text or a dict, with overrides.

A scenario is the same object the command line reads: the tables and keys of
docs/scenario-reference.md. Overrides are the command line's ``--set KEY=VALUE``, given as a
dict ``{"initial.gamma": 0.2, "model.variant": "conventional"}`` or as "KEY=VALUE" strings.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import tomllib
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Union

from . import _twip

Overrides = Union[None, Mapping[str, Any], Iterable[str]]


def _toml_value(v: Any) -> str:
    """A Python value as the TOML text of an override value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, numbers.Complex):
        return json.dumps(_complex_text(complex(v)))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)) or hasattr(v, "tolist"):
        items = v.tolist() if hasattr(v, "tolist") else v
        if not isinstance(items, list):
            return _toml_value(items)
        return "[" + ", ".join(_toml_value(x) for x in items) + "]"
    raise TypeError(f"override value {v!r}: expected a number, bool, string or list of them")


def _complex_text(z: complex) -> str:
    return f"{z.real!r}{z.imag:+}j" if z.imag else repr(z.real)


def override_strings(overrides: Overrides) -> list[str]:
    """The "KEY=VALUE" strings of overrides given as a dict or as strings."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, Mapping):
        out = []
        for k, v in overrides.items():
            if not isinstance(k, str):
                raise TypeError(f"override key {k!r}: expected a string 'table.key'")
            out.append(f"{k}={_toml_value(v)}")
        return out
    out = []
    for s in overrides:
        if not isinstance(s, str):
            raise TypeError(f"override {s!r}: expected a 'KEY=VALUE' string")
        out.append(s)
    return out


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as plain Python values, complex numbers as strings, for TOML."""
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, bool):
        return v
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if hasattr(v, "tolist"):
        return _plain(v.tolist())
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        return float(v)
    if isinstance(v, numbers.Complex):
        return _complex_text(complex(v))
    return v


class Scenario:
    """A scenario: the run it describes (robot, motors, initial state, solver, input or closed
    loop, events) and where it came from. Immutable; ``override`` gives a changed copy.

    Make one with ``Scenario.load(path)``, ``Scenario.from_toml(text)``,
    ``Scenario.from_dict(d)`` or ``Scenario.default()`` (the paper's Table 6 open-loop case), or
    with ``twip.scenario(x)`` from any of these. Errors raise ``twip.ScenarioError`` with the
    command line's message (file, line, key, did-you-mean).
    """

    def __init__(self, core: "_twip._Scenario"):
        self._core = core

    # ---- construction ----------------------------------------------------------------------
    @classmethod
    def load(cls, path: Union[str, os.PathLike], set: Overrides = None) -> "Scenario":
        """Reads a scenario file; relative [input] paths are resolved against its folder."""
        return cls(_twip._Scenario.load(Path(path), override_strings(set)))

    @classmethod
    def from_toml(cls, text: str, set: Overrides = None, *, name: str = "<string>",
                  base_dir: Union[None, str, os.PathLike] = None) -> "Scenario":
        """Parses TOML text; `name` is the source in error messages, `base_dir` resolves relative
        [input] file paths (default: the current folder)."""
        if not isinstance(text, str):
            raise TypeError(f"text: expected a str, got {type(text).__name__}")
        return cls(_twip._Scenario.parse(text, name, override_strings(set),
                                         Path(base_dir) if base_dir else Path()))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], set: Overrides = None, *,
                  base_dir: Union[None, str, os.PathLike] = None) -> "Scenario":
        """A scenario from tables as nested dicts, e.g.
        ``{"robot": {"preset": "ghaffari2015"}, "simulation": {"duration": 5, "output_step": 0.01}}``.
        Errors name the key; their line is that of the TOML text the dict is written as."""
        import tomli_w

        if not isinstance(d, Mapping):
            raise TypeError(f"d: expected a dict of tables, got {type(d).__name__}")
        return cls.from_toml(tomli_w.dumps(_plain(d)), set, name="<dict>", base_dir=base_dir)

    @classmethod
    def default(cls, set: Overrides = None) -> "Scenario":
        """The built-in default: the paper's Table 6 open-loop case (examples/ghaffari2015_table6.toml)."""
        return cls(_twip._Scenario.parse(_twip._Scenario.default_text(), "<built-in>",
                                         override_strings(set), Path()))

    def override(self, set: Overrides = None) -> "Scenario":
        """A copy with more overrides, applied after this scenario's own:
        ``sc.override({"initial.gamma": 0.3})``."""
        return Scenario(self._core.with_overrides(override_strings(set)))

    # ---- contents --------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """[scenario] name (default: the file's stem)."""
        return self._core.name

    @property
    def description(self) -> str:
        return self._core.description

    @property
    def source(self) -> str:
        """The file it was read from, or "<string>", "<dict>", "<built-in>"."""
        return self._core.source

    @property
    def overrides(self) -> list[str]:
        """The "KEY=VALUE" overrides applied to the source."""
        return list(self._core.overrides)

    @property
    def preset(self) -> str:
        """[robot] preset name."""
        return self._core.preset

    @property
    def motor_preset(self) -> str:
        """[motor] preset name ("" without a [motor] table)."""
        return self._core.motor_preset

    @property
    def robot(self) -> "_twip.Params":
        """The robot's parameters, with the scenario's overrides."""
        return self._core.robot

    @property
    def motor(self) -> Optional["_twip.MotorParams"]:
        """The motors' parameters, or None without a [motor] table."""
        return self._core.motor

    @property
    def variant(self) -> str:
        """"modified" (the paper's MM) or "conventional" (its CM)."""
        return self._core.variant

    @property
    def closed_loop(self) -> bool:
        """Whether the scenario has a [controller] (a closed loop)."""
        return self._core.closed_loop

    @property
    def initial(self):
        """Initial state (9,) [x, y, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot], SI."""
        return self._core.initial

    @property
    def duration(self) -> float:
        """[s]"""
        return self._core.duration

    @property
    def output_step(self) -> float:
        """[s] time between recorded samples."""
        return self._core.output_step

    def to_toml(self) -> str:
        """Canonical TOML: every field spelled out, as the run folder's scenario.toml; reading it
        back gives the same scenario."""
        return self._core.to_toml()

    def to_dict(self) -> dict:
        """The canonical TOML as nested dicts."""
        return tomllib.loads(self.to_toml())

    def __repr__(self) -> str:
        kind = "closed loop" if self.closed_loop else "open loop"
        return f"twip.Scenario({self.name!r}, {kind}, robot {self.preset!r}, from {self.source})"


def scenario(x: Any = None, set: Overrides = None) -> Scenario:
    """Any scenario description as a Scenario: None (the built-in default), a Scenario, a path to
    a file, TOML text, or a dict of tables; `set` overrides as ``--set``."""
    if x is None:
        return Scenario.default(set)
    if isinstance(x, Scenario):
        return x.override(set) if set else x
    if isinstance(x, Mapping):
        return Scenario.from_dict(x, set)
    if isinstance(x, os.PathLike):
        return Scenario.load(x, set)
    if isinstance(x, str):
        if "\n" in x or ("=" in x and not x.endswith(".toml")):
            return Scenario.from_toml(x, set)
        return Scenario.load(x, set)
    raise TypeError(f"scenario: expected None, a Scenario, a path, TOML text or a dict, got "
                    f"{type(x).__name__}")
