"""twip: model, simulate, analyse and control two-wheeled inverted-pendulum robots.

The Python interface of twip's C++ library (the same code as the ``twip`` command line):

    import twip
    r = twip.simulate("examples/ghaffari2015_table6.toml")     # or a dict, TOML text, None
    r["gamma"], r.t, r.summary, r.to_pandas(), r.save("out"), r.report("out/report.html")

- parameters: twip.presets(), twip.preset(name), twip.Params (every field with its unit),
  twip.MotorParams, Params.replace(**fields)
- scenarios: twip.Scenario.load / from_toml / from_dict / default, set={...} overrides, to_toml()
- runs: twip.simulate (open loop, voltage driven, closed loop, or your own Python controller),
  twip.compare (the paper's modified against its conventional model)
- linear analysis: twip.linearize -> twip.StateSpace (poles, zeros, tf, bode, step, dc_gain),
  twip.lqr, twip.dlqr, twip.place, twip.discretize
- arrays: twip.time_derivatives, accelerations, energies, contact_forces, rk4 on (N, 9) states
- many runs: twip.sweep, twip.roa (every core, progress, Ctrl-C keeps finished runs)
- learning: twip.VectorEnv (Gymnasium vector API)

Errors raise twip.ScenarioError (file, line, key), twip.SpecError (fields), ValueError or
TypeError (arguments, shapes, dtypes).
"""

from ._twip import (Bode, LqrResult, MotorParams, Params, Reference, ReportError, ScenarioError,
                    SpecError, StateSpace, StepInfo, TimeResponse, TransferFunction, eigenvalues,
                    motor_presets, preset, preset_source, presets, write_report)
from .dynamics import accelerations, contact_forces, energies, rk4, time_derivatives
from .env import Box, VectorEnv, default_reward
from .linear import PlaceResult, discretize, dlqr, linearize, lqr, place
from .run import Comparison, Result, compare, simulate
from .scenario import Scenario, scenario
from .sweeps import RoaMap, SweepResult, roa, sweep

__version__ = "0.1.0"

STATE_NAMES = ("x", "y", "theta", "gamma", "phi1", "phi2", "u", "theta_dot", "gamma_dot")
STATE_UNITS = ("m", "m", "rad", "rad", "rad", "rad", "m/s", "rad/s", "rad/s")

__all__ = [
    "Bode", "Box", "Comparison", "LqrResult", "PlaceResult", "MotorParams", "Params", "Reference", "ReportError",
    "Result", "RoaMap", "Scenario", "ScenarioError", "SpecError", "StateSpace", "StepInfo",
    "SweepResult", "TimeResponse", "TransferFunction", "VectorEnv", "accelerations", "compare",
    "contact_forces", "default_reward", "discretize", "dlqr", "eigenvalues", "energies",
    "linearize", "lqr", "motor_presets", "place", "preset", "preset_source", "presets", "rk4",
    "roa", "scenario", "simulate", "sweep", "time_derivatives", "write_report", "STATE_NAMES",
    "STATE_UNITS",
]
